"""What the live page shows, held in one place and versioned.

The session pushes into a `LiveState` (a new tree after an edit, statuses
each tick, each dialogue turn, camera frames); the server's handlers wait on
it. Every change bumps `version`, so a page that missed updates (a second
tab, a reconnect) simply asks for the newest snapshot: nothing is queued per
client, and a slow browser never slows the robot.
"""

from __future__ import annotations

import json
import threading
from dataclasses import dataclass
from typing import Any, Mapping

from btuf.guided import addresses
from btuf.model import Node, Tree
from btuf.pictures import LEGEND_COLOURS, LEGEND_SYMBOLS, node_label, shown_statuses
from btuf.registry import SkillRegistry

__all__ = ["LiveState", "tree_rows", "LEGEND"]

# What the page's legend says: the pictures' own legend, word for word.
LEGEND = {
    "symbols": [{"symbol": symbol, "meaning": meaning} for symbol, meaning in LEGEND_SYMBOLS],
    "colours": [{"status": status, "colour": colour, "meaning": meaning} for status, colour, meaning in LEGEND_COLOURS],
}


def tree_rows(tree: Tree, registry: SkillRegistry | None) -> list[dict[str, Any]]:
    """The tree as the page lists it: one row per node, in reading order, with its depth and label.

    Each snapshot adds the statuses as the pictures show them (`btuf.pictures.shown_statuses`):
    the root by the run's outcome, steps halted by a goal that came true as done.
    """
    names = addresses(tree)
    rows: list[dict[str, Any]] = []

    def visit(node: Node, depth: int) -> None:
        rows.append({
            "id": node.id,
            "depth": depth,
            "kind": node.kind.value,
            "label": node_label(node, names.get(node.id), registry),
        })
        for child in node.children:
            visit(child, depth + 1)

    visit(tree.root, 0)
    return rows


@dataclass
class _Snapshot:
    version: int
    data: dict[str, Any]


class LiveState:
    """The page's state; every method is safe to call from any thread."""

    def __init__(self, registry: SkillRegistry | None = None, title: str = "BTUF") -> None:
        self.registry = registry
        self._changed = threading.Condition()
        self._version = 0
        self._tree: Tree | None = None
        self._rows: list[dict[str, Any]] = []
        self._tree_version = 0  # bumped by a new tree only: what a page must see at once
        self._statuses: dict[str, str] = {}
        self._dialogue: list[dict[str, str]] = []
        self._failure: dict[str, str] | None = None
        self._outcome = ""
        self._frame: bytes | None = None
        self._frame_number = 0
        self._closed = False
        self._encoded: tuple[int, bytes] | None = None  # the newest state as JSON, made once per version
        self.title = title

    # -- what the session pushes ----------------------------------------------

    def show_tree(self, tree: Tree, statuses: Mapping[str, str] | None = None) -> None:
        """A new tree (an edit, a load): statuses start afresh unless given."""
        rows = tree_rows(tree, self.registry)  # labels and depths once a tree; each tick only adds statuses
        with self._changed:
            self._tree = tree
            self._tree_version += 1
            self._rows = rows
            self._statuses = dict(statuses or {})
            self._outcome = ""
            self._bump()

    def show_statuses(self, statuses: Mapping[str, str], outcome: str = "") -> None:
        """Each node's status during or after a run; `outcome` ("success", "failure", "stopped") once it ended."""
        with self._changed:
            self._statuses = dict(statuses)
            self._outcome = outcome
            self._bump()

    def show_failure(self, node_id: str | None, step: str, reason: str) -> None:
        with self._changed:
            self._failure = {"node": node_id or "", "step": step, "reason": reason}
            self._bump()

    def clear_failure(self) -> None:
        with self._changed:
            self._failure = None
            self._bump()

    def say(self, who: str, text: str) -> None:
        """One line of the dialogue: `who` is "you" or "robot"."""
        with self._changed:
            self._dialogue.append({"who": who, "text": text})
            del self._dialogue[:-200]  # the page shows a conversation, not a log
            self._bump()

    def show_frame(self, png: bytes) -> None:
        with self._changed:
            self._frame = png
            self._frame_number += 1
            self._bump()

    def close(self) -> None:
        """The session ended: wake every waiting stream so it can finish."""
        with self._changed:
            self._closed = True
            self._bump()

    # -- what the server reads ----------------------------------------------------

    @property
    def closed(self) -> bool:
        return self._closed

    @property
    def version(self) -> int:
        return self._version

    @property
    def tree_version(self) -> int:
        return self._tree_version

    def frame(self) -> bytes | None:
        with self._changed:
            return self._frame

    def snapshot(self) -> _Snapshot:
        with self._changed:
            tree = self._tree
            shown = shown_statuses(tree, self._statuses, self._outcome or None) if tree is not None else {}
            data = {
                "title": tree.name if tree is not None else self.title,
                "rows": [{**row, "status": shown.get(row["id"], "")} for row in self._rows],
                "dialogue": list(self._dialogue),
                "failure": self._failure,
                "outcome": self._outcome,
                "frame": self._frame_number if self._frame is not None else 0,
                "legend": LEGEND,
                "version": self._version,
            }
            return _Snapshot(self._version, data)

    def encoded(self) -> tuple[int, bytes]:
        """(version, the snapshot as JSON bytes), encoded once however many streams ask."""
        with self._changed:
            if self._encoded is not None and self._encoded[0] == self._version:
                return self._encoded
            snapshot = self.snapshot()
        data = json.dumps(snapshot.data, separators=(",", ":")).encode()  # outside the lock each tick takes
        with self._changed:
            if self._encoded is None or self._encoded[0] < snapshot.version:
                self._encoded = (snapshot.version, data)
        return snapshot.version, data

    def wait(self, after: int, timeout: float) -> int:
        """Block until the version passes `after` (or `timeout`, or close); the version then."""
        with self._changed:
            self._changed.wait_for(lambda: self._version > after or self._closed, timeout=timeout)
            return self._version

    def wait_tree(self, after: int, timeout: float) -> None:
        """Block until a tree newer than `after` is shown (or `timeout`, or close)."""
        with self._changed:
            self._changed.wait_for(lambda: self._tree_version > after or self._closed, timeout=timeout)

    def _bump(self) -> None:
        self._version += 1
        self._changed.notify_all()
