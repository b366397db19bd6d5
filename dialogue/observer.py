"""Who watches a session: the hook the live view (and a run's video) hangs on, without the dialogue knowing them.

The dialogue manager tells its `SessionObserver` what happened: the words
said and the replies, the tree after every change, each tick of a run, and
the run's end. The command line passes one in (`btuf chat --view`); the
dialogue never imports the view, so the manager stays testable as text in,
text out. Every method does nothing here, so an observer overrides only what
it shows. `run_ticked` is called in the run loop's own thread, between ticks:
it may take a moment (render a camera frame, wait to keep real time), never long.
"""

from __future__ import annotations

from typing import Any, Sequence

from btuf import RunReport, Runner
from btuf.model import Tree

__all__ = ["SessionObserver", "Observers"]


class SessionObserver:
    """Does nothing; subclass it and override what you watch."""

    def heard(self, said: str) -> None:
        """The operator's input, as typed or understood, before it is handled."""

    def replied(self, replies: Sequence[str]) -> None:
        """What the robot answered to it."""

    def tree_changed(self, tree: Tree) -> None:
        """The tree after an edit, an undo or redo, a load or a new tree."""

    def run_started(self, runner: Runner) -> None:
        """A run is about to tick its first tick (`runner.tree`, `runner.world`)."""

    def run_ticked(self, runner: Runner) -> None:
        """One tick is done: `runner.statuses` holds each node's status so far."""

    def run_ended(self, runner: Runner, report: RunReport) -> None:
        """The run finished, failed or was stopped."""

    def scene_changed(self, world: Any) -> None:
        """The world changed outside a run (put back to the scenario's start, say)."""


class Observers(SessionObserver):
    """Several observers as one, told in order."""

    def __init__(self, *observers: SessionObserver) -> None:
        self.observers = [o for o in observers if o is not None]

    def heard(self, said: str) -> None:
        for o in self.observers:
            o.heard(said)

    def replied(self, replies: Sequence[str]) -> None:
        for o in self.observers:
            o.replied(replies)

    def tree_changed(self, tree: Tree) -> None:
        for o in self.observers:
            o.tree_changed(tree)

    def run_started(self, runner: Runner) -> None:
        for o in self.observers:
            o.run_started(runner)

    def run_ticked(self, runner: Runner) -> None:
        for o in self.observers:
            o.run_ticked(runner)

    def run_ended(self, runner: Runner, report: RunReport) -> None:
        for o in self.observers:
            o.run_ended(runner, report)

    def scene_changed(self, world: Any) -> None:
        for o in self.observers:
            o.scene_changed(world)
