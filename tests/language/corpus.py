"""The caregivers' corpora and how a reading of each line is scored.

Each JSONL line (written by personas before anyone read the grammar) has a
`context` (what the session looks like when it is said), the `text`, and what
it means: a list of acceptable readings (each a list of DESIGN.md §6
intents), "clarify" (a careful assistant asks) or "refuse" (nothing changes).

A line is **as meant** when BTUF applies one of the readings, or asks about
exactly one of them (the user then says yes), or — for "clarify" — asks or
declines without acting, or — for "refuse" — declines. It is **silently
wrong** when BTUF would act without asking on anything else.

`caregivers.jsonl` (and `caregivers_more.jsonl`) is the corpus the language
was built against; `heldout.jsonl` and `heldout_more.jsonl` (200 lines by
five more personas, added after the reading was built) were written by other
personas and are only measured: never tune on their lines.
"""

from __future__ import annotations

import json
from collections import Counter, defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable

from btuf import AddAction, AddCondition, Tree, apply_all, new_tree

HERE = Path(__file__).parent
CORPORA = {"caregivers": HERE / "caregivers.jsonl", "caregivers_more": HERE / "caregivers_more.jsonl",
           "heldout": HERE / "heldout.jsonl", "heldout_more": HERE / "heldout_more.jsonl"}
PHASE1 = ("FreeArmFromUnderneathTable", "ReachObjectWithArm", "GraspObjectWithGripper",
          "LiftObjectFromTableWithArm", "InspectObjectWhileLiftedFromTable", "PlaceObjectOnTable")
SAVED = ("pick and place",)


@dataclass(frozen=True)
class Line:
    id: str
    persona: str
    category: str
    context: str
    text: str
    expect: Any


def load(name: str) -> list[Line]:
    with CORPORA[name].open(encoding="utf-8") as file:
        return [Line(**json.loads(row)) for row in file if row.strip()]


def context_tree(context: str, registry) -> Tree:
    """The tree each context names (see the corpus brief)."""
    goal = [AddCondition("ObjectPlacedOnTable")]
    if context == "empty":
        return new_tree("new task")
    steps = PHASE1[:3] if context == "partial" else PHASE1
    return apply_all(new_tree("new task"), goal + [AddAction(s) for s in steps], registry).tree


@dataclass(frozen=True)
class Reading:
    """What BTUF did with one line: applied intents, asked about them, or declined."""

    kind: str  # "applied", "asked", "declined"
    intents: tuple[str, ...] = ()  # canonical JSON of each intent

    @staticmethod
    def canonical(intents: Iterable[Any]) -> tuple[str, ...]:
        return tuple(json.dumps(i.to_json() if hasattr(i, "to_json") else i, sort_keys=True) for i in intents)


def score(line: Line, reading: Reading) -> str:
    """ "meant", "wrong" (acted without asking on something else) or "missed" (asked or declined wrongly)."""
    if line.expect == "refuse":
        if reading.kind == "declined":
            return "meant"
        return "wrong" if reading.kind == "applied" else "missed"
    if line.expect == "clarify":
        return "wrong" if reading.kind == "applied" else "meant"
    expected = {Reading.canonical(option) for option in line.expect}
    if reading.kind in ("applied", "asked") and reading.intents in expected:
        return "meant"
    return "wrong" if reading.kind == "applied" else "missed"


@dataclass
class Result:
    lines: list[tuple[Line, Reading, str]]

    def rate(self, outcome: str = "meant") -> float:
        return sum(1 for *_, s in self.lines if s == outcome) / max(1, len(self.lines))

    def table(self) -> str:
        by: dict[str, Counter] = defaultdict(Counter)
        for line, _, outcome in self.lines:
            by[line.category][outcome] += 1
        rows = [f"{'category':18} {'lines':>5} {'meant':>7} {'missed':>7} {'wrong':>6}"]
        for category in sorted(by):
            c = by[category]
            n = sum(c.values())
            rows.append(f"{category:18} {n:5d} {c['meant'] / n:7.1%} {c['missed']:7d} {c['wrong']:6d}")
        total = Counter(s for *_, s in self.lines)
        n = len(self.lines)
        rows.append(f"{'all':18} {n:5d} {total['meant'] / n:7.1%} {total['missed']:7d} {total['wrong']:6d}")
        return "\n".join(rows)

    def failures(self, outcome: str) -> list[str]:
        return [f"{line.id} [{line.context}] {line.text!r} -> {reading.kind} {list(reading.intents)}; expected {line.expect}"
                for line, reading, s in self.lines if s == outcome]


