"""Guided edits (thesis Algorithms 7-14): values, and one pure `apply`.

`apply(tree, edit, registry)` returns an `Applied` (the new tree and a reply
that reads the change back) or raises an `EditError` whose message a
caregiver understands. The input tree is never changed, and an edit either
applies whole or not at all; `apply_all` extends that to a compound phrase.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Sequence, Union

from .applied import Applied
from .errors import EditError, InvalidName, WrongSkillKind
from .guided import (
    behaviour,
    behaviours,
    chain_steps,
    goal_conditions,
    is_chain,
    make_chain,
    plural,
    step_address,
    steps_node,
    with_goal_conditions,
    with_steps,
)
from .model import IdSource, Kind, Node, Role, Tree, check_tree_name, replace_node
from .registry import SkillKind, SkillRegistry
from .targets import After, Before, Index, NodeRef, Place, Position, Target, resolve

__all__ = [
    "AddAction",
    "AddCondition",
    "AddChain",
    "Remove",
    "Move",
    "AddAlternative",
    "Edit",
    "Applied",
    "apply",
    "apply_all",
]


@dataclass(frozen=True, slots=True)
class AddAction:
    skill: str
    at: Position = None
    behaviour: int = 0


@dataclass(frozen=True, slots=True)
class AddCondition:
    """A goal condition: "the task is done when ..."."""

    condition: str
    behaviour: int = 0


@dataclass(frozen=True, slots=True)
class AddChain:
    """ "check if CONDITION, otherwise ACTIONS" — inserted, or replacing a step."""

    condition: str
    actions: tuple[str, ...]
    at: Position = None
    replace: Target | None = None
    behaviour: int = 0


@dataclass(frozen=True, slots=True)
class Remove:
    target: Target


@dataclass(frozen=True, slots=True)
class Move:
    target: Target
    at: Position


@dataclass(frozen=True, slots=True)
class AddAlternative:
    """Load a saved tree's behaviour as an alternative (thesis Algorithm 14)."""

    name: str
    tree: Tree


Edit = Union[AddAction, AddCondition, AddChain, Remove, Move, AddAlternative]


def apply(tree: Tree, edit: object, registry: SkillRegistry) -> Applied:
    """Apply one edit. Raises `EditError` (or `UnknownSkill`) and changes nothing on failure."""
    handler = _HANDLERS.get(type(edit))
    if handler is None:
        from .expert import apply_expert  # expert edits share this entry point

        return apply_expert(tree, edit, registry)
    ids = IdSource.after(tree)
    root, message = handler(tree, edit, registry, ids)
    return Applied(replace(tree, root=root, next_id=ids.next_id), (message,))


def apply_all(tree: Tree, edits: Sequence[object], registry: SkillRegistry) -> Applied:
    """Apply a compound phrase: all edits, or none (the first error is raised)."""
    messages: list[str] = []
    current = tree
    for edit in edits:
        result = apply(current, edit, registry)
        current = result.tree
        messages.extend(result.messages)
    return Applied(current, tuple(messages))


# -- helpers -----------------------------------------------------------------


def _q(registry: SkillRegistry, skill: str | None) -> str:
    return f"'{registry.name(skill)}'"


def _require(registry: SkillRegistry, skill: str, kind: SkillKind) -> None:
    spec = registry.spec(skill)  # UnknownSkill names it, with suggestions
    if spec.kind is kind:
        return
    if kind is SkillKind.ACTION:
        raise WrongSkillKind(
            f"'{spec.name}' is something to check, not something to do. "
            f"Say 'the task is done when {spec.name}' or 'check if {spec.name}, otherwise ...'."
        )
    raise WrongSkillKind(f"'{spec.name}' is something to do, not something to check.")


def _leaf(skill: str, kind: Kind, ids: IdSource) -> Node:
    return Node(ids.new(), kind, skill=skill)


def _describe(node: Node, registry: SkillRegistry) -> str:
    if is_chain(node):
        actions = ", ".join(_q(registry, s.skill) if s.is_leaf else "a check" for s in chain_steps(node))
        return f"check {_q(registry, node.children[0].skill)}, otherwise {actions}"
    return _q(registry, node.skill)


def _whole_position(at: Index) -> None:
    # 'position 4.5' or a bool from a loose reader must never reach list arithmetic.
    if isinstance(at.n, bool) or not isinstance(at.n, int):
        raise EditError(f"Positions are whole numbers, such as 'position 2', not {at.n!r}.")


