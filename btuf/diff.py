"""What changed between two trees: nodes added, removed, moved, by stable id.

Node ids survive every edit (`btuf.model`), so a diff needs no tree matching:
an id only in `after` was added, an id only in `before` was removed. A node
in both was *moved* when its parent changed, or when its order among the
siblings that stayed changed. The fewest such nodes are reported (the
siblings outside a longest common subsequence), so inserting a step does
not report every later step as moved.

Two wrappers are transparent: a chain's `body` sequence and the goal's
`goals` sequence come and go by themselves as a list grows past one item
(`btuf.guided.with_steps`), so a step that merely gained or lost such a
wrapper is not moved. The wrappers themselves still show as added or
removed in the data; `describe()` leaves them out, as the operator never
placed them.

Places are the addresses people see ("step 2", "goal 1", "step 3 check");
a node outside the guided structure (expert trees) gets its 1-based path
from the root ("node 1.2.1").
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .guided import addresses, chain_steps, is_chain
from .model import Kind, Node, Role, Tree
from .registry import SkillRegistry

__all__ = ["NodeChange", "TreeDiff", "diff"]

_WRAPPERS = frozenset({Role.BODY, Role.GOALS})


@dataclass(frozen=True, slots=True)
class NodeChange:
    """One node that was added, removed, moved or changed.

    `place` is where it is (added) or was (removed, moved, changed);
    `to` is where a moved node went, `was` what a changed node was called.
    """

    id: str
    kind: str
    name: str
    place: str
    to: str | None = None
    was: str | None = None
    structural: bool = False  # a transparent wrapper (body, goals), or a rename's relabel: not shown
    inside: bool = False  # part of a larger node added or removed with it (a chain's action)

    def to_json(self) -> dict[str, Any]:
        data: dict[str, Any] = {"id": self.id, "kind": self.kind, "name": self.name, "place": self.place}
        if self.to is not None:
            data["to"] = self.to
        if self.was is not None:
            data["was"] = self.was
        if self.structural:
            data["structural"] = True
        if self.inside:
            data["inside"] = True
        return data


@dataclass(frozen=True, slots=True)
class TreeDiff:
    """The change from one tree to another; empty (falsy) when they are alike."""

    added: tuple[NodeChange, ...] = ()
    removed: tuple[NodeChange, ...] = ()
    moved: tuple[NodeChange, ...] = ()
    changed: tuple[NodeChange, ...] = ()
    renamed: tuple[str, str] | None = None  # (old name, new name) of the tree
    mode: tuple[str, str] | None = None  # (old mode, new mode)

    def __bool__(self) -> bool:
        return bool(self.added or self.removed or self.moved or self.changed or self.renamed or self.mode)

    @property
    def is_empty(self) -> bool:
        return not self

    def ids(self) -> dict[str, set[str]]:
        """The ids in each part, for tests and tools."""
        return {part: {c.id for c in getattr(self, part)} for part in ("added", "removed", "moved", "changed")}

    def describe(self) -> list[str]:
        """Short English lines: "added step 2: remove obstacle (check: obstacle removed)"."""
        lines: list[str] = []
        if self.renamed:
            lines.append(f"renamed the task from '{self.renamed[0]}' to '{self.renamed[1]}'")
        if self.mode:
            lines.append(f"switched to {self.mode[1]} mode")
        # A chain added or removed whole is one line, not one per node inside it.
        lines += [f"removed {c.place}: {c.name}" for c in self.removed if not (c.structural or c.inside)]
        lines += [f"added {c.place}: {c.name}" for c in self.added if not (c.structural or c.inside)]
        lines += [f"moved {c.place} to {_short(c.place, c.to or '')}: {c.name}" for c in self.moved]
        lines += [f"changed {c.place} from {c.was} to {c.name}" for c in self.changed if not c.structural]
        return lines

    def to_json(self) -> dict[str, Any]:
        return {
            "added": [c.to_json() for c in self.added],
            "removed": [c.to_json() for c in self.removed],
            "moved": [c.to_json() for c in self.moved],
            "changed": [c.to_json() for c in self.changed],
            "renamed": list(self.renamed) if self.renamed else None,
            "mode": list(self.mode) if self.mode else None,
            "lines": self.describe(),
        }


def _short(before: str, after: str) -> str:
    """ "step 3" after "step 4" reads "3": "moved step 4 to 3"."""
    head = before.split(" ", 1)[0]
    return after[len(head) + 1:] if after.startswith(head + " ") else after


# -- reading a tree's layout ---------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Layout:
    nodes: dict[str, Node]
    parent: dict[str, str | None]  # logical parent: wrappers skipped
    order: dict[str | None, list[str]]  # logical children in order, wrappers flattened
    places: dict[str, str]


def _is_wrapper(node: Node) -> bool:
    return node.role in _WRAPPERS and node.kind is Kind.SEQUENCE


def _layout(tree: Tree) -> _Layout:
    names = addresses(tree)
    nodes: dict[str, Node] = {}
    parent: dict[str, str | None] = {}
    order: dict[str | None, list[str]] = {}
    places: dict[str, str] = {}
    # (node, logical parent id, path); iterative, as trees are bounded but deep ones exist.
    stack: list[tuple[Node, str | None, tuple[int, ...]]] = [(tree.root, None, ())]
    while stack:
        node, up, path = stack.pop()
        nodes[node.id] = node
        places[node.id] = names.get(node.id) or ("node " + ".".join(str(p) for p in path) if path else "the root")
        parent[node.id] = up
        if not _is_wrapper(node):
            order.setdefault(up, []).append(node.id)
        inner = up if _is_wrapper(node) else node.id
        stack.extend((c, inner, path + (i,)) for i, c in reversed(list(enumerate(node.children, start=1))))
    return _Layout(nodes, parent, order, places)


def _name(node: Node, registry: SkillRegistry | None) -> str:
    """The skill's spoken name, a chain as its actions and check, else the label."""

    def said(skill: str | None) -> str:
        return registry.name(skill) if registry is not None else str(skill)

    if node.skill is not None:
        return said(node.skill)
    if is_chain(node):
        actions = [_name(s, registry) for s in chain_steps(node)]
        return f"{', '.join(actions)} (check: {said(node.children[0].skill)})"
    if node.role is Role.ALTERNATIVE:
        return f"'{node.label}'"
    return f"{node.kind} '{node.label}'" if node.label else str(node.kind)


