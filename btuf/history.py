"""Session history: undo and redo any number of steps.

The history is a list of trees and a cursor. One spoken phrase — even a
compound one ("free the arm, reach the object and grasp it") — is one entry,
so it undoes as one step. With a `Journal`, every change is on disk before
the method returns, and `History.recover` rebuilds the session after a crash.
A change is journaled only if it can be read back (`files.check_storable`),
so a session can always be reopened.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

from .edits import Applied, apply_all
from .errors import HistoryError, TreeFileError
from .files import check_storable, tree_from_dict, tree_to_dict
from .journal import Journal, journal_damaged
from .model import Tree
from .registry import SkillRegistry
from .teaching_history import run_record

__all__ = ["History"]


class History:
    def __init__(self, tree: Tree, journal: Journal | None = None) -> None:
        self._trees: list[Tree] = [tree]
        self._labels: list[str] = ["start"]
        self._cursor = 0
        self._journal = journal
        if journal is not None and not journal.records and not journal.read_only:
            journal.append({"op": "start", "tree": tree_to_dict(tree)})

    @classmethod
    def recover(cls, journal: Journal, fallback: Tree) -> "History":
        """Rebuild a session from its journal (or start from `fallback`).

        A record whose tree does not load raises `JournalDamaged` naming its
        line; the journal is left as it is (see `journal.repair`).
        """
        history = cls(fallback, None)
        for line, record in zip(journal.lines, journal.records):
            op = record["op"]  # the journal checked each record's shape when it read it
            if op in ("start", "commit"):
                try:
                    tree = tree_from_dict(record["tree"], source="the tree")
                except TreeFileError as exc:
                    raise journal_damaged(journal.path, line, exc.message) from None
                if op == "start":
                    history._trees, history._labels, history._cursor = [tree], ["start"], 0
                else:
                    history._push(tree, record.get("label", ""))
            elif op == "undo":
                history._move(-record.get("steps", 1))
            elif op == "redo":
                history._move(record.get("steps", 1))
        history._journal = journal
        if not journal.records and not journal.read_only:
            journal.append({"op": "start", "tree": tree_to_dict(fallback)})
        return history

    def close(self) -> None:
        """Close the journal, if any (the history stays readable)."""
        if self._journal is not None:
            self._journal.close()

    @property
    def current(self) -> Tree:
        return self._trees[self._cursor]

    @property
    def undo_depth(self) -> int:
        return self._cursor

    @property
    def redo_depth(self) -> int:
        return len(self._trees) - 1 - self._cursor

    def commit(self, tree: Tree, label: str = "", details: Mapping[str, Any] | None = None) -> Tree:
        """Make `tree` current as one undo step; anything redoable is dropped.

        `details` are journaled with the change for the teaching history
        (`btuf.teaching_history`: change, phrase, heard, via, canonical);
        they cannot replace the record's op, label or tree.
        """
        # The label is the phrase as said; an undecodable input byte must not make the change unkeepable.
        label = label.encode("utf-8", "replace").decode("utf-8")
        if self._journal is not None:
            check_storable(tree)  # never journal what could not be read back
            extra = {k: v for k, v in (details or {}).items() if k not in ("op", "label", "tree") and v is not None}
            self._journal.append({"op": "commit", **extra, "label": label, "tree": tree_to_dict(tree)})
        self._push(tree, label)
        return tree

    def record_run(self, report: Any) -> None:
        """Journal what a run did (`teaching_history.run_record`), so the history can tell which fix followed which failure."""
        if self._journal is not None:
            self._journal.append(run_record(report))

    def apply(self, edits: Sequence[object], registry: SkillRegistry, label: str = "") -> Applied:
        """Apply a phrase's edits all-or-nothing, as one undo step."""
        result = apply_all(self.current, edits, registry)
        self.commit(result.tree, label or result.message)
        return result

    def undo(self, steps: int = 1) -> str:
        """Go back `steps` changes; returns what was undone, in words."""
        if steps < 1 or steps > self._cursor:
            raise HistoryError("There is nothing to undo." if self._cursor == 0 else
                               f"I can undo at most {self._cursor} steps.")
        self._log("undo", steps)
        undone = self._labels[self._cursor - steps + 1 : self._cursor + 1]
        self._move(-steps)
        return "; ".join(reversed(undone))

    def redo(self, steps: int = 1) -> str:
        if steps < 1 or steps > self.redo_depth:
            raise HistoryError("There is nothing to redo." if self.redo_depth == 0 else
                               f"I can redo at most {self.redo_depth} steps.")
        self._log("redo", steps)
        self._move(steps)
        return "; ".join(self._labels[self._cursor - steps + 1 : self._cursor + 1])

    def _log(self, op: str, steps: int) -> None:
        if self._journal is not None:
            self._journal.append({"op": op, "steps": steps})

    def _push(self, tree: Tree, label: str) -> None:
        del self._trees[self._cursor + 1 :]
        del self._labels[self._cursor + 1 :]
        self._trees.append(tree)
        self._labels.append(label)
        self._cursor += 1

    def _move(self, delta: int) -> None:
        self._cursor = max(0, min(len(self._trees) - 1, self._cursor + delta))
