"""A session folder opened safely, in one call: owned, locked, cleaned if asked, journaled.

The order matters and is easy to get wrong at each call site, so it lives
here: claim the folder (never someone else's), lock it (one writer), clean it
of BTUF's own earlier files only when a fresh start is wanted (after the lock,
so another BTUF's live session is never emptied), then open the journal.
Read-only opening touches nothing: no marker, no lock, no truncation.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from .errors import SessionError
from .journal import Journal
from .lock import LOCK_NAME, SessionLock, lock_session
from .owned import OwnedFolder

__all__ = ["JOURNAL_NAME", "OLDER_SESSION_FILES", "Session", "open_session"]

JOURNAL_NAME = "journal.jsonl"
# What a session folder written by a BTUF from before owned folders may hold; such a
# folder is taken over for resuming (its files are kept, never cleaned).
OLDER_SESSION_FILES = frozenset({JOURNAL_NAME, "pictures", "final.yaml", "voice", LOCK_NAME})


@dataclass
class Session:
    """An open session: its folder, its lock (None when read-only) and its journal."""

    path: Path
    journal: Journal
    folder: OwnedFolder | None
    lock: SessionLock | None

    @property
    def read_only(self) -> bool:
        """A read-only session holds no lock and writes nothing."""
        return self.lock is None

    def file(self, relative: str) -> Path:
        """A path for a file BTUF writes in the session (a picture, final.yaml), recorded as BTUF's."""
        if self.folder is None:
            raise SessionError("This session is open read-only, so nothing is written in it.")
        return self.folder.file(relative)

    def picture_path(self, stem: str, suffix: str = ".png") -> Path:
        """Where a picture of the session goes (pictures/STEM.png), with its .dot recorded too."""
        self.file(f"pictures/{stem}.dot")  # `pictures.render` writes the DOT text beside the image
        return self.file(f"pictures/{stem}{suffix}")

    def close(self) -> None:
        """Close the journal and give the session up (idempotent)."""
        self.journal.close()
        if self.lock is not None:
            self.lock.release()

    def __enter__(self) -> "Session":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def open_session(path: str | os.PathLike[str], *, fresh: bool = False, read_only: bool = False) -> Session:
    """Open the session folder `path`.

    `fresh` starts from nothing: the files BTUF recorded writing there are
    removed (others stay), as `replay` without `--resume` wants. Raises
    `WriteRefused` for a folder holding other files, `SessionLocked` when
    another BTUF has it open, `JournalDamaged` for a damaged journal.
    """
    path = Path(path)
    if read_only:
        return Session(path, Journal.open(path / JOURNAL_NAME, read_only=True), None, None)
    # A fresh start never adopts an unmarked folder: its old journal would be replayed, not replaced.
    folder = OwnedFolder.claim(path, adopt=() if fresh else OLDER_SESSION_FILES)
    lock = lock_session(path)
    try:
        if fresh:
            folder.clean()
        journal = Journal.open(folder.file(JOURNAL_NAME))
    except BaseException:
        lock.release()
        raise
    return Session(path, journal, folder, lock)
