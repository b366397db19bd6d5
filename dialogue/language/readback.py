"""Intents said back in words: the read-back before a tolerant reading is applied, and the canonical phrase.

`read_back` is what the robot asks ("I'll add a check before step 2: if the
obstacle is not removed, remove the obstacle. Shall I?"); `canonical` is the
same edit as a sentence of the grammar ("check if obstacle removed otherwise
remove obstacle before reach object"), for the teaching history.
"""

from __future__ import annotations

from typing import Any

from btuf.guided import addresses
from btuf.model import Tree
from btuf.registry import SkillRegistry

__all__ = ["read_back", "canonical"]

Intent = dict[str, Any]


def _step_of(skill: str, tree: Tree | None) -> str:
    if tree is None:
        return ""
    names = addresses(tree)
    for node in tree.nodes():
        if node.skill == skill and names.get(node.id, "").startswith("step ") and not names[node.id].endswith("check"):
            return names[node.id]
    return ""


def _where(at: Intent | None, registry: SkillRegistry, tree: Tree | None) -> str:
    if at is None:
        return "at the end"
    if "index" in at:
        return f"as step {at['index']}"
    side, skill = next(iter(at.items()))
    step = _step_of(skill, tree)
    return f"{side} {step} ({registry.name(skill)})" if step else f"{side} '{registry.name(skill)}'"


def _target(target: Intent, registry: SkillRegistry, tree: Tree | None) -> str:
    if "step" in target:
        return f"step {target['step']}"
    if "condition" in target:
        return f"goal {target['condition']}"
    if "alternative" in target:
        return f"alternative {target['alternative']}"
    if "last" in target:
        return "the last step"
    skill = target["name"]
    step = _step_of(skill, tree)
    return f"{step} ({registry.name(skill)})" if step else f"'{registry.name(skill)}'"


def _negated(condition: str, registry: SkillRegistry) -> str:
    name = registry.name(condition)
    words = name.split()
    return f"the {' '.join(words[:-1])} is not {words[-1]}" if len(words) >= 2 else f"not {name}"


def _one(intent: Intent, registry: SkillRegistry, tree: Tree | None) -> str:
    kind = intent["intent"]
    if kind == "add_action":
        return f"add '{registry.name(intent['skill'])}' {_where(intent.get('at'), registry, tree)}"
    if kind == "add_condition":
        return f"make it a goal that '{registry.name(intent['condition'])}' (the task is done when it holds)"
    if kind == "add_chain":
        actions = " and ".join(registry.name(a) for a in intent["actions"])
        if intent.get("replace"):
            return (f"make {_target(intent['replace'], registry, tree)} robust: "
                    f"if {_negated(intent['condition'], registry)}, {actions}")
        return f"add a check {_where(intent.get('at'), registry, tree)}: if {_negated(intent['condition'], registry)}, {actions}"
    if kind == "remove":
        return f"remove {_target(intent['target'], registry, tree)}"
    if kind == "move":
        return f"move {_target(intent['target'], registry, tree)} {_where(intent.get('at'), registry, tree)}"
    if kind == "add_alternative":
        return f"add the saved task '{intent['name']}' as an alternative"
    return {
        "undo": "undo the last change", "redo": "redo the last undone change", "execute": "run the task",
        "stop": "stop", "show": "show the tree", "list_skills": "list what I can do", "help": "explain what you can say",
        "reset_scene": "put the scene back as it was at the start", "history": "tell you what was changed",
        "yes": "take that as a yes", "no": "take that as a no",
        "save": f"save the task as '{intent.get('name')}'" if intent.get("name") else "save the task",
        "load": f"load the saved task '{intent.get('name')}'",
        "new": f"start a new task called '{intent.get('name')}'" if intent.get("name") else "start a new task",
    }.get(kind, kind.replace("_", " "))


def _grouped(intents: list[Intent], registry: SkillRegistry, tree: Tree | None) -> list[str]:
    """Steps added one after another are said once: "add 'free arm', 'reach object' and 'grasp object' at the end"."""
    parts: list[str] = []
    run: list[Intent] = []

    def flush() -> None:
        if len(run) >= 2:
            names = [f"'{registry.name(i['skill'])}'" for i in run]
            parts.append(f"add {', '.join(names[:-1])} and {names[-1]} {_where(run[0].get('at'), registry, tree)}")
        elif run:
            parts.append(_one(run[0], registry, tree))
        run.clear()

    for intent in intents:
        follows = run and intent["intent"] == "add_action" and intent.get("at") in (None, run[0].get("at")) and \
            (run[0].get("at") is None or "before" in run[0].get("at"))
        if intent["intent"] == "add_action" and (not run or follows):
            run.append(intent)
            continue
        flush()
        if intent["intent"] == "add_action":
            run.append(intent)
        else:
            parts.append(_one(intent, registry, tree))
    flush()
    return parts


def read_back(intents: list[Intent], registry: SkillRegistry, tree: Tree | None = None) -> str:
    """ "I'll add 'grasp object' at the end, then run the task." """
    parts = _grouped(intents, registry, tree)
    return "I'll " + (", then ".join(parts) if len(parts) < 3 else ", ".join(parts[:-1]) + " and then " + parts[-1]) + "."


def _canonical_one(intent: Intent, registry: SkillRegistry) -> str:
    kind = intent["intent"]

    def where(at: Intent | None) -> str:
        if at is None:
            return ""
        if "index" in at:
            return f" at position {at['index']}"
        side, skill = next(iter(at.items()))
        return f" {side} {registry.name(skill)}"

    def target(t: Intent) -> str:
        if "step" in t:
            return f"step {t['step']}"
        if "condition" in t:
            return f"goal {t['condition']}"
        if "alternative" in t:
            return f"alternative {t['alternative']}"
        if "last" in t:
            return "the last step"
        return registry.name(t["name"])

    if kind == "add_action":
        return f"add {registry.name(intent['skill'])}{where(intent.get('at'))}"
    if kind == "add_condition":
        return f"the task is done when {registry.name(intent['condition'])}"
    if kind == "add_chain":
        actions = " and ".join(registry.name(a) for a in intent["actions"])
        check = f"check if {registry.name(intent['condition'])} otherwise {actions}"
        if intent.get("replace"):
            return f"make {target(intent['replace'])} robust {check}"
        return check + where(intent.get("at"))
    if kind == "remove":
        return f"remove {target(intent['target'])}"
    if kind == "move":
        return f"move {target(intent['target'])}{where(intent.get('at')) or ' to the end'}"
    if kind in ("save", "load", "new", "add_alternative") and intent.get("name"):
        return {"save": "save as", "load": "load", "new": "new tree called", "add_alternative": "add"}[kind] + \
            f" {intent['name']}" + (" as alternative" if kind == "add_alternative" else "")
    return {"execute": "run it", "list_skills": "what can you do", "show": "show the tree",
            "reset_scene": "reset the scene", "history": "what did i change", "new": "new tree"}.get(kind, kind)


def canonical(intents: list[Intent], registry: SkillRegistry) -> str:
    """The intents as one sentence of the grammar."""
    return " and then ".join(_canonical_one(i, registry) for i in intents)
