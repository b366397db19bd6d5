"""Expert edits (thesis Proposition 2): any node kind, anywhere, same model.

Nodes are addressed by id (`NodeRef`) or by any guided target. Children
positions are 1-based like everything a person sees. An expert edit marks the
tree `Mode.EXPERT`: roles stay as hints, and guided edits keep working where
the parts they need are still there.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Union

from .errors import EditError, NoSuchTarget
from .guided import with_article
from .model import COMPOSITES, DECORATORS, LEAVES, IdSource, Kind, Mode, Node, Tree, find_path, replace_node
from .applied import Applied
from .registry import SkillRegistry
from .targets import NodeRef, Target, resolve

__all__ = ["AddNode", "Wrap", "Unwrap", "MoveNode", "RemoveNode", "ExpertEdit", "apply_expert", "PARALLEL_POLICIES"]

PARALLEL_POLICIES = ("all", "one")


@dataclass(frozen=True, slots=True)
class AddNode:
    """A new node as child `index` (1-based; None appends) of `parent`.

    Leaves need `skill`; composites start empty; an inverter needs a child, so
    it is placed with `Wrap` instead.
    """

    kind: Kind
    parent: Target
    index: int | None = None
    skill: str | None = None
    label: str = ""
    policy: str | None = None


@dataclass(frozen=True, slots=True)
class Wrap:
    """Put `target` inside a new sequence, fallback, parallel or inverter."""

    target: Target
    kind: Kind
    label: str = ""
    policy: str | None = None


@dataclass(frozen=True, slots=True)
class Unwrap:
    """Replace a control node by its children."""

    target: Target


@dataclass(frozen=True, slots=True)
class MoveNode:
    target: Target
    parent: Target
    index: int | None = None


@dataclass(frozen=True, slots=True)
class RemoveNode:
    target: Target


ExpertEdit = Union[AddNode, Wrap, Unwrap, MoveNode, RemoveNode]


def _node(tree: Tree, target: Target, registry: SkillRegistry) -> Node:
    if isinstance(target, NodeRef):
        node = tree.node(target.id)
        if node is None:
            raise NoSuchTarget(f"There is no node {target.id} in the tree.")
        return node
    return resolve(tree, target, registry).node


def _label(node: Node, registry: SkillRegistry) -> str:
    return f"'{registry.name(node.skill)}'" if node.is_leaf else f"the {node.kind} {node.id}"


def _check_policy(kind: Kind, policy: str | None) -> str | None:
    if kind is not Kind.PARALLEL:
        return None
    policy = policy or "all"
    if policy not in PARALLEL_POLICIES:
        raise EditError(f"A parallel succeeds when 'all' or 'one' of its children succeed, not '{policy}'.")
    return policy


def _can_hold(parent: Node, extra: int = 1) -> None:
    if parent.kind in LEAVES:
        raise EditError(f"{parent.kind.value.capitalize()} {parent.id} cannot hold other nodes.")
    if parent.kind in DECORATORS and len(parent.children) + extra > 1:
        raise EditError(f"The inverter {parent.id} holds exactly one node.")


def _insert(root: Node, parent: Node, node: Node, index: int | None) -> Node:
    kids = list(parent.children)
    position = len(kids) + 1 if index is None else index
    if not 1 <= position <= len(kids) + 1:
        raise EditError(f"Node {parent.id} has {len(kids)} children, so positions 1 to {len(kids) + 1}.")
    kids.insert(position - 1, node)
    return replace_node(root, parent.id, parent.with_children(kids))


def _add_node(tree: Tree, edit: AddNode, registry: SkillRegistry, ids: IdSource) -> tuple[Node, str]:
    parent = _node(tree, edit.parent, registry)
    _can_hold(parent)
    if edit.kind in LEAVES:
        if not edit.skill:
            raise EditError(f"A new {edit.kind} needs a skill.")
        spec = registry.spec(edit.skill)
        if spec.kind.value != edit.kind.value:
            raise EditError(f"'{spec.name}' is {with_article(spec.kind.value)}, not {with_article(edit.kind.value)}.")
        node = Node(ids.new(), edit.kind, skill=edit.skill)
    elif edit.kind in DECORATORS:
        raise EditError("An inverter needs something to invert: wrap an existing node instead.")
    else:
        node = Node(ids.new(), edit.kind, label=edit.label, policy=_check_policy(edit.kind, edit.policy))
    root = _insert(tree.root, parent, node, edit.index)
    return root, f"Added {_label(node, registry)} under {_label(parent, registry)}."


def _wrap(tree: Tree, edit: Wrap, registry: SkillRegistry, ids: IdSource) -> tuple[Node, str]:
    if edit.kind not in COMPOSITES | DECORATORS:
        raise EditError("Only a sequence, fallback, parallel or inverter can wrap a node.")
    node = _node(tree, edit.target, registry)
    wrapper = Node(ids.new(), edit.kind, label=edit.label, policy=_check_policy(edit.kind, edit.policy), children=(node,))
    return replace_node(tree.root, node.id, wrapper), f"Put {_label(node, registry)} inside a new {edit.kind}."


def _unwrap(tree: Tree, edit: Unwrap, registry: SkillRegistry, ids: IdSource) -> tuple[Node, str]:
    node = _node(tree, edit.target, registry)
    if node.is_leaf:
        raise EditError(f"{_label(node, registry).capitalize()} is not a control node; there is nothing to unwrap.")
    path = find_path(tree.root, node.id) or []
    if len(path) == 1:
        if len(node.children) != 1:
            raise EditError("The root can only be unwrapped when it has exactly one child.")
        return node.children[0], f"Removed the root {node.kind}; its child is the root now."
    parent = path[-2]
    if parent.kind in DECORATORS and len(node.children) != 1:
        raise EditError(f"The inverter {parent.id} holds exactly one node; {node.id} has {len(node.children)}.")
    return replace_node(tree.root, node.id, node.children), f"Removed {_label(node, registry)}; its children took its place."


def _move_node(tree: Tree, edit: MoveNode, registry: SkillRegistry, ids: IdSource) -> tuple[Node, str]:
    node = _node(tree, edit.target, registry)
    parent = _node(tree, edit.parent, registry)
    if node.id == tree.root.id:
        raise EditError("The root cannot be moved.")
    if any(n.id == parent.id for n in node.walk()):
        raise EditError(f"{_label(node, registry).capitalize()} cannot be moved into itself.")
    without = replace_node(tree.root, node.id, None)
    new_parent = next(n for n in without.walk() if n.id == parent.id)
    _can_hold(new_parent)
    return _insert(without, new_parent, node, edit.index), f"Moved {_label(node, registry)} under {_label(parent, registry)}."


def _remove_node(tree: Tree, edit: RemoveNode, registry: SkillRegistry, ids: IdSource) -> tuple[Node, str]:
    node = _node(tree, edit.target, registry)
    path = find_path(tree.root, node.id) or []
    if len(path) == 1:
        raise EditError("The root cannot be removed; start a new tree instead.")
    if path[-2].kind in DECORATORS:
        raise EditError(f"The inverter {path[-2].id} needs its child; unwrap or remove the inverter instead.")
    return replace_node(tree.root, node.id, None), f"Removed {_label(node, registry)}."


_HANDLERS = {AddNode: _add_node, Wrap: _wrap, Unwrap: _unwrap, MoveNode: _move_node, RemoveNode: _remove_node}


def apply_expert(tree: Tree, edit: object, registry: SkillRegistry) -> Applied:
    """Apply an expert edit; the result is an expert-mode tree."""
    handler = _HANDLERS.get(type(edit))
    if handler is None:
        raise TypeError(f"not an edit: {edit!r}")
    ids = IdSource.after(tree)
    root, message = handler(tree, edit, registry, ids)
    return Applied(replace(tree, root=root, mode=Mode.EXPERT, next_id=ids.next_id), (message,))
