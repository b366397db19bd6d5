"""From typed intents (`dialogue.language.intents`) to core edits (`btuf.edits`), and applying a phrase's edits.

The language says where in words people use ("after grasp object", "step
2.1"); the core takes node references. This is the one place the two meet:
`edit_for` turns one intent into one core edit, and `apply_edits` applies
the edits of one phrase together, all or nothing, as one change.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from btuf import (
    AddAction, AddAlternative, AddChain, AddCondition, After, Alternative, Applied, Before, Condition, Index, Last, Move,
    EditError, Named, NodeRef, Remove, Step, TreeStore, apply,
)
from btuf.edits import Edit
from btuf.guided import behaviour, behaviours, goal_conditions
from btuf.model import Kind, Tree
from btuf.registry import SkillRegistry
from btuf.targets import Position, Target

from .errors import LanguageError
from .language import intents as said

__all__ = ["Phrase", "edit_for", "target_for", "apply_edits"]


@dataclass
class Phrase:
    """What the edits of one phrase share.

    `added` maps a skill to the node this phrase just added for it, so "add A
    and B after X" puts B after that A, not another one. `teach_before` is
    the step that failed while the robot asks for help: an addition that
    does not say where goes just before it (thesis phase 2 in one phrase).
    """

    store: TreeStore
    registry: SkillRegistry
    teach_before: str | None = None
    added: dict[str, str] = field(default_factory=dict)


def target_for(target: said.Target) -> Target:
    """The core target for a target as said."""
    if isinstance(target, said.StepNumber):
        return Step(*target.path)
    if isinstance(target, said.ConditionNumber):
        return Condition(target.number)
    if isinstance(target, said.AlternativeNumber):
        return Alternative(target.number)
    if isinstance(target, said.LastStep):
        return Last()
    if isinstance(target, said.SkillName):
        return Named(target.skill)
    raise LanguageError(f"I cannot find the place '{target!r}' names.")


def _position_for(at: said.Position | None, phrase: Phrase) -> Position:
    if at is None:
        return None
    if isinstance(at, said.AtIndex):
        return Index(at.index)
    skill = at.skill
    # "add A and B after X": B goes after the A this phrase just added, not another A.
    node = NodeRef(phrase.added[skill]) if skill in phrase.added else Named(skill)
    return Before(node) if isinstance(at, said.BeforeSkill) else After(node)


def _where(at: said.Position | None, phrase: Phrase) -> Position:
    """Where an addition goes: where it was said to, else before the step that failed, else at the end."""
    position = _position_for(at, phrase)
    if position is None and phrase.teach_before is not None:
        return Before(NodeRef(phrase.teach_before))  # where the failure was
    return position


def edit_for(intent: said.Intent, phrase: Phrase) -> Edit:
    """The core edit an edit intent asks for (`said.is_edit(intent)`)."""
    if isinstance(intent, said.AddAction):
        return AddAction(intent.skill, at=_where(intent.at, phrase))
    if isinstance(intent, said.AddCondition):
        return AddCondition(intent.condition)
    if isinstance(intent, said.AddChain):
        if intent.replace is not None:  # "make reach object robust": in the place of that step
            return AddChain(intent.condition, intent.actions, replace=target_for(intent.replace))
        return AddChain(intent.condition, intent.actions, at=_where(intent.at, phrase))
    if isinstance(intent, said.Remove):
        return Remove(target_for(intent.target))
    if isinstance(intent, said.Move):
        return Move(target_for(intent.target), _position_for(intent.at, phrase))
    if isinstance(intent, said.AddAlternative):
        name = phrase.store.find(intent.tree_name)
        return AddAlternative(name, phrase.store.load(name, phrase.registry))
    raise LanguageError(f"I cannot do '{intent.name}' as an edit.")


def _goal_already(tree: Tree, intent: said.Intent) -> bool:
    """`intent` adds a goal condition the task already has (the core would refuse it)."""
    if not isinstance(intent, said.AddCondition) or not behaviours(tree):
        return False
    return any(c.skill == intent.condition for c in goal_conditions(behaviour(tree, 0)))


def apply_edits(tree: Tree, intents: list[said.Intent], phrase: Phrase) -> Applied:
    """The edits of one phrase applied in order: the new tree and what each did, or the first error raised.

    A goal the task already has is left as it is and said so; a phrase that then changes nothing is refused
    with "Nothing changed" (the core's "The task is already done when ..." read as if the task were done)."""
    messages: list[str] = []
    already, rest = [], []
    for intent in intents:
        (already if _goal_already(tree, intent) else rest).append(intent)
    already, intents = [i.condition for i in already], rest
    goal = " and ".join(f"'{phrase.registry.name(c)}'" for c in already)
    if already and not intents:
        raise EditError(f"Nothing changed: the task's goal is already {goal}.")
    if already:
        messages.append(f"The task's goal is already {goal}, so that is left as it was.")
    for intent in intents:
        before = {n.id for n in tree.nodes()}
        result = apply(tree, edit_for(intent, phrase), phrase.registry)
        for node in result.tree.nodes():
            if node.id not in before and node.skill and node.kind is Kind.ACTION:
                phrase.added[node.skill] = node.id
        tree = result.tree
        messages.extend(result.messages)
    return Applied(tree, tuple(messages))
