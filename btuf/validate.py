"""Rules a tree must keep: general shape, the guided base structure, skills.

Errors name the node by the address a person sees ("step 2") when it has one,
otherwise by its id and path.
"""

from __future__ import annotations

from typing import Callable

from .errors import BTUFError, InvalidTree, UnknownSkill
from .guided import addresses, behaviours, goal_conditions, steps_node, with_article
from .model import DECORATORS, LEAVES, Kind, Mode, Node, Role, Tree
from .registry import SkillRegistry

__all__ = ["MAX_DEPTH", "MAX_NODES", "check_tree", "check_shape", "check_guided", "check_skills", "tree_warnings"]

MAX_DEPTH = 48
MAX_NODES = 5000


def _where(tree: Tree, node: Node, names: dict[str, str] | None = None) -> str:
    names = addresses(tree) if names is None else names
    return names.get(node.id, f"node {node.id}")


def check_shape(tree: Tree) -> None:
    """Rules for every tree: bounded, unique ids, leaves with skills, inverters with one child."""
    if tree.root.depth() > MAX_DEPTH:
        raise InvalidTree(f"The tree is nested more than {MAX_DEPTH} levels deep.")
    seen: set[str] = set()
    count = 0
    for node in tree.nodes():
        count += 1
        if count > MAX_NODES:
            raise InvalidTree(f"The tree has more than {MAX_NODES} nodes.")
        if node.id in seen:
            raise InvalidTree(f"Two nodes share the id {node.id}.")
        seen.add(node.id)
        if node.kind in LEAVES:
            if node.children:
                raise InvalidTree(f"The {node.kind} {node.id} cannot have children.")
            if not node.skill:
                raise InvalidTree(f"The {node.kind} {node.id} names no skill.")
        elif node.kind in DECORATORS and len(node.children) != 1:
            raise InvalidTree(f"The inverter {node.id} must hold exactly one node, not {len(node.children)}.")
        if node.kind is Kind.PARALLEL and node.policy not in ("all", "one"):
            raise InvalidTree(f"The parallel {node.id} needs a policy of 'all' or 'one'.")


def _fail(message: str) -> InvalidTree:
    return InvalidTree(f"The tree does not have BTUF's guided structure: {message}.")


def _is(node: Node, kind: Kind, role: Role | None) -> bool:
    return node.kind is kind and node.role is role


def _check_steps(steps: tuple[Node, ...], where: str) -> None:
    for step in steps:
        if _is(step, Kind.ACTION, None):
            continue
        if _is(step, Kind.FALLBACK, Role.CHAIN):
            _check_chain(step)
            continue
        raise _fail(f"{where} may hold only actions and checks, not the {step.kind} {step.id}")


def _check_chain(chain: Node) -> None:
    kids = chain.children
    if len(kids) != 2 or not _is(kids[0], Kind.CONDITION, None):
        raise _fail(f"the check {chain.id} must be one condition followed by what to do otherwise")
    body = kids[1]
    if body.role is Role.BODY:
        if body.kind is not Kind.SEQUENCE or len(body.children) < 2:
            raise _fail(f"the steps {body.id} of check {chain.id} must be a sequence of two or more")
        _check_steps(body.children, f"check {chain.id}")
    else:
        _check_steps((body,), f"check {chain.id}")


def _check_behaviour(beh: Node) -> None:
    kids = beh.children
    if len(kids) != 2 or not _is(kids[0], Kind.FALLBACK, Role.GOAL) or not _is(kids[1], Kind.ACTION, Role.RESET):
        raise _fail(f"the behaviour {beh.id} must be its goal followed by a reset")
    goal = kids[0].children
    if not goal or not _is(goal[-1], Kind.SEQUENCE, Role.STEPS):
        raise _fail(f"the goal {kids[0].id} must end with the list of steps")
    head = goal[:-1]
    if len(head) > 1:
        raise _fail(f"the goal {kids[0].id} holds its conditions in one place")
    if head:
        group = head[0]
        if _is(group, Kind.SEQUENCE, Role.GOALS):
            if len(group.children) < 2 or not all(_is(c, Kind.CONDITION, None) for c in group.children):
                raise _fail(f"the goal conditions {group.id} must be two or more conditions")
        elif not _is(group, Kind.CONDITION, None):
            raise _fail(f"the goal {kids[0].id} may only be checked by conditions")
    _check_steps(goal[-1].children, "the list of steps")