def _insertion(tree: Tree, at: Position, behaviour_index: int, registry: SkillRegistry) -> tuple[Node, int, tuple[int, ...]]:
    """Where a new step goes: (owner of the list, 0-based index, owner's path)."""
    if at is None:
        owner = steps_node(behaviour(tree, behaviour_index))
        return owner, len(owner.children), ()
    if isinstance(at, Index):
        _whole_position(at)
        if at.within is None:
            owner, prefix = steps_node(behaviour(tree, at.behaviour)), ()
        else:
            place = resolve(tree, at.within, registry)
            if place.kind != "step" or not is_chain(place.node):
                raise EditError(f"{place.address.capitalize()} is not a check with steps of its own.")
            owner, prefix = place.node, place.entry.path
        count = len(owner.children) if owner.role is Role.STEPS else len(chain_steps(owner))
        if not 1 <= at.n <= count + 1:
            where = f"in {step_address(prefix)}" if prefix else "in the tree"
            raise EditError(
                f"There is no position {at.n} {where}: it has {plural(count, 'step')}, so positions 1 to {count + 1}."
            )
        return owner, at.n - 1, prefix
    if isinstance(at, (Before, After)):
        place = resolve(tree, at.target, registry)
        if place.kind != "step":
            raise EditError(f"New steps go among the steps; {place.address} is not a step.")
        entry = place.entry
        offset = 0 if isinstance(at, Before) else 1
        return entry.within.owner, entry.index + offset, entry.within.prefix
    raise TypeError(f"not a position: {at!r}")


def _steps_of(owner: Node) -> list[Node]:
    return list(owner.children) if owner.role is Role.STEPS else list(chain_steps(owner))


def _insert_step(tree: Tree, root: Node, new: Node, at: Position, behaviour_index: int,
                 registry: SkillRegistry, ids: IdSource) -> tuple[Node, str]:
    view = replace(tree, root=root)
    owner, index, prefix = _insertion(view, at, behaviour_index, registry)
    steps = _steps_of(owner)
    steps.insert(index, new)
    b = _behaviour_of(view, owner)
    return with_steps(root, owner, steps, ids), step_address(prefix + (index + 1,), b)


def _behaviour_of(tree: Tree, node: Node) -> int:
    for b, beh in enumerate(behaviours(tree)):
        if any(n.id == node.id for n in beh.walk()):
            return b
    return 0


# -- handlers ----------------------------------------------------------------


def _add_action(tree: Tree, edit: AddAction, registry: SkillRegistry, ids: IdSource) -> tuple[Node, str]:
    _require(registry, edit.skill, SkillKind.ACTION)
    new = _leaf(edit.skill, Kind.ACTION, ids)
    root, address = _insert_step(tree, tree.root, new, edit.at, edit.behaviour, registry, ids)
    return root, f"Added {_q(registry, edit.skill)} as {address}."


def _add_condition(tree: Tree, edit: AddCondition, registry: SkillRegistry, ids: IdSource) -> tuple[Node, str]:
    _require(registry, edit.condition, SkillKind.CONDITION)
    beh = behaviour(tree, edit.behaviour)
    conditions = goal_conditions(beh)
    if any(c.skill == edit.condition for c in conditions):
        raise EditError(f"The task is already done when {_q(registry, edit.condition)}.")
    new = _leaf(edit.condition, Kind.CONDITION, ids)
    root = with_goal_conditions(tree.root, beh, conditions + (new,), ids)
    if conditions:
        return root, f"Added goal condition {len(conditions) + 1}: the task is done when {_q(registry, edit.condition)} too."
    return root, f"The task is now done when {_q(registry, edit.condition)}."


def _add_chain(tree: Tree, edit: AddChain, registry: SkillRegistry, ids: IdSource) -> tuple[Node, str]:
    _require(registry, edit.condition, SkillKind.CONDITION)
    if not edit.actions:
        raise EditError("A check needs at least one thing to do when it is not true.")
    for action in edit.actions:
        _require(registry, action, SkillKind.ACTION)
    condition = _leaf(edit.condition, Kind.CONDITION, ids)
    actions = tuple(_leaf(a, Kind.ACTION, ids) for a in edit.actions)
    chain = make_chain(condition, actions, ids)
    if edit.replace is not None:
        place = resolve(tree, edit.replace, registry)
        if place.kind != "step":
            raise EditError(f"Only a step can be made robust; {place.address} is not a step.")
        root = replace_node(tree.root, place.node.id, chain)
        return root, f"Made {place.address} robust: {_describe(chain, registry)}."
    root, address = _insert_step(tree, tree.root, chain, edit.at, edit.behaviour, registry, ids)
    return root, f"Added {address}: {_describe(chain, registry)}."


