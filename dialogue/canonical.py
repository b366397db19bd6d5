"""Intents said back in the grammar's own words: the canonical phrase of an edit.

The teaching history shows each change as it was said and as the grammar
says it ("put the box aside before you grab it" and "add remove obstacle
before grasp object"). Each phrase here parses back to the intent it was
made from (tests/dialogue/test_canonical.py), so it can be read back or
typed again.
"""

from __future__ import annotations

from btuf.registry import SkillRegistry

from .language import intents as said

__all__ = ["canonical_phrase"]


def _target(target: said.Target, registry: SkillRegistry) -> str:
    if isinstance(target, said.StepNumber):
        return "step " + ".".join(map(str, target.path))
    if isinstance(target, said.ConditionNumber):
        return f"goal {target.number}"
    if isinstance(target, said.AlternativeNumber):
        return f"alternative {target.number}"
    if isinstance(target, said.LastStep):
        return "the last step"
    return registry.name(target.skill)


def _position(at: said.Position | None, registry: SkillRegistry) -> str:
    if at is None:
        return ""
    if isinstance(at, said.AtIndex):
        return f" at position {at.index}"
    where = "before" if isinstance(at, said.BeforeSkill) else "after"
    return f" {where} {registry.name(at.skill)}"


def _one(intent: said.Intent, registry: SkillRegistry) -> str:
    name = registry.name
    if isinstance(intent, said.AddAction):
        return f"add {name(intent.skill)}{_position(intent.at, registry)}"
    if isinstance(intent, said.AddCondition):
        return f"the task is done when {name(intent.condition)}"
    if isinstance(intent, said.AddChain):
        check = f"check if {name(intent.condition)}, otherwise {' and '.join(name(a) for a in intent.actions)}"
        if intent.replace is not None:
            return f"make {_target(intent.replace, registry)} robust: {check}"
        return check + _position(intent.at, registry)
    if isinstance(intent, said.Remove):
        if isinstance(intent.target, said.AlternativeNumber):
            return f"remove alternative {intent.target.number}"
        return f"remove {_target(intent.target, registry)}"
    if isinstance(intent, said.Move):
        return f"move {_target(intent.target, registry)}{_position(intent.at, registry) or ' to the end'}"
    if isinstance(intent, said.AddAlternative):
        return f"add {intent.tree_name} as an alternative"
    return intent.name.replace("_", " ")


def canonical_phrase(intents: list[said.Intent], registry: SkillRegistry) -> str:
    """The grammar's phrase for `intents`, joined by "then": "add free arm, then remove step 3"."""
    return ", then ".join(_one(intent, registry) for intent in intents)
