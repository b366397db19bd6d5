"""How an edit says *which* node and *where*: targets and positions.

These mirror the JSON of DESIGN.md §6: a target is `{"step": N}`,
`{"condition": N}`, `{"alternative": N}`, `{"name": ID}` or `{"last": true}`;
a position is `null` (append), `{"index": N}`, `{"before": ...}` or
`{"after": ...}`. All numbers a person sees are 1-based.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Union

from .errors import AmbiguousTarget, NoSuchTarget
from .guided import (
    StepEntry,
    all_steps,
    behaviour,
    behaviour_label,
    behaviours,
    chain_condition,
    goal_conditions,
    is_chain,
    plural,
    step_address,
    steps_node,
)
from .model import Node, Tree
from .registry import SkillRegistry

__all__ = [
    "Step",
    "Condition",
    "Alternative",
    "Named",
    "Last",
    "NodeRef",
    "Target",
    "Index",
    "Before",
    "After",
    "Position",
    "Place",
    "resolve",
    "resolve_step",
]


@dataclass(frozen=True, slots=True)
class Step:
    """A step by number; `path=(2, 1)` is step 2.1 (inside the chain at step 2)."""

    path: tuple[int, ...]
    behaviour: int = 0

    def __init__(self, *path: int, behaviour: int = 0) -> None:
        if len(path) == 1 and isinstance(path[0], tuple):
            path = path[0]
        object.__setattr__(self, "path", tuple(int(p) for p in path))
        object.__setattr__(self, "behaviour", behaviour)


@dataclass(frozen=True, slots=True)
class Condition:
    """A goal condition by number."""

    index: int
    behaviour: int = 0


@dataclass(frozen=True, slots=True)
class Alternative:
    index: int


@dataclass(frozen=True, slots=True)
class Named:
    """The step running `skill`, or the chain (or goal) whose condition it is."""

    skill: str
    behaviour: int = 0


@dataclass(frozen=True, slots=True)
class Last:
    """The last top-level step."""

    behaviour: int = 0


@dataclass(frozen=True, slots=True)
class NodeRef:
    """Any node by its stable id (expert edits, tools)."""

    id: str


Target = Union[Step, Condition, Alternative, Named, Last, NodeRef]


@dataclass(frozen=True, slots=True)
class Index:
    """Position `n` (1-based) in the top-level steps, or in the chain `within`."""

    n: int
    behaviour: int = 0
    within: Target | None = None


@dataclass(frozen=True, slots=True)
class Before:
    target: Target


@dataclass(frozen=True, slots=True)
class After:
    target: Target


Position = Union[Index, Before, After, None]


@dataclass(frozen=True, slots=True)
class Place:
    """Where a target was found. `kind` is "step", "goal" or "alternative"."""

    kind: str
    node: Node
    address: str
    behaviour: int
    entry: StepEntry | None = None  # for steps


def _quote(registry: SkillRegistry, skill: str) -> str:
    return f"'{registry.name(skill)}'"


def resolve_step(tree: Tree, path: tuple[int, ...], behaviour_index: int = 0) -> StepEntry:
    beh = behaviour(tree, behaviour_index)
    entries = {e.path: e for e in all_steps(beh)}
    if path in entries:
        return entries[path]
    where = behaviour_label(behaviour_index)
    if len(path) == 1:
        count = len(steps_node(beh).children)
        if count == 0:
            raise NoSuchTarget(f"There is no step {path[0]}{where}; the tree has no steps yet.")
        raise NoSuchTarget(f"There is no step {path[0]}{where}; the tree has {plural(count, 'step')}.")
    parent = entries.get(path[:-1])
    parent_name = step_address(path[:-1], behaviour_index)
    if parent is None:
        return resolve_step(tree, path[:-1], behaviour_index)  # raises for the missing parent
    if not is_chain(parent.node):
        raise NoSuchTarget(f"There is no {step_address(path, behaviour_index)}: {parent_name} is a single action.")
    inner = sum(1 for e in entries if e[:-1] == path[:-1])
    raise NoSuchTarget(
        f"There is no {step_address(path, behaviour_index)}; {parent_name} has {plural(inner, 'step')} inside."
    )


def resolve(tree: Tree, target: Target, registry: SkillRegistry) -> Place:
    """Find a target in a guided tree, or raise a message that says why not."""
    if isinstance(target, Step):
        if not target.path or any(p < 1 for p in target.path):
            raise NoSuchTarget("Steps are numbered from 1.")
        entry = resolve_step(tree, target.path, target.behaviour)
        return Place("step", entry.node, step_address(entry.path, target.behaviour), target.behaviour, entry)
    if isinstance(target, Last):
        beh = behaviour(tree, target.behaviour)
        count = len(steps_node(beh).children)
        if count == 0:
            raise NoSuchTarget("The tree has no steps yet.")
        return resolve(tree, Step(count, behaviour=target.behaviour), registry)
    if isinstance(target, Condition):
        beh = behaviour(tree, target.behaviour)
        conditions = goal_conditions(beh)
        if not conditions:
            raise NoSuchTarget("The task has no goal conditions yet.")
        if not 1 <= target.index <= len(conditions):
            raise NoSuchTarget(
                f"There is no goal condition {target.index}; the task has {plural(len(conditions), 'goal condition')}."
            )
        where = behaviour_label(target.behaviour)
        return Place("goal", conditions[target.index - 1], f"goal condition {target.index}{where}", target.behaviour)
    if isinstance(target, Alternative):
        count = len(behaviours(tree)) - 1
        if not 1 <= target.index <= count:
            raise NoSuchTarget(
                f"There is no alternative {target.index}; the tree has {plural(count, 'alternative')}."
                if count else "The tree has no alternatives."
            )
        node = behaviour(tree, target.index)
        return Place("alternative", node, f"alternative {target.index}", target.index)
    if isinstance(target, Named):
        return _resolve_named(tree, target, registry)
    if isinstance(target, NodeRef):
        return _resolve_node_ref(tree, target, registry)
    raise TypeError(f"not a target: {target!r}")


def _resolve_named(tree: Tree, target: Named, registry: SkillRegistry) -> Place:
    beh = behaviour(tree, target.behaviour)
    where = behaviour_label(target.behaviour)
    places: list[Place] = []
    for i, cond in enumerate(goal_conditions(beh), start=1):
        if cond.skill == target.skill:
            places.append(Place("goal", cond, f"goal condition {i}{where}", target.behaviour))
    for entry in all_steps(beh):
        node = entry.node
        runs = node.skill == target.skill or (is_chain(node) and chain_condition(node).skill == target.skill)
        if runs:
            places.append(Place("step", node, step_address(entry.path, target.behaviour), target.behaviour, entry))
    name = _quote(registry, target.skill)
    if not places:
        raise NoSuchTarget(f"There is no step with {name} in the tree{where}.")
    if len(places) > 1:
        candidates = tuple(p.address for p in places)
        listed = ", ".join(candidates[:-1]) + " and " + candidates[-1]
        raise AmbiguousTarget(f"{name} is at {listed}. Which one do you mean?", candidates)
    return places[0]


def _resolve_node_ref(tree: Tree, target: NodeRef, registry: SkillRegistry) -> Place:
    for b, beh in enumerate(behaviours(tree)):
        if b and beh.id == target.id:
            return Place("alternative", beh, f"alternative {b}", b)
        for i, cond in enumerate(goal_conditions(beh), start=1):
            if cond.id == target.id:
                return Place("goal", cond, f"goal condition {i}{behaviour_label(b)}", b)
        for entry in all_steps(beh):
            if entry.node.id == target.id:
                return Place("step", entry.node, step_address(entry.path, b), b, entry)
    if tree.node(target.id) is None:
        raise NoSuchTarget(f"There is no node {target.id} in the tree.")
    raise NoSuchTarget(
        f"Node {target.id} is part of the structure BTUF builds for every task, "
        "not a step or goal; guided edits cannot change it."
    )
