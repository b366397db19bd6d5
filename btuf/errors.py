"""One root error type for the core, with categories below it.

Every message is written for the operator — a caregiver, not a programmer —
and names the step, skill or file it is about. Errors carry the data a caller
needs to repair the situation (candidates for an ambiguous name, suggestions
for an unknown skill), so the dialogue can ask a question instead of failing.
"""

from __future__ import annotations

__all__ = [
    "BTUFError",
    "EditError",
    "NoSuchTarget",
    "AmbiguousTarget",
    "WrongSkillKind",
    "UnknownSkill",
    "InvalidTree",
    "TreeFileError",
    "XMLTreeError",
    "HistoryError",
    "StoreError",
    "NameTaken",
    "InvalidName",
    "SessionError",
    "SessionLocked",
    "JournalDamaged",
    "OutputError",
    "WriteRefused",
    "WriteFailed",
    "RunError",
]


class BTUFError(Exception):
    """Root of every error the BTUF core raises on purpose."""

    def __init__(self, message: str) -> None:
        super().__init__(message)
        self.message = message

    def __str__(self) -> str:
        return self.message


class EditError(BTUFError):
    """An edit could not be applied; the tree is unchanged."""


class NoSuchTarget(EditError):
    """The edit names a step, condition or alternative that does not exist."""


class AmbiguousTarget(EditError):
    """A name matches several places; `candidates` are their addresses ("step 2")."""

    def __init__(self, message: str, candidates: tuple[str, ...]) -> None:
        super().__init__(message)
        self.candidates = candidates


class WrongSkillKind(EditError):
    """An action was used where a condition belongs, or the other way round."""


class UnknownSkill(BTUFError):
    """A skill id is not in the registry; `suggestions` are close ids."""

    def __init__(self, message: str, skill: str, suggestions: tuple[str, ...] = ()) -> None:
        super().__init__(message)
        self.skill = skill
        self.suggestions = suggestions


class InvalidTree(BTUFError):
    """A tree breaks a structural rule (for guided trees: the base structure)."""


class TreeFileError(BTUFError):
    """A tree file could not be read; nothing was loaded."""


class XMLTreeError(TreeFileError):
    """BehaviorTree.CPP XML could not be read or written; nothing was loaded.

    `node_path` says where in the XML (``MainTree/Sequence[steps]/Foo``, line
    when known); `suggestions` are close node types for an unknown one.
    """

    def __init__(self, message: str, node_path: str | None = None, suggestions: tuple[str, ...] = ()) -> None:
        super().__init__(message)
        self.node_path = node_path
        self.suggestions = suggestions


class HistoryError(BTUFError):
    """Nothing to undo or redo."""


class StoreError(BTUFError):
    """A named tree could not be found or saved."""


class NameTaken(StoreError):
    """Saving would replace a saved tree: the same name, or one that reduces to the same file.

    `existing` is the saved tree's name, `steps` its step count (None when the
    file cannot be read), `path` its file. Save with `replace=True` to overwrite.
    """

    def __init__(self, message: str, name: str, existing: str, steps: int | None, path: object) -> None:
        super().__init__(message)
        self.name = name
        self.existing = existing
        self.steps = steps
        self.path = path


class InvalidName(BTUFError):
    """A tree or session name is empty, too long, or not a plain name."""

    def __init__(self, message: str, name: str) -> None:
        super().__init__(message)
        self.name = name


class SessionError(BTUFError):
    """A session could not be opened, locked or written."""


class SessionLocked(SessionError):
    """Another BTUF process holds the session; `pid` is its process id (None if unknown)."""

    def __init__(self, message: str, pid: int | None, path: object) -> None:
        super().__init__(message)
        self.pid = pid
        self.path = path


class JournalDamaged(SessionError):
    """A complete journal record is damaged; nothing was changed. `journal.repair` mends it."""

    def __init__(self, message: str, path: object, line: int, reason: str) -> None:
        super().__init__(message)
        self.path = path
        self.line = line
        self.reason = reason


class OutputError(BTUFError):
    """A file or folder could not be written (or cleaned) safely."""


class WriteRefused(OutputError):
    """BTUF will not write there: a link, a device, a FIFO, a folder, or a folder it does not own."""


class WriteFailed(OutputError):
    """The system refused a write (`errno`, e.g. ENOSPC for a full disk); the old file is unchanged."""

    def __init__(self, message: str, path: object, errno: int | None, reason: str = "") -> None:
        super().__init__(message)
        self.path = path
        self.errno = errno
        self.reason = reason or message


class RunError(BTUFError):
    """A tree could not be run (for example a skill with no implementation)."""
