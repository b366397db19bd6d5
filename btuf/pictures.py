"""Pictures of a tree: a unicode text tree, and Graphviz (DOT, PNG, SVG).

Symbols follow the thesis (Fig. 3.8): → sequence, ? fallback, ⇉ parallel,
¬ inverter; actions are boxes, conditions ovals. Leaves show the spoken name
and their step number, so "remove step 3" is obvious from the picture.
Colours show the last run: green succeeded, red failed, yellow running,
white not ticked; a legend under the picture says so, in the words the live
page uses (`LEGEND_SYMBOLS`, `LEGEND_COLOURS`). What a run's statuses are
*shown* as is `shown_statuses`: the root takes the behaviour's outcome (the
final reset makes the root itself succeed even when the task failed), and a
step halted because the goal or check above it came true is shown as done.

Pictures are drawn by piping DOT text through Graphviz into memory (pydot's
own `create` leaves a temp folder behind when the process is killed) and
written as regular files with `safe_files.write_regular_file`.
"""

from __future__ import annotations

import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import AbstractSet, Mapping

import pydot

from .errors import OutputError, WriteRefused
from .guided import addresses
from .model import Kind, Node, Role, Tree
from .names import printable
from .registry import SkillRegistry
from .safe_files import write_regular_file

__all__ = ["SYMBOLS", "STATUS_COLOURS", "NOT_TICKED", "FORMATS", "LEGEND_SYMBOLS", "LEGEND_COLOURS", "node_label",
           "shown_statuses", "text_tree", "to_dot", "render", "Picture", "graphviz_available"]

SYMBOLS = {Kind.SEQUENCE: "→", Kind.FALLBACK: "?", Kind.PARALLEL: "⇉", Kind.INVERTER: "¬"}
STATUS_MARKS = {"success": "✓", "failure": "✗", "running": "…"}
STATUS_COLOURS = {"success": "#b7e4c7", "failure": "#f4a3a3", "running": "#ffe08a"}
NOT_TICKED = "#ffffff"
LEGEND_SYMBOLS = (
    (SYMBOLS[Kind.SEQUENCE], "do these in order, until one fails"),
    (SYMBOLS[Kind.FALLBACK], "try these in order, until one succeeds"),
    (SYMBOLS[Kind.PARALLEL], "do these at the same time"),
    (SYMBOLS[Kind.INVERTER], "the opposite of what is below"),
    ("[ ]", "an action the arm does"),
    ("( )", "a check of the world"),
)
LEGEND_COLOURS = (  # (status, colour, meaning)
    ("success", STATUS_COLOURS["success"], "done"),
    ("failure", STATUS_COLOURS["failure"], "failed"),
    ("running", STATUS_COLOURS["running"], "doing it now"),
    ("", NOT_TICKED, "not reached"),
)
FORMATS = ("png", "svg")  # what `render` writes (and a .dot beside it)
GRAPHVIZ_SECONDS = 60  # a tree of MAX_NODES lays out in a few seconds; past this, something is wrong
ROLE_CAPTIONS = {
    Role.ROOT: "",
    Role.BEHAVIOUR: "",
    Role.GOAL: "goal",
    Role.GOALS: "all of",
    Role.STEPS: "steps",
    Role.CHAIN: "check",
    Role.BODY: "otherwise",
    Role.ALTERNATIVE: "alternative",
}


def graphviz_available() -> bool:
    return shutil.which("dot") is not None


def _number(address: str | None) -> str:
    """ "step 2" -> "2.", "step 2.1 of alternative 1" -> "2.1"; other addresses -> ""."""
    if not address or not address.startswith("step ") or address.endswith(" check"):
        return ""
    number = address.split()[1]
    return number if "." in number else number + "."


def _goal_number(address: str | None) -> str:
    return address.split(" of ")[0] if address and address.startswith("goal") else ""


def _leaf_text(node: Node, registry: SkillRegistry | None) -> str:
    return registry.name(node.skill) if registry is not None else str(node.skill)


def _composite_text(node: Node) -> str:
    symbol = SYMBOLS.get(node.kind, node.kind.value)
    caption = ROLE_CAPTIONS.get(node.role, None) if node.role else None
    if node.role in (Role.ROOT, Role.BEHAVIOUR, Role.ALTERNATIVE):
        caption = node.label
        if node.role is Role.ALTERNATIVE:
            caption = f"alternative: {node.label}"
    elif caption is None:
        caption = node.label
    if node.kind is Kind.PARALLEL:
        caption = f"{caption} ({node.policy})".strip()
    return f"{symbol} {caption}".rstrip()


