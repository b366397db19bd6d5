"""The behaviour-tree model BTUF owns: small frozen nodes with stable ids.

py_trees objects are *built from* this model (see `btuf.execution`), never
edited in place to represent a change. Every edit returns a new `Tree`; the
unchanged parts are shared, so keeping a history of trees is cheap.

A *guided* tree (the only kind the operator builds by phrases) has the base
structure of DESIGN.md §2, marked by roles::

    root        Fallback   R0
      behaviour   Sequence   S0   the taught behaviour
        goal        Fallback   F0
          (goal conditions: one condition, or a `goals` Sequence of 2+)
          steps       Sequence   S1   actions and chains
        reset       Idler      I1
      alternative Sequence         saved behaviours, same shape as S0
      reset       Idler      I0

A chain is a Fallback (role `chain`) of a condition and a body: one step, or a
`body` Sequence of 2+ steps; a step is an action or another chain. An
*expert* tree is the same model; expert edits may place any node anywhere,
and roles are then only hints.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from enum import Enum
from typing import Iterator

from .errors import InvalidName

__all__ = [
    "Kind",
    "Role",
    "Mode",
    "Node",
    "Tree",
    "IdSource",
    "COMPOSITES",
    "DECORATORS",
    "LEAVES",
    "RESET_SKILL",
    "MAX_NAME_LENGTH",
    "MAX_NODE_NUMBER",
    "check_tree_name",
    "new_tree",
    "replace_node",
    "find_path",
]

RESET_SKILL = "Idler"

# Limits checked when a name or file is *taken in*, so nothing BTUF accepted can
# later fail to load. The schema allows names of 200 characters and next_id up to
# 10**9; these stay well inside it (a session would need 999 million new nodes).
MAX_NAME_LENGTH = 100
MAX_NODE_NUMBER = 1_000_000


def check_tree_name(name: str) -> str:
    """`name` if it can name a tree; otherwise `InvalidName` says why."""
    if not isinstance(name, str) or not name.strip():
        raise InvalidName("A tree needs a name.", str(name))
    if len(name) > MAX_NAME_LENGTH:
        raise InvalidName(
            f"That name is {len(name)} characters long; a tree name is at most {MAX_NAME_LENGTH}.", name[:MAX_NAME_LENGTH]
        )
    try:
        name.encode("utf-8")
    except UnicodeEncodeError:  # a lone surrogate, e.g. undecodable input bytes
        raise InvalidName("That name holds characters that are not text.", name.encode("utf-8", "replace").decode()) from None
    return name


class Kind(str, Enum):
    SEQUENCE = "sequence"
    FALLBACK = "fallback"
    PARALLEL = "parallel"
    INVERTER = "inverter"
    ACTION = "action"
    CONDITION = "condition"

    def __str__(self) -> str:
        return self.value


COMPOSITES = frozenset({Kind.SEQUENCE, Kind.FALLBACK, Kind.PARALLEL})
DECORATORS = frozenset({Kind.INVERTER})
LEAVES = frozenset({Kind.ACTION, Kind.CONDITION})


class Role(str, Enum):
    ROOT = "root"
    BEHAVIOUR = "behaviour"
    GOAL = "goal"
    GOALS = "goals"
    STEPS = "steps"
    CHAIN = "chain"
    BODY = "body"
    ALTERNATIVE = "alternative"
    RESET = "reset"

    def __str__(self) -> str:
        return self.value


class Mode(str, Enum):
    GUIDED = "guided"
    EXPERT = "expert"

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True, slots=True)
class Node:
    """One node. Leaves name a skill; composites may carry a label and a role.

    `policy` is only meaningful for parallels: "all" (succeed when every child
    succeeds) or "one" (succeed when any child succeeds).
    """

    id: str
    kind: Kind
    skill: str | None = None
    label: str = ""
    role: Role | None = None
    children: tuple["Node", ...] = ()
    policy: str | None = None

    @property
    def is_leaf(self) -> bool:
        return self.kind in LEAVES

    def with_children(self, children: tuple["Node", ...] | list["Node"]) -> "Node":
        return replace(self, children=tuple(children))

    def walk(self) -> Iterator["Node"]:
        """Every node of this subtree, parents before children."""
        stack = [self]
        while stack:
            node = stack.pop()
            yield node
            stack.extend(reversed(node.children))

    def size(self) -> int:
        return sum(1 for _ in self.walk())

    def depth(self) -> int:
        best, stack = 0, [(self, 1)]
        while stack:
            node, d = stack.pop()
            best = max(best, d)
            stack.extend((c, d + 1) for c in node.children)
        return best


@dataclass(frozen=True, slots=True)
class Tree:
    """A named tree. `next_id` keeps ids stable and unique across edits."""

    name: str
    root: Node
    mode: Mode = Mode.GUIDED
    next_id: int = 1

    @property
    def tbtn(self) -> int:
        """Total behaviour-tree nodes (the thesis's TBTN metric)."""
        return self.root.size()

    def nodes(self) -> Iterator[Node]:
        return self.root.walk()

    def node(self, node_id: str) -> Node | None:
        return next((n for n in self.nodes() if n.id == node_id), None)

    def renamed(self, name: str) -> "Tree":
        """The same tree under another name (checked by `check_tree_name`)."""
        check_tree_name(name)
        root = self.root
        if root.role is Role.ROOT:
            behaviour = root.children[0] if root.children else None
            root = replace(root, label=name)
            if behaviour is not None and behaviour.role is Role.BEHAVIOUR:
                root = root.with_children((replace(behaviour, label=name), *root.children[1:]))
        return replace(self, name=name, root=root)


@dataclass(slots=True)
class IdSource:
    """Hands out fresh ids while an edit builds nodes; pure per edit."""

    next_id: int = 1
    issued: list[str] = field(default_factory=list)

    def new(self) -> str:
        node_id = f"n{self.next_id}"
        self.next_id += 1
        self.issued.append(node_id)
        return node_id

    @classmethod
    def after(cls, tree: Tree) -> "IdSource":
        return cls(tree.next_id)


def reset_node(ids: IdSource) -> Node:
    return Node(ids.new(), Kind.ACTION, skill=RESET_SKILL, role=Role.RESET)


def behaviour_node(name: str, ids: IdSource, role: Role = Role.BEHAVIOUR) -> Node:
    """S0: the goal fallback with its empty steps, then the reset idler I1."""
    steps = Node(ids.new(), Kind.SEQUENCE, label="steps", role=Role.STEPS)
    goal = Node(ids.new(), Kind.FALLBACK, label="goal", role=Role.GOAL, children=(steps,))
    return Node(ids.new(), Kind.SEQUENCE, label=name, role=role, children=(goal, reset_node(ids)))


def new_tree(name: str = "new behaviour") -> Tree:
    """The generated base structure (thesis Algorithm 4, DESIGN.md §2)."""
    check_tree_name(name)
    ids = IdSource()
    behaviour = behaviour_node(name, ids)
    root = Node(ids.new(), Kind.FALLBACK, label=name, role=Role.ROOT, children=(behaviour, reset_node(ids)))
    return Tree(name=name, root=root, mode=Mode.GUIDED, next_id=ids.next_id)


def find_path(root: Node, node_id: str) -> list[Node] | None:
    """The nodes from `root` down to the node with `node_id`, or None."""
    stack: list[tuple[Node, list[Node]]] = [(root, [root])]
    while stack:
        node, path = stack.pop()
        if node.id == node_id:
            return path
        stack.extend((c, path + [c]) for c in node.children)
    return None


def replace_node(root: Node, node_id: str, new: Node | None | tuple[Node, ...]) -> Node:
    """A copy of `root` with one node replaced (or removed when `new` is None,
    or spliced into its parent when `new` is a tuple of nodes)."""
    path = find_path(root, node_id)
    if path is None:
        raise KeyError(node_id)
    if len(path) == 1:
        if not isinstance(new, Node):
            raise ValueError("the root can only be replaced by a single node")
        return new
    replacement: tuple[Node, ...] = () if new is None else (new,) if isinstance(new, Node) else new
    child = path[-1]
    for parent in reversed(path[:-1]):
        kids = []
        for c in parent.children:
            if c.id == child.id:
                kids.extend(replacement)
            else:
                kids.append(c)
        new_parent = parent.with_children(kids)
        replacement, child = (new_parent,), parent
    return replacement[0]
