"""Reading and rewriting the parts of a guided tree by role.

Steps are numbered the way the operator sees them: "step 2" is the second
child of the steps sequence, "step 2.1" the first step inside the chain at
step 2. Alternatives are behaviour 1, 2, ...; behaviour 0 is the taught one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator

from .errors import EditError, NoSuchTarget
from .model import IdSource, Kind, Node, Role, Tree, replace_node

__all__ = [
    "StepList",
    "StepEntry",
    "behaviours",
    "behaviour",
    "goal_node",
    "steps_node",
    "goal_conditions",
    "chain_condition",
    "chain_steps",
    "step_lists",
    "all_steps",
    "step_address",
    "addresses",
    "with_steps",
    "with_goal_conditions",
    "make_chain",
    "plural",
    "with_article",
]


def plural(n: int, word: str) -> str:
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def with_article(word: str) -> str:
    """ "action" -> "an action", "condition" -> "a condition"."""
    return f"an {word}" if word[:1] in ("a", "e", "i", "o", "u") else f"a {word}"


@dataclass(frozen=True, slots=True)
class StepList:
    """An ordered list of steps and the node that owns it (steps or a chain)."""

    owner: Node
    steps: tuple[Node, ...]
    prefix: tuple[int, ...]  # path of the owning chain; () for the top level


@dataclass(frozen=True, slots=True)
class StepEntry:
    path: tuple[int, ...]
    node: Node
    within: StepList
    index: int  # 0-based position in `within.steps`


def _structure_error(what: str) -> EditError:
    return EditError(
        f"This tree has no {what} (it was changed in expert mode or imported), "
        "so guided edits cannot place anything there. Use expert edits instead."
    )


def behaviours(tree: Tree) -> list[Node]:
    """[the taught behaviour, alternative 1, alternative 2, ...]."""
    root = tree.root
    if root.role is not Role.ROOT:
        raise _structure_error("base structure")
    main = [c for c in root.children if c.role is Role.BEHAVIOUR]
    alternatives = [c for c in root.children if c.role is Role.ALTERNATIVE]
    if len(main) != 1:
        raise _structure_error("taught behaviour")
    return main + alternatives


def behaviour(tree: Tree, index: int) -> Node:
    found = behaviours(tree)
    if index < 0 or index >= len(found):
        alts = len(found) - 1
        raise NoSuchTarget(
            f"There is no alternative {index}; the tree has {plural(alts, 'alternative')}."
            if alts else f"There is no alternative {index}; the tree has no alternatives."
        )
    return found[index]


def behaviour_label(index: int) -> str:
    return "" if index == 0 else f" of alternative {index}"


def goal_node(beh: Node) -> Node:
    for child in beh.children:
        if child.role is Role.GOAL:
            return child
    raise _structure_error("goal")


def steps_node(beh: Node) -> Node:
    for child in goal_node(beh).children:
        if child.role is Role.STEPS:
            return child
    raise _structure_error("list of steps")


def goal_conditions(beh: Node) -> tuple[Node, ...]:
    conditions: list[Node] = []
    for child in goal_node(beh).children:
        if child.role is Role.GOALS:
            conditions.extend(child.children)
        elif child.kind is Kind.CONDITION:
            conditions.append(child)
    return tuple(conditions)


def chain_condition(chain: Node) -> Node:
    return chain.children[0]


def chain_steps(chain: Node) -> tuple[Node, ...]:
    body = chain.children[1:]
    if len(body) == 1 and body[0].role is Role.BODY:
        return body[0].children
    return tuple(body)


def is_chain(node: Node) -> bool:
    return node.role is Role.CHAIN and node.kind is Kind.FALLBACK and len(node.children) >= 2


def step_lists(beh: Node) -> Iterator[StepList]:
    """The top-level steps, then every chain's steps, depth first."""
    top = steps_node(beh)
    pending = [StepList(top, top.children, ())]
    while pending:
        current = pending.pop(0)
        yield current
        nested = []
        for i, step in enumerate(current.steps, start=1):
            if is_chain(step):
                nested.append(StepList(step, chain_steps(step), current.prefix + (i,)))
        pending[0:0] = nested