def node_label(node: Node, address: str | None, registry: SkillRegistry | None = None) -> str:
    """What a person sees for one node: its step number, symbol or spoken name."""
    if node.is_leaf:
        number = _number(address) or _goal_number(address)
        text = _leaf_text(node, registry)
        return f"{number} {text}" if number else text
    number = _number(address)
    return f"{number} {_composite_text(node)}" if number else _composite_text(node)


def shown_statuses(tree: Tree, statuses: Mapping[str, str] | None, outcome: str | None = None) -> dict[str, str]:
    """The statuses a picture shows for a run: the root by the behaviour's outcome, halted-by-success steps as done.

    `outcome` is the run report's ("success", "failure", "stopped"); without
    it, the outcome is read from the behaviours' own statuses. Statuses of a
    run still going (the root running) are shown as they are.
    """
    shown = dict(statuses or {})
    if not shown:
        return shown
    root = tree.root
    attempts = [c for c in root.children if c.role in (Role.BEHAVIOUR, Role.ALTERNATIVE)]
    if outcome is None and attempts and shown.get(root.id) != "running":
        seen = [shown.get(c.id, "") for c in attempts]
        outcome = "success" if "success" in seen else "failure" if all(s == "failure" for s in seen) else None
    if outcome in ("success", "failure"):
        shown[root.id] = outcome
    if outcome == "stopped" or shown.get(root.id) == "running":
        return shown  # halted by the operator, or still going: running is the truth

    def visit(node: Node, settled: bool) -> None:
        if settled and shown.get(node.id) == "running":
            shown[node.id] = "success"
        succeeded_before = False
        for child in node.children:
            visit(child, settled or (node.kind is Kind.FALLBACK and succeeded_before))
            succeeded_before = succeeded_before or shown.get(child.id) == "success"

    visit(root, False)
    return shown


def text_tree(tree: Tree, registry: SkillRegistry | None = None, statuses: Mapping[str, str] | None = None) -> str:
    """A unicode tree for terminals, one node a line."""
    names = addresses(tree)
    statuses = shown_statuses(tree, statuses)
    lines: list[str] = []
    stack: list[tuple[Node, str, str]] = [(tree.root, "", "")]
    while stack:
        node, lead, child_lead = stack.pop()
        if node.is_leaf:
            text = _leaf_text(node, registry)
            text = f"[{text}]" if node.kind is Kind.ACTION else f"({text})"
            number = _number(names.get(node.id)) or _goal_number(names.get(node.id))
            text = f"{number} {text}" if number else text
        else:
            number = _number(names.get(node.id))
            text = f"{number} {_composite_text(node)}" if number else _composite_text(node)
        mark = STATUS_MARKS.get(statuses.get(node.id, ""), "")
        lines.append(f"{lead}{printable(text)}{'  ' + mark if mark else ''}")  # names from files reach terminals
        kids = node.children
        for i in reversed(range(len(kids))):
            last = i == len(kids) - 1
            stack.append((kids[i], child_lead + ("└── " if last else "├── "), child_lead + ("    " if last else "│   ")))
    return "\n".join(lines)


def _dot_escape(text: str) -> str:
    return text.replace("\\", "\\\\").replace('"', '\\"')


def _legend() -> pydot.Node:
    """A table under the tree: what the symbols and the colours mean."""
    rows = [f'<TR><TD ALIGN="LEFT" COLSPAN="2"><B>Legend</B></TD></TR>']
    rows += [f'<TR><TD>{_html(symbol)}</TD><TD ALIGN="LEFT">{_html(meaning)}</TD></TR>' for symbol, meaning in LEGEND_SYMBOLS]
    rows += [f'<TR><TD BGCOLOR="{colour}"> </TD><TD ALIGN="LEFT">{_html(meaning)}</TD></TR>'
             for _status, colour, meaning in LEGEND_COLOURS]
    table = '<TABLE BORDER="0" CELLBORDER="1" CELLSPACING="0" CELLPADDING="3">' + "".join(rows) + "</TABLE>"
    return pydot.Node("btuf legend", label=f"<{table}>", shape="plaintext", style="", fontsize="10")