def _remove_place(tree: Tree, place: Place, registry: SkillRegistry, ids: IdSource) -> Node:
    if place.kind == "alternative":
        return replace_node(tree.root, place.node.id, None)
    if place.kind == "goal":
        beh = behaviour(tree, place.behaviour)
        remaining = tuple(c for c in goal_conditions(beh) if c.id != place.node.id)
        return with_goal_conditions(tree.root, beh, remaining, ids)
    entry = place.entry
    steps = [s for s in entry.within.steps if s.id != place.node.id]
    if not steps and entry.within.owner.role is Role.CHAIN:
        chain_address = step_address(entry.within.prefix, place.behaviour)
        raise EditError(
            f"{place.address.capitalize()} is the only thing {chain_address} does when its check fails. "
            f"Remove {chain_address} to remove the whole check."
        )
    return with_steps(tree.root, entry.within.owner, steps, ids)


def _remove(tree: Tree, edit: Remove, registry: SkillRegistry, ids: IdSource) -> tuple[Node, str]:
    place = resolve(tree, edit.target, registry)
    root = _remove_place(tree, place, registry, ids)
    if place.kind == "alternative":
        return root, f"Removed {place.address}, '{place.node.label}'."
    if is_chain(place.node):
        return root, f"Removed {place.address}, the check {_q(registry, place.node.children[0].skill)} and what it does."
    return root, f"Removed {place.address}, {_q(registry, place.node.skill)}."


def _move(tree: Tree, edit: Move, registry: SkillRegistry, ids: IdSource) -> tuple[Node, str]:
    place = resolve(tree, edit.target, registry)
    if place.kind != "step":
        raise EditError(f"Only steps can be moved; {place.address} is not a step.")
    moved = place.node
    at = edit.at
    if isinstance(at, (Before, After)):
        anchor = resolve(tree, at.target, registry)
        if any(n.id == anchor.node.id for n in moved.walk()):
            raise EditError(f"{place.address.capitalize()} cannot be moved next to itself or into itself.")
        # Numbers shift once the step is taken out; hold on to the anchor by id.
        at = type(at)(NodeRef(anchor.node.id))
    elif isinstance(at, Index) and at.within is not None:
        _whole_position(at)
        chain = resolve(tree, at.within, registry)
        if any(n.id == chain.node.id for n in moved.walk()):
            raise EditError(f"{place.address.capitalize()} cannot be moved into itself.")
        at = Index(at.n, at.behaviour, NodeRef(chain.node.id))
    # Index positions count in the list as the operator sees it after the move.
    without = _remove_place(tree, place, registry, ids)
    view = replace(tree, root=without)
    if isinstance(at, Index) and at.within is None:
        _whole_position(at)
        count = len(steps_node(behaviour(view, at.behaviour)).children)
        if not 1 <= at.n <= count + 1:
            total = count + (1 if place.entry.within.owner.role is Role.STEPS else 0)
            raise EditError(f"There is no position {at.n}; the tree has {total} steps.")
    root, address = _insert_step(view, without, moved, at, place.behaviour, registry, ids)
    return root, f"Moved {_describe(moved, registry)} from {place.address} to {address}."


def _add_alternative(tree: Tree, edit: AddAlternative, registry: SkillRegistry, ids: IdSource) -> tuple[Node, str]:
    try:
        check_tree_name(edit.name)  # it becomes the alternative's label, which is saved and journaled
    except InvalidName as exc:
        raise EditError(exc.message) from None
    source = behaviour(edit.tree, 0)  # its taught behaviour; raises for non-guided trees
    for node in source.walk():
        if node.is_leaf:
            registry.spec(node.skill or "")
    alternative = _reidentify(source, ids)
    alternative = replace(alternative, role=Role.ALTERNATIVE, label=edit.name)
    root = tree.root
    kids = list(root.children)
    final_reset = max((i for i, c in enumerate(kids) if c.role is Role.RESET), default=len(kids))
    kids.insert(final_reset, alternative)
    count = sum(1 for c in kids if c.role is Role.ALTERNATIVE)
    return root.with_children(kids), f"Added '{edit.name}' as alternative {count}."


def _reidentify(node: Node, ids: IdSource) -> Node:
    """A copy with fresh ids, so a loaded tree never collides with this one."""
    return replace(node, id=ids.new(), children=tuple(_reidentify(c, ids) for c in node.children))


_HANDLERS = {
    AddAction: _add_action,
    AddCondition: _add_condition,
    AddChain: _add_chain,
    Remove: _remove,
    Move: _move,
    AddAlternative: _add_alternative,
}