def all_steps(beh: Node) -> Iterator[StepEntry]:
    for lst in step_lists(beh):
        for i, step in enumerate(lst.steps):
            yield StepEntry(lst.prefix + (i + 1,), step, lst, i)


def step_address(path: tuple[int, ...], behaviour_index: int = 0) -> str:
    return "step " + ".".join(str(p) for p in path) + behaviour_label(behaviour_index)


def addresses(tree: Tree) -> dict[str, str]:
    """Node id -> the address a person sees ("step 2", "goal 1", "reset").

    Works on any tree: nodes outside the guided structure get no address.
    """
    result: dict[str, str] = {}
    try:
        found = behaviours(tree)
    except EditError:
        return result
    for b, beh in enumerate(found):
        suffix = behaviour_label(b)
        if b:
            result[beh.id] = f"alternative {b}"
        for child in beh.children:
            if child.role is Role.RESET:
                result[child.id] = "reset" + suffix
        try:
            for i, cond in enumerate(goal_conditions(beh), start=1):
                result[cond.id] = f"goal {i}{suffix}"
            for entry in all_steps(beh):
                result[entry.node.id] = step_address(entry.path, b)
                if is_chain(entry.node):
                    result[chain_condition(entry.node).id] = step_address(entry.path, b) + " check"
        except EditError:
            continue
    for child in tree.root.children:
        if child.role is Role.RESET:
            result[child.id] = "final reset"
    return result


def with_steps(root: Node, owner: Node, steps: tuple[Node, ...] | list[Node], ids: IdSource) -> Node:
    """Rewrite the steps of `owner` (the steps sequence or a chain).

    A chain keeps one step bare and wraps two or more in a `body` sequence, so
    a one-action chain costs no extra node (TBTN stays as small as the thesis's).
    """
    steps = tuple(steps)
    if owner.role is Role.STEPS:
        return replace_node(root, owner.id, owner.with_children(steps))
    if not steps:
        raise EditError("A check needs at least one thing to do when it is not true.")
    condition = chain_condition(owner)
    if len(steps) == 1:
        body: Node = steps[0]
    else:
        old = owner.children[1] if len(owner.children) == 2 and owner.children[1].role is Role.BODY else None
        body_id = old.id if old is not None else ids.new()
        body = Node(body_id, Kind.SEQUENCE, label="otherwise", role=Role.BODY, children=steps)
    return replace_node(root, owner.id, owner.with_children((condition, body)))


def with_goal_conditions(root: Node, beh: Node, conditions: tuple[Node, ...], ids: IdSource) -> Node:
    """Rewrite the goal: one condition bare, two or more in an all-of `goals` sequence."""
    goal = goal_node(beh)
    steps = steps_node(beh)
    old_group = next((c for c in goal.children if c.role is Role.GOALS), None)
    if not conditions:
        head: tuple[Node, ...] = ()
    elif len(conditions) == 1:
        head = (conditions[0],)
    else:
        group_id = old_group.id if old_group is not None else ids.new()
        head = (Node(group_id, Kind.SEQUENCE, label="all of", role=Role.GOALS, children=tuple(conditions)),)
    return replace_node(root, goal.id, goal.with_children(head + (steps,)))


def make_chain(condition: Node, steps: tuple[Node, ...], ids: IdSource, chain_id: str | None = None) -> Node:
    """A chain node: "check `condition`, otherwise do `steps`"."""
    placeholder = Node(chain_id or ids.new(), Kind.FALLBACK, label="check", role=Role.CHAIN, children=(condition,))
    # with_steps on a lone chain gives it the right body shape.
    return with_steps(placeholder, placeholder, steps, ids)