def _html(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


OUTLINE_COLOUR = "#1f5fbf"  # nodes a change added (`btuf history --picture N`)


def to_dot(tree: Tree, registry: SkillRegistry | None = None, statuses: Mapping[str, str] | None = None,
           *, outcome: str | None = None, legend: bool = True, outlined: AbstractSet[str] = frozenset()) -> pydot.Dot:
    """The tree as a pydot graph, top to bottom, children in order, with the legend under it.

    The nodes in `outlined` get a thick blue outline (what a change added)."""
    names = addresses(tree)
    statuses = shown_statuses(tree, statuses, outcome)
    graph = pydot.Dot(graph_type="digraph", rankdir="TB", ordering="out", nodesep="0.25", ranksep="0.4")
    graph.set_node_defaults(fontname="Helvetica", fontsize="11", style="filled", fillcolor=NOT_TICKED)
    graph.set_graph_defaults(label=f'"{_dot_escape(tree.name)}"', labelloc="t", fontname="Helvetica", fontsize="14")
    for node in tree.nodes():
        fill = STATUS_COLOURS.get(statuses.get(node.id, ""), NOT_TICKED)
        if node.is_leaf:
            text = _leaf_text(node, registry)
            number, goal = _number(names.get(node.id)), _goal_number(names.get(node.id))
            label = f"{number} {text}" if number else f"{text}\n({goal})" if goal else text
            shape = "box" if node.kind is Kind.ACTION else "ellipse"
            extra = {"style": "rounded,filled"} if node.kind is Kind.ACTION else {}
        else:
            number = _number(names.get(node.id))
            label = f"{number} {_composite_text(node)}" if number else _composite_text(node)
            shape = "box" if node.kind is not Kind.INVERTER else "diamond"
            extra = {"fontsize": "12", "style": "filled,bold"}
        if node.id in outlined:
            extra.update(color=f'"{OUTLINE_COLOUR}"', penwidth="3")
        graph.add_node(pydot.Node(node.id, label=f'"{_dot_escape(label)}"', shape=shape, fillcolor=fill, **extra))
        for child in node.children:
            graph.add_edge(pydot.Edge(node.id, child.id, arrowhead="none"))
    if legend:
        below = pydot.Subgraph("legend_rank", rank="sink")
        below.add_node(_legend())
        graph.add_subgraph(below)
    return graph


@dataclass(frozen=True, slots=True)
class Picture:
    """What `render` wrote. `image` is None when Graphviz is missing."""

    dot: Path
    image: Path | None
    note: str = ""


_warned_missing = False


def render(tree: Tree, path: str | Path, registry: SkillRegistry | None = None,
           statuses: Mapping[str, str] | None = None, outcome: str | None = None,
           outlined: AbstractSet[str] = frozenset()) -> Picture:
    """Write PATH (.png or .svg; no suffix means .png) and PATH's .dot beside it.

    Without Graphviz only the .dot is written, and `note` says — once per
    process — how to get pictures. Raises `OutputError` (never a crash) for
    another format, a parent that is a file, a link or device at PATH, or a
    full disk.
    """
    global _warned_missing
    path = Path(path)
    fmt = path.suffix.lstrip(".").lower() or "png"
    if fmt not in FORMATS:
        raise WriteRefused(
            f"BTUF draws pictures as {' or '.join('.' + f for f in FORMATS)}, not .{fmt}: give a name such as "
            f"{path.with_suffix('.png').name}."
        )
    graph = to_dot(tree, registry, statuses, outcome=outcome, outlined=outlined)
    dot_text = graph.to_string()
    dot_path = path.with_suffix(".dot")
    write_regular_file(dot_path, dot_text.encode("utf-8"))
    if not graphviz_available():
        note = ""
        if not _warned_missing:
            _warned_missing = True
            note = "Graphviz is not installed, so I wrote only the .dot file. To get pictures: sudo apt-get install graphviz"
        return Picture(dot_path, None, note)
    write_regular_file(path, _draw(dot_text, fmt))
    return Picture(dot_path, path)


def _draw(dot_text: str, fmt: str) -> bytes:
    """Graphviz's picture of `dot_text`, in memory: no temp files."""
    try:
        done = subprocess.run(["dot", f"-T{fmt}"], input=dot_text.encode("utf-8"), capture_output=True,
                              timeout=GRAPHVIZ_SECONDS, check=False)
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise OutputError(f"Graphviz could not draw the tree: {exc}.") from None
    if done.returncode != 0 or not done.stdout:
        detail = done.stderr.decode("utf-8", "replace").strip().splitlines()
        raise OutputError(f"Graphviz could not draw the tree: {detail[0] if detail else f'exit {done.returncode}'}.")
    return done.stdout
