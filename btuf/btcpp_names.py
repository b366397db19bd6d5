"""BehaviorTree.CPP v4 XML: the vocabulary export and import share.

How BTUF's model maps to BT.CPP (format 4, checked against BT.CPP 4.8 through
`behaviortreepy`). Which composites are reactive is decided once, in
`btuf.execution.is_reactive`: a composite whose children before the last are
all checks re-ticks them every tick.

| BTUF model | BehaviorTree.CPP v4 XML |
|---|---|
| action or condition with skill `S` | `<S name="3. reach object" _btuf_id="n9"/>` (compact form); declared once in `<TreeNodesModel>` as `<Action ID="S">` or `<Condition ID="S">` with the manifest's `<description>` (our skills have no ports) |
| sequence, reactive (the goals group, a step list of one step) | `<ReactiveSequence>` |
| sequence with memory (S0, a step list, a chain's body) | `<Sequence>`: resumes at the running child, starts over after a failure, like py_trees' `Sequence(memory=True)` |
| fallback, reactive (the goal F0, every chain) | `<ReactiveFallback>` |
| fallback with memory (the root R0) | `<Fallback>` |
| parallel, policy "all" | `<Parallel success_count="-1" failure_count="1">` |
| parallel, policy "one" | `<Parallel success_count="1" failure_count="1">` |
| inverter | `<Inverter>` |
| empty sequence or parallel (a new tree's steps) | `<AlwaysSuccess _btuf_kind="sequence">`: BT.CPP refuses controls without children, and an empty sequence succeeds |
| empty fallback | `<AlwaysFailure _btuf_kind="fallback">`: an empty fallback fails |
| composite label | `name` |
| node id, role, a leaf's label | `_btuf_id`, `_btuf_role` (root, behaviour, goal, goals, steps, chain, body, alternative, reset), `_btuf_label`: BT.CPP treats attributes starting with `_` as no ports and ignores them |
| tree name, mode, next id | `_btuf_name`, `_btuf_mode`, `_btuf_next_id`, `_btuf_format="1"` on `<BehaviorTree>` |
| the tree | one `<BehaviorTree ID="pick_inspect_place">` (ID from `tree_id`), named by `main_tree_to_execute` |

Import also reads `<Action ID="S">`, `<Condition ID="S">`, `<Control ID=...>`
and `<Decorator ID=...>`; inlines `<SubTree ID="T"/>`; and reads a foreign
`AlwaysSuccess`/`AlwaysFailure` as an empty sequence/fallback. An imported
`Sequence`/`Fallback` (or Reactive one) whose memory differs from what BTUF
would run is refused, unless the difference cannot show (no child after the
first can be RUNNING).

One known difference: BT.CPP's `Parallel` decides as soon as one child settles
it, py_trees' ticks every unfinished child first. The outcome is the same,
except for policy "one" when a child succeeds and a later one fails in the
same tick (py_trees: failure, BT.CPP: success); and BT.CPP does not tick the
children after the deciding one in that tick.
"""

from __future__ import annotations

import re
import unicodedata
from typing import Iterable

from .execution import is_reactive
from .model import Kind, Node

__all__ = [
    "BTCPP_FORMAT",
    "BTUF_XML_FORMAT",
    "MAX_XML_BYTES",
    "MAX_XML_DEPTH",
    "BTCPP_BUILTINS",
    "NODE_ATTRIBUTES",
    "TREE_ATTRIBUTES",
    "composite_tag",
    "empty_tag",
    "tree_id",
    "xml_unsafe",
]

BTCPP_FORMAT = "4"
BTUF_XML_FORMAT = 1  # version of the _btuf_ attributes; a newer one is refused on import
MAX_XML_BYTES = 1_000_000  # the same bound as YAML tree files
MAX_XML_DEPTH = 256  # BT.CPP's own nesting limit

