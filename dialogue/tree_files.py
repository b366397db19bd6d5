"""The dialogue's handlers of the named trees: new, save and load, each asking first when it would lose something.

A part of `DialogueManager` (a mixin: the manager's state is its own, these
read and change it): unsaved changes are asked about before a new or loaded
tree replaces them; a save over another saved tree asks, and so does a save
of a tree known to fail from the scenario's start.
"""

from __future__ import annotations

from typing import Callable

from btuf import new_tree
from btuf.guided import plural
from btuf.store import slug

from .language.intents import Load, New, Save
from .language.reading import Reader
from .language.understanding import Understanding
from .turns import Turn

__all__ = ["TreeFiles"]


class TreeFiles:
    """New, save and load, for `DialogueManager`."""

    def _know_saved_names(self) -> None:
        """The grammar and the tolerant reading rebuilt with the store's names (one scan of the store)."""
        names = self.store.names()
        self.understanding = Understanding(self.registry, names)
        self.reader = Reader(self.registry, names, self.store)

    def _unsaved_guard(self, what: str, then: Callable[[Turn], None], turn: Turn) -> None:
        if self.unsaved and self.tree.tbtn > new_tree().tbtn:
            self._ask(f"The tree has changes that are not saved. {what} anyway?", then, turn)
        else:
            then(turn)

    def _new(self, intent: New, turn: Turn) -> None:
        name = intent.tree_name or "new task"

        def start(t: Turn) -> None:
            self.history.commit(new_tree(name), f"new tree '{name}'", {"change": "new"})
            self.saved_as, self.unsaved = None, False
            self._stop_teaching()
            t.replies.append(f"Started a new tree, '{name}'.")
            self._show(t)

        self._unsaved_guard(f"Start '{name}'", start, turn)

    def _save(self, intent: Save, turn: Turn) -> None:
        name = intent.tree_name or self.saved_as or self.tree.name

        def save(t: Turn) -> None:
            path = self.store.save(self.tree, name, replace=True)
            self.saved_as, self.unsaved = name, False
            self._know_saved_names()  # the new name can be said
            t.replies.append(f"Saved as '{name}' ({path}).")

        def replace_asked(t: Turn) -> None:
            # The tree this session saved or loaded is updated without asking (its versions are kept).
            ours = self.saved_as is not None and slug(self.saved_as) == slug(name)
            taken = None if self.replace_saved or ours else self.store.taken(name)
            if taken is None:
                save(t)
                return
            steps = f"{plural(taken.steps, 'step')}, " if taken.steps is not None else ""
            self._ask(f"'{taken.existing}' is already saved ({steps}{taken.path}); replace it?", save, t)

        known = self.scene.known(self.tree)
        if known is not None and known.outcome == "failure":
            where = f"{known.failed_node} fails" if known.failed_node else "it fails"
            self._ask(f"This tree does not work from the start: {where}. Save it as '{name}' anyway?", replace_asked, turn)
        else:
            replace_asked(turn)

    def _load(self, intent: Load, turn: Turn) -> None:
        name = self.store.find(intent.tree_name)
        previous = intent.previous  # "load the previous pick and place": the version saved before it

        def load(t: Turn) -> None:
            if previous:
                tree = self.store.load_previous(name, previous, self.registry)
                label = f"the version of '{name}' saved before the last"
            else:
                tree, label = self.store.load(name, self.registry), f"'{name}'"
            self.history.commit(tree, f"loaded {label}", {"change": "load"})
            self.saved_as, self.unsaved = name, False
            self._stop_teaching()
            t.replies.append(f"Loaded {label}.")
            self._show(t)

        self._unsaved_guard(f"Load '{name}'", load, turn)