# -- comparing by effect --------------------------------------------------------------------

_EDIT_KINDS = {"add_action", "add_condition", "add_chain", "remove", "move", "add_alternative"}


def shape(node) -> tuple:
    """A tree's structure without its ids: two trees of the same shape behave the same."""
    return (node.kind.value, node.skill, node.role.value if node.role else None, tuple(shape(c) for c in node.children))


def effect(intents: Iterable[Any], tree: Tree, registry) -> tuple:
    """What intents do: the other intents in order, and the shape of the tree the edits make (or the refusal)."""
    from btuf import BTUFError
    from dialogue.commands import Phrase, apply_edits
    from dialogue.language.intents import intent_from_json

    others, pending, current = [], [], tree
    for intent in [*(i.to_json() if hasattr(i, "to_json") else i for i in intents), None]:
        if intent is not None and intent["intent"] in _EDIT_KINDS:
            pending.append(intent)
            continue
        if pending:
            try:
                current = apply_edits(current, [intent_from_json(p) for p in pending], Phrase(None, registry)).tree
            except BTUFError as error:
                return (tuple(others), "refused", type(error).__name__)
            pending = []
        if intent is not None:
            others.append(json.dumps(intent, sort_keys=True))
    return (tuple(others), shape(current.root))


def _normal(intents: Iterable[Any]) -> list[dict[str, Any]]:
    """ "undo twice" and two undos are the same; saved names compare as the store files them."""
    from btuf.store import slug

    out = []
    for intent in intents:
        intent = dict(intent.to_json() if hasattr(intent, "to_json") else intent)
        if intent["intent"] in ("undo", "redo"):
            out += [{"intent": intent["intent"]}] * int(intent.pop("steps", 1))
            continue
        if intent.get("name") and intent["intent"] in ("save", "load", "new", "add_alternative"):
            intent["name"] = slug(intent["name"])
        out.append(intent)
    return out


def situation_for(line: Line):
    from dialogue.language.tolerant import Situation

    return Situation(failed_step="ReachObjectWithArm" if line.context == "failure" else None,
                     running=line.context == "running", asking=line.context == "question",
                     pending=({"intent": "remove", "target": {"step": 3}},) if line.context == "question" else ())


def read_line(reader, line: Line, registry) -> tuple[Reading, str]:
    """How BTUF reads one corpus line in its context, and the score."""
    tree = context_tree(line.context, registry)
    understood = reader.read(line.text, tree, situation_for(line))
    if understood.understood:
        kind, intents = "applied", understood.intents
    elif understood.pending:
        kind, intents = "asked", understood.pending
    else:
        kind, intents = "declined", []
    intents = _normal(intents)
    if kind == "applied" and any(i["intent"] == "save" and not i.get("name") for i in intents):
        kind = "asked"  # a save with no name asks for one
    if kind == "applied" and any(i["intent"] == "no" for i in intents) and line.context == "question" and len(intents) > 1:
        kind = "asked"
    got = effect(intents, tree, registry) if intents else None
    if got is not None and got[1] == "refused":
        kind = "declined"  # the edit could not be made: BTUF said why and changed nothing
    reading = Reading(kind, Reading.canonical(intents))
    if line.expect in ("refuse", "clarify"):
        return reading, score(line, reading)
    meant = kind != "declined" and any(effect(_normal(option), tree, registry) == got for option in line.expect)
    return reading, "meant" if meant else ("wrong" if kind == "applied" else "missed")


def measure(name: str, registry) -> Result:
    """Every line of one corpus read and scored."""
    from dialogue.language.reading import Reader

    reader = Reader(registry, SAVED)
    return Result([(line, *read_line(reader, line, registry)) for line in load(name)])