def _fields(node: Node) -> tuple[Any, ...]:
    return (node.kind, node.skill, node.label, node.role, node.policy)


def _out_of_order(before: list[str], after: list[str]) -> list[str]:
    """The fewest ids of `after` to move so the rest keep their order (outside an LCS).

    Of two equal answers (a swap of neighbours), the node that went earlier
    is the one reported: "put lift object before inspect object" moves lift.
    """
    n, m = len(before), len(after)
    best = [[0] * (m + 1) for _ in range(n + 1)]
    for i in range(n - 1, -1, -1):
        for j in range(m - 1, -1, -1):
            best[i][j] = best[i + 1][j + 1] + 1 if before[i] == after[j] else max(best[i + 1][j], best[i][j + 1])
    kept: set[str] = set()
    i = j = 0
    while i < n and j < m:
        if before[i] == after[j]:
            kept.add(before[i])
            i, j = i + 1, j + 1
        elif best[i + 1][j] > best[i][j + 1]:
            i += 1
        else:
            j += 1
    return [x for x in after if x not in kept]


def diff(before: Tree, after: Tree, registry: SkillRegistry | None = None) -> TreeDiff:
    """What changed from `before` to `after`; names come from `registry` when given."""
    old, new = _layout(before), _layout(after)

    def change(layout: _Layout, node_id: str, **extra: Any) -> NodeChange:
        node = layout.nodes[node_id]
        return NodeChange(node_id, node.kind.value, _name(node, registry), layout.places[node_id],
                          structural=_is_wrapper(node), **extra)

    def inside(layout: _Layout, node_id: str, part: set[str]) -> bool:
        up = layout.parent[node_id]  # the nearest ancestor that is not a wrapper
        return up is not None and up in part

    added_ids = [i for i in new.nodes if i not in old.nodes]
    removed_ids = [i for i in old.nodes if i not in new.nodes]
    added_set, removed_set = set(added_ids), set(removed_ids)
    added = tuple(change(new, i, inside=inside(new, i, added_set)) for i in added_ids)
    removed = tuple(change(old, i, inside=inside(old, i, removed_set)) for i in removed_ids)

    moved_ids: list[str] = []
    for up, kids in new.order.items():
        stayed = [k for k in kids if k in old.nodes and old.parent[k] == up]
        moved_ids += [k for k in kids if k in old.nodes and old.parent[k] != up]
        if up is None or up in old.nodes:
            was = [k for k in old.order.get(up, []) if k in set(stayed)]
            moved_ids += _out_of_order(was, stayed)
    order = {node_id: n for n, node_id in enumerate(new.nodes)}
    moved = tuple(change(old, i, to=new.places[i]) for i in sorted(moved_ids, key=order.__getitem__))

    changed = []
    for node_id, node in new.nodes.items():
        prior = old.nodes.get(node_id)
        if prior is not None and _fields(prior) != _fields(node):
            # A renamed tree relabels its root and behaviour; that is said once, as a rename.
            quiet = before.name != after.name and node.role in (Role.ROOT, Role.BEHAVIOUR) and prior.skill == node.skill
            changed.append(NodeChange(node_id, node.kind.value, _name(node, registry), old.places[node_id],
                                      was=_name(prior, registry), structural=quiet or _is_wrapper(node)))
    return TreeDiff(
        added=added,
        removed=removed,
        moved=moved,
        changed=tuple(changed),
        renamed=(before.name, after.name) if before.name != after.name else None,
        mode=(before.mode.value, after.mode.value) if before.mode != after.mode else None,
    )