def check_guided(tree: Tree) -> None:
    """The base structure of DESIGN.md §2, with roles where they belong."""
    root = tree.root
    if not _is(root, Kind.FALLBACK, Role.ROOT):
        raise _fail("the root must be the root fallback")
    kids = root.children
    if len(kids) < 2 or not _is(kids[0], Kind.SEQUENCE, Role.BEHAVIOUR) or not _is(kids[-1], Kind.ACTION, Role.RESET):
        raise _fail("the root must hold the behaviour, any alternatives, then the final reset")
    _check_behaviour(kids[0])
    for alt in kids[1:-1]:
        if not _is(alt, Kind.SEQUENCE, Role.ALTERNATIVE):
            raise _fail(f"only alternatives may sit between the behaviour and the final reset, not {alt.id}")
        _check_behaviour(alt)


def check_skills(tree: Tree, registry: SkillRegistry) -> None:
    """Every leaf names a registered skill of the matching kind."""
    names = None
    for node in tree.nodes():
        if node.kind not in LEAVES:
            continue
        if node.skill not in registry:
            names = addresses(tree) if names is None else names
            suggestions = registry.suggest(node.skill or "")
            hint = f" Did you mean {suggestions[0]}?" if suggestions else ""
            raise UnknownSkill(
                f"{_where(tree, node, names).capitalize()} uses the unknown skill '{node.skill}'.{hint}",
                node.skill or "",
                suggestions,
            )
        spec = registry.spec(node.skill)
        if spec.kind.value != node.kind.value:
            names = addresses(tree) if names is None else names
            raise InvalidTree(
                f"{_where(tree, node, names).capitalize()} uses '{spec.name}' as a {node.kind}, "
                f"but it is {with_article(spec.kind.value)}."
            )
        if node.role is Role.RESET and node.kind is not Kind.ACTION:
            raise InvalidTree(f"The reset {node.id} must be an action.")


def check_tree(tree: Tree, registry: SkillRegistry | None = None) -> None:
    """All rules that apply to this tree: shape, guided structure, skills."""
    check_shape(tree)
    if tree.mode is Mode.GUIDED:
        check_guided(tree)
    if registry is not None:
        check_skills(tree, registry)


def tree_warnings(tree: Tree, registry: SkillRegistry | None = None,
                  holds_at_start: Callable[[str], bool] | None = None) -> list[str]:
    """What is allowed but probably not meant: a behaviour with no steps, a goal already met.

    `holds_at_start(condition_id)` says whether a condition holds in the
    scenario's starting world (the caller builds that world; the core has
    none). Without it, only what the tree alone shows is reported.
    """
    def say(skill: str | None) -> str:
        return registry.name(skill) if registry is not None and skill in registry else str(skill)

    try:
        found = behaviours(tree)
    except BTUFError:  # an expert tree: it does nothing if it has no actions besides the resets
        if not any(n.kind is Kind.ACTION and n.role is not Role.RESET for n in tree.nodes()):
            return ["The tree has no actions, so running it does nothing."]
        return []
    warnings: list[str] = []
    for index, beh in enumerate(found):
        whose = "The tree" if index == 0 else f"Alternative {index}"
        try:
            steps = steps_node(beh).children
            goals = goal_conditions(beh)
        except BTUFError:
            continue
        if not steps:
            warnings.append(f"{whose} has no steps, so running it does nothing.")
        if holds_at_start is not None and goals and all(holds_at_start(str(c.skill)) for c in goals):
            met = " and ".join(f"'{say(c.skill)}'" for c in goals)
            warnings.append(
                f"{whose}'s goal ({met}) already holds at the start, so its steps are skipped "
                "and a run succeeds without doing anything."
            )
    return warnings