ID, ROLE, LABEL, KIND, POLICY = "_btuf_id", "_btuf_role", "_btuf_label", "_btuf_kind", "_btuf_policy"
FORMAT, NAME, MODE, NEXT_ID = "_btuf_format", "_btuf_name", "_btuf_mode", "_btuf_next_id"
NODE_ATTRIBUTES = frozenset({ID, ROLE, LABEL, KIND, POLICY})
TREE_ATTRIBUTES = frozenset({FORMAT, NAME, MODE, NEXT_ID})

MEMORY_TAGS = {Kind.SEQUENCE: "Sequence", Kind.FALLBACK: "Fallback"}
REACTIVE_TAGS = {Kind.SEQUENCE: "ReactiveSequence", Kind.FALLBACK: "ReactiveFallback"}
PARALLEL_TAG, INVERTER_TAG, SUBTREE_TAG = "Parallel", "Inverter", "SubTree"
ALWAYS_SUCCESS, ALWAYS_FAILURE = "AlwaysSuccess", "AlwaysFailure"
SUCCESS_COUNT = {"all": -1, "one": 1}  # policy -> BT.CPP success_count; failure_count is always 1

# Node types BT.CPP registers itself (4.8). A tree ID may not use one, and an
# imported node of one of these kinds gets "BTUF has no such node" rather than "typo?".
BTCPP_BUILTINS = frozenset({
    "AlwaysFailure", "AlwaysSuccess", "AsyncFallback", "AsyncSequence", "Delay", "Fallback", "ForceFailure",
    "ForceSuccess", "IfThenElse", "Inverter", "KeepRunningUntilFailure", "LoopBool", "LoopDouble", "LoopInt",
    "LoopString", "Parallel", "ParallelAll", "Precondition", "ReactiveFallback", "ReactiveSequence", "Repeat",
    "RetryUntilSuccessful", "RunOnce", "Script", "ScriptCondition", "Sequence", "SequenceWithMemory",
    "SetBlackboard", "SkipUnlessUpdated", "Sleep", "SubTree", "Switch2", "Switch3", "Switch4", "Switch5",
    "Switch6", "Timeout", "TryCatch", "UnsetBlackboard", "WaitValueUpdate", "WasEntryUpdated", "WhileDoElse",
})


def composite_tag(node: Node) -> str:
    """The BT.CPP control or decorator that runs `node` as BTUF does."""
    if node.kind is Kind.PARALLEL:
        return PARALLEL_TAG
    if node.kind is Kind.INVERTER:
        return INVERTER_TAG
    return (REACTIVE_TAGS if is_reactive(node) else MEMORY_TAGS)[node.kind]


def empty_tag(kind: Kind) -> str:
    """The leaf that stands in for an empty composite (BT.CPP needs a child per control)."""
    return ALWAYS_FAILURE if kind is Kind.FALLBACK else ALWAYS_SUCCESS


def tree_id(name: str, reserved: Iterable[str] = ()) -> str:
    """A valid BT.CPP tree ID for a tree name, the same every time.

    Letters and digits survive (accents dropped), everything else becomes one
    `_`: no spaces, dots, slashes, colons or `< > & " '`. Never `Root`, never
    empty, never the name of a node type (BT.CPP refuses a tree named like a
    registered node, so `reserved` holds the skill ids).
    """
    ascii_text = unicodedata.normalize("NFKD", name).encode("ascii", "ignore").decode("ascii")
    ident = "_".join(re.findall(r"[A-Za-z0-9]+", ascii_text))[:64].strip("_") or "BTUF_tree"
    if ident[0].isdigit():
        ident = "tree_" + ident
    taken = BTCPP_BUILTINS | set(reserved)
    if ident.lower() == "root" or ident in taken:
        ident += "_tree"
    return ident


# XML 1.0 cannot carry these code points at all, not even as character references.
_XML_UNSAFE = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")


def xml_unsafe(text: str) -> str | None:
    """The first character of `text` that XML 1.0 cannot hold, or None."""
    found = _XML_UNSAFE.search(text)
    return found.group() if found else None
