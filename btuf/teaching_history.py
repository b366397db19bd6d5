"""A session's teaching history: which fix was taught for which failure.

Built from the session journal (`btuf.journal`), which already holds every
accepted change durably, so a crashed session's history is complete. The
cursor is replayed exactly as `History.recover` does, so an undone change is
marked undone and each change is diffed against the tree it was made to.

Journal records this reads (older journals lack the optional fields; the
history is then built from what is there and says what was not recorded):

- ``{"op": "start", "tree": {...}}`` and ``{"op": "undo"|"redo", "steps": N}``
- ``{"op": "commit", "label": TEXT, "tree": {...}}``, optionally with
  ``"change"`` ("edit", "new", "load", "start", "import"; else read from the
  label), ``"phrase"`` (the words acted on, typed or recognised),
  ``"heard"`` (the recogniser's own words, for spoken input), ``"via"``
  ("typed" or "spoken") and ``"canonical"`` (the edit in the grammar's words).
- ``{"op": "run", "outcome": ..., "failed_node": ..., "failed_skill": ...,
  "reason": ..., "fresh_outcome": ...}`` after every run (`run_record`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping

from .diff import TreeDiff, diff
from .files import tree_from_dict
from .model import Tree
from .registry import SkillRegistry

__all__ = ["RunSummary", "Change", "TeachingHistory", "run_record", "CHANGE_KINDS"]

CHANGE_KINDS = ("edit", "new", "load", "start", "import")
_RUN_FIELDS = ("outcome", "failed_skill", "failed_node", "reason", "behaviour", "fresh_outcome",
               "fresh_failed_node", "fresh_reason")


def run_record(report: Any) -> dict[str, Any]:
    """The journal record for one run: pass a `RunReport` (or its `to_json()`).

    Only what the history needs is kept; statuses and timings stay in the run report.
    """
    data = report.to_json() if hasattr(report, "to_json") else dict(report)
    return {"op": "run", **{k: data.get(k) for k in _RUN_FIELDS if data.get(k) is not None}}


@dataclass(frozen=True, slots=True)
class RunSummary:
    """One run as the history tells it: how it ended, and where and why it failed."""

    outcome: str
    failed_node: str | None = None
    failed_skill: str | None = None
    reason: str | None = None
    fresh_outcome: str | None = None  # the same tree from the scenario's start, when that was checked
    fresh_failed_node: str | None = None
    fresh_reason: str | None = None

    @classmethod
    def from_record(cls, record: Mapping[str, Any]) -> "RunSummary":
        def text(key: str) -> str | None:
            value = record.get(key)
            return value if isinstance(value, str) else None

        return cls(text("outcome") or "unknown", text("failed_node"), text("failed_skill"), text("reason"),
                   text("fresh_outcome"), text("fresh_failed_node"), text("fresh_reason"))

    @property
    def succeeded(self) -> bool:
        """Succeeded, and (when checked) also from the scenario's start."""
        return self.outcome == "success" and self.fresh_outcome in (None, "success")

    def describe(self) -> str:
        if self.outcome == "success":
            if self.fresh_outcome == "failure":
                where = f"{self.fresh_failed_node} fails" if self.fresh_failed_node else "it fails"
                why = f": {self.fresh_reason}" if self.fresh_reason else ""
                return f"succeeded, but from the start {where}{why}"
            return "succeeded from the start" if self.fresh_outcome == "success" else "succeeded"
        if self.outcome == "failure":
            where = f"failed at {self.failed_node}" if self.failed_node else "failed"
            return f"{where}: {self.reason}" if self.reason else where
        return self.outcome

    def to_json(self) -> dict[str, Any]:
        return {"outcome": self.outcome, "failed_node": self.failed_node, "failed_skill": self.failed_skill,
                "reason": self.reason, "fresh_outcome": self.fresh_outcome, "succeeded": self.succeeded,
                "description": self.describe()}


@dataclass(slots=True)
class Change:
    """One accepted change, numbered from 1 as `btuf history --picture N` counts."""

    number: int
    kind: str
    label: str
    before: Tree
    after: Tree
    diff: TreeDiff | None  # None unless an edit: a new or loaded tree's ids are not the old tree's
    phrase: str | None = None
    heard: str | None = None
    via: str | None = None
    canonical: str | None = None
    followed: RunSummary | None = None  # the last run before it, since the tree was started or loaded
    next_run: RunSummary | None = None  # the first run with this change in the tree
    undone: bool = False

    @property
    def said(self) -> str:
        """The words as said; older journals only have the label, which was the phrase."""
        return self.phrase or self.label

    @property
    def edit(self) -> str:
        """The edit in the canonical phrase, or told from the diff when that was not recorded."""
        if self.canonical:
            return self.canonical
        if self.kind == "new":
            return f"started a new tree '{self.after.name}'"
        if self.kind == "start":
            return f"started from '{self.after.name}'"
        if self.kind in ("load", "import"):
            return f"{'loaded' if self.kind == 'load' else 'imported'} '{self.after.name}'"
        lines = self.diff.describe() if self.diff is not None else []
        return "; ".join(lines) if lines else "no visible change"

    @property
    def fixed(self) -> bool:
        """Taught after a failure (or a success that failed from the start), and the next run succeeded."""
        return (self.followed is not None and self.followed.outcome in ("success", "failure")
                and not self.followed.succeeded and self.next_run is not None and self.next_run.succeeded)

    def describe(self) -> list[str]:
        """A few lines for a person: the phrase, the edit, the diff, the runs around it."""
        heard = f" (heard: '{self.heard}')" if self.heard and self.heard != self.said else ""
        undone = " (undone)" if self.undone else ""
        lines = [f"{self.number}. '{self.said}'{heard}{undone}", f"   edit: {self.edit}"]
        if self.diff is not None and self.canonical:
            lines += [f"   {line}" for line in self.diff.describe()]
        if self.followed is not None:
            lines.append(f"   after a run that {self.followed.describe()}")
        if self.next_run is not None:
            lines.append(f"   next run: {self.next_run.describe()}")
        return lines

    def to_json(self) -> dict[str, Any]:
        return {
            "number": self.number, "kind": self.kind, "said": self.said, "phrase": self.phrase, "heard": self.heard,
            "via": self.via, "canonical": self.canonical, "edit": self.edit, "tree": self.after.name,
            "diff": self.diff.to_json() if self.diff is not None else None,
            "followed": self.followed.to_json() if self.followed else None,
            "next_run": self.next_run.to_json() if self.next_run else None,
            "fixed": self.fixed, "undone": self.undone,
        }


