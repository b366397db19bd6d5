"""One writer per session: an advisory lock on a file in the session folder.

Two chats on one session interleaved their histories, and one's undo undid
the other's edit. A session is now opened under `fcntl.flock` on
`session.lock`, taken without waiting: a second BTUF is refused at once with
the first one's pid. The operating system drops the lock when the holder
exits or crashes, so a stale lock can never block a session; the file itself
stays (deleting lock files lets two processes lock different files).
"""

from __future__ import annotations

import errno
import fcntl
import os
import stat
from pathlib import Path

from .errors import SessionError, SessionLocked

__all__ = ["LOCK_NAME", "SessionLock", "lock_session"]

LOCK_NAME = "session.lock"
_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
_CLOEXEC = getattr(os, "O_CLOEXEC", 0)


class SessionLock:
    """A held session lock; release it with `release()` or a `with` block."""

    def __init__(self, path: Path, fd: int) -> None:
        self.path = path
        self._fd: int | None = fd

    @property
    def held(self) -> bool:
        """True until `release()`."""
        return self._fd is not None

    def release(self) -> None:
        """Give the session up (idempotent)."""
        if self._fd is None:
            return
        fd, self._fd = self._fd, None
        try:
            os.ftruncate(fd, 0)  # no stale pid for the next reader
        except OSError:
            pass
        os.close(fd)  # closing drops the flock

    def __enter__(self) -> "SessionLock":
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()

    def __del__(self) -> None:  # a forgotten lock is released with its object, as the OS would at exit
        self.release()


def _holder(fd: int) -> int | None:
    try:
        os.lseek(fd, 0, os.SEEK_SET)
        text = os.read(fd, 32).decode("ascii", "replace").strip()
    except OSError:
        return None
    return int(text) if text.isdigit() else None


def lock_session(folder: str | os.PathLike[str], *, name: str = LOCK_NAME) -> SessionLock:
    """Take the session in `folder` for this process, or raise `SessionLocked` naming the holder's pid."""
    path = Path(folder) / name
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT | _NOFOLLOW | _CLOEXEC, 0o644)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise SessionError(f"{path} is a symbolic link; BTUF does not follow links in session folders.") from None
        raise SessionError(f"Cannot open the session lock {path}: {exc.strerror}.") from None
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        raise SessionError(f"{path} is not a regular file, so it cannot lock the session.")
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as exc:
        pid = _holder(fd)
        os.close(fd)
        if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
            who = f"another BTUF (pid {pid})" if pid is not None else "another BTUF"
            raise SessionLocked(
                f"This session is open in {who}. Close it there first, or open this one read-only.", pid, path
            ) from None
        raise SessionError(f"Cannot lock the session {path}: {exc.strerror}.") from None
    try:
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode("ascii"))
        os.fsync(fd)
    except OSError:
        pass  # the lock holds without the pid; a second BTUF just cannot name us
    return SessionLock(path, fd)