@dataclass(slots=True)
class TeachingHistory:
    """Every accepted change of a session, in order, with the runs around it."""

    changes: list[Change] = field(default_factory=list)
    runs_recorded: bool = False  # False for journals written before runs were journaled
    phrases_recorded: bool = False  # False when no commit carried "phrase"/"canonical"

    @classmethod
    def from_records(cls, records: Iterable[Mapping[str, Any]], registry: SkillRegistry | None = None,
                     source: str = "the session journal") -> "TeachingHistory":
        """Replay journal records; a damaged tree raises `TreeFileError` naming the record."""
        history = cls()
        trees: list[Tree] = []  # as History keeps them: the start, then one per change
        stack: list[Change | None] = []  # the change that made trees[i] (None for the start)
        cursor = 0
        last_run: RunSummary | None = None
        for n, record in enumerate(records, start=1):
            op = record.get("op")
            if op == "start":
                trees, stack, cursor, last_run = [_tree(record, source, n)], [None], 0, None
            elif op == "commit" and trees:
                after = _tree(record, source, n)
                change = history._change(record, trees[cursor], after, last_run, registry)
                del trees[cursor + 1:], stack[cursor + 1:]
                trees.append(after)
                stack.append(change)
                cursor += 1
                if change.kind in ("new", "load", "import", "start"):
                    last_run = None  # a run of another tree is not what this one followed
            elif op in ("undo", "redo") and trees:
                steps = _int(record.get("steps"), 1)
                cursor = max(0, min(len(trees) - 1, cursor + (steps if op == "redo" else -steps)))
                for i, change in enumerate(stack):
                    if change is not None:
                        change.undone = i > cursor
            elif op == "run":
                history.runs_recorded = True
                last_run = RunSummary.from_record(record)
                # The changes made since the last run are in this tree; stop at the tree's own start.
                for change in reversed(stack[1:cursor + 1]):
                    if change is None or change.next_run is not None:
                        break
                    change.next_run = last_run
                    if change.kind != "edit":
                        break
        return history

    def _change(self, record: Mapping[str, Any], before: Tree, after: Tree, last_run: RunSummary | None,
                registry: SkillRegistry | None) -> Change:
        label = record.get("label") if isinstance(record.get("label"), str) else ""
        kind = record.get("change") if record.get("change") in CHANGE_KINDS else _kind_from_label(label)
        fields = {k: record.get(k) if isinstance(record.get(k), str) else None
                  for k in ("phrase", "heard", "via", "canonical")}
        if fields["phrase"] or fields["canonical"]:
            self.phrases_recorded = True
        change = Change(
            number=len(self.changes) + 1, kind=kind, label=label, before=before, after=after,
            diff=diff(before, after, registry) if kind == "edit" else None,
            followed=last_run if kind == "edit" else None, **fields,
        )
        self.changes.append(change)
        return change

    @property
    def edits(self) -> list[Change]:
        """The taught changes (not new or loaded trees)."""
        return [c for c in self.changes if c.kind == "edit"]

    def last(self, n: int = 3) -> list[Change]:
        """The last few taught changes still in the tree: "what did I change"."""
        return [c for c in self.edits if not c.undone][-n:]

    def summary(self, limit: int = 50) -> list[str]:
        """One line per taught change still in effect, for a bundle's provenance."""
        lines = []
        for change in self.last(limit):
            line = change.edit
            if change.followed is not None and not change.followed.succeeded:
                line += f" (after a run that {change.followed.describe()})"
            lines.append(line[:300])
        return lines

    def describe(self) -> list[str]:
        if not self.changes:
            return ["Nothing was changed in this session."]
        lines = [line for change in self.changes for line in change.describe()]
        if not self.runs_recorded:
            lines.append("(This session's journal does not record runs, so failures are not shown.)")
        return lines

    def to_json(self) -> dict[str, Any]:
        return {"changes": [c.to_json() for c in self.changes], "runs_recorded": self.runs_recorded,
                "phrases_recorded": self.phrases_recorded}


def _tree(record: Mapping[str, Any], source: str, n: int) -> Tree:
    return tree_from_dict(record.get("tree"), source=f"{source} (record {n})")


def _int(value: Any, default: int) -> int:
    return value if isinstance(value, int) and not isinstance(value, bool) and value > 0 else default


def _kind_from_label(label: str) -> str:
    """Older journals say what a commit was only in its label (see dialogue/manager.py)."""
    if label == "start":
        return "start"
    if label.startswith("new tree '"):
        return "new"
    if label.startswith("loaded '"):
        return "load"
    return "edit"
