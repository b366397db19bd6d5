"""A crash-safe session journal that never loses an acknowledged record.

Each accepted change is one line, written, flushed and fsynced before the
change is acknowledged, so after a crash (even kill -9) every acknowledged
edit is on disk. A line carries a CRC32 of its record's exact bytes::

    {"crc32":"1c291ca3","record":{"op":"commit","label":"...","tree":{...}}}

so damage is told apart from a torn write:

- a *torn last line* (no newline: the write was cut off, never acknowledged)
  is dropped on reopening, and `Journal.dropped` says so;
- a *damaged complete line* anywhere raises `JournalDamaged` naming the line,
  and nothing is truncated or rewritten: `repair()` keeps every intact record,
  moves the original aside (journal.jsonl.damaged-N) and writes the mended
  journal atomically.

Journals written before checksums (plain JSON lines) still read back; new
records appended to them carry checksums (the format is in `journal_format`).
Records carry the whole resulting tree, so replaying needs no registry. The
file is opened without following a symbolic link, and only if it is a
regular file.
"""

from __future__ import annotations

import errno as _errno
import os
import stat
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .errors import BTUFError, SessionError, WriteFailed
from .journal_format import MAX_STEPS, check_record, frame_record, journal_damaged, scan_journal
from .safe_files import fsync_folder, write_regular_file

__all__ = ["Journal", "RepairReport", "check_record", "journal_damaged", "repair", "MAX_STEPS"]

_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
_CLOEXEC = getattr(os, "O_CLOEXEC", 0)


def _open(path: Path, flags: int) -> int:
    try:
        fd = os.open(path, flags | _NOFOLLOW | _CLOEXEC | getattr(os, "O_NONBLOCK", 0), 0o600)
    except OSError as exc:
        if exc.errno == _errno.ELOOP:
            raise SessionError(
                f"The session journal {path} is a symbolic link; BTUF does not follow links for its journals."
            ) from None
        raise SessionError(f"Cannot open the session journal {path}: {exc.strerror}.") from None
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        raise SessionError(f"The session journal {path} is not a regular file.")
    return fd


def _read_all(fd: int) -> bytes:
    chunks = []
    while True:
        chunk = os.read(fd, 1 << 20)
        if not chunk:
            return b"".join(chunks)
        chunks.append(chunk)


class Journal:
    """Append-only checksummed JSON lines. Use `Journal.open(path)`.

    `records` holds what was acknowledged before (and since); `lines` their
    line numbers; `dropped` says, in words, if a torn last record was left out.
    """

    def __init__(self, path: Path, fd: int | None, records: list[dict[str, Any]], lines: list[int],
                 dropped: str = "") -> None:
        self.path = path
        self.records = records
        self.lines = lines
        self.dropped = dropped
        self.read_only = fd is None
        self._fd = fd

    @classmethod
    def open(cls, path: str | os.PathLike[str], *, read_only: bool = False) -> "Journal":
        """Open (or create) a journal and read it back; raises `JournalDamaged` for a damaged line.

        `read_only` reads without creating, changing or appending anything.
        """
        path = Path(path)
        if read_only:
            if not os.path.lexists(path):
                return cls(path, None, [], [])
            fd = _open(path, os.O_RDONLY)
            try:
                scan = scan_journal(_read_all(fd), lenient=False, path=path)
            finally:
                os.close(fd)
            return cls(path, None, scan.records, scan.lines, _torn_note(scan.torn))
        path.parent.mkdir(parents=True, exist_ok=True)
        existed = os.path.lexists(path)
        fd = _open(path, os.O_RDWR | os.O_CREAT | os.O_APPEND)
        try:
            scan = scan_journal(_read_all(fd), lenient=False, path=path)
            if scan.torn:
                os.ftruncate(fd, scan.end)  # only the unacknowledged bytes of the last write
            if scan.needs_newline:
                os.write(fd, b"\n")
                scan.end += 1
            if scan.torn or scan.needs_newline:
                os.fsync(fd)
            if not existed:
                fsync_folder(path.parent)  # the new file's name must survive a crash too
        except OSError as exc:
            os.close(fd)
            raise SessionError(f"Cannot open the session journal {path}: {exc.strerror}.") from None
        except BaseException:
            os.close(fd)
            raise
        return cls(path, fd, scan.records, scan.lines, _torn_note(scan.torn))

    def append(self, record: dict[str, Any]) -> None:
        """Write one record durably; returns only once it is on disk, or raises and keeps nothing."""
        if self.read_only:
            raise SessionError("This session is open read-only, so changes cannot be kept.")
        if self._fd is None:
            raise SessionError(f"The session journal {self.path} is closed, so changes cannot be kept.")
        try:
            line = frame_record(record)
        except (ValueError, UnicodeEncodeError) as exc:
            raise SessionError(f"That change cannot be written to the session journal: {exc}.") from None
        before = None
        try:
            before = os.fstat(self._fd).st_size
            view = memoryview(line)
            while view:
                view = view[os.write(self._fd, view):]
            os.fsync(self._fd)
        except OSError as exc:
            self._take_back(before, len(line))
            reason = "no space left on the disk" if exc.errno == _errno.ENOSPC else exc.strerror
            raise WriteFailed(f"Could not write the session journal {self.path}: {reason}; the change was not kept.",
                              self.path, exc.errno) from None
        self.records.append(record)
        self.lines.append((self.lines[-1] if self.lines else 0) + 1)

    def _take_back(self, before: int | None, length: int) -> None:
        """Remove a half-written line, so it never sits before the next one; else it is a torn last line."""
        if before is None or self._fd is None:
            return
        try:
            if os.fstat(self._fd).st_size <= before + length:  # only our bytes: nobody appended since
                os.ftruncate(self._fd, before)
        except OSError:
            pass

    def close(self) -> None:
        """Close the file (idempotent); later appends are refused."""
        if self._fd is not None:
            fd, self._fd = self._fd, None
            os.close(fd)

    def __enter__(self) -> "Journal":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _torn_note(torn: int) -> str:
    if not torn:
        return ""
    return ("The last change in the session journal was cut off while it was being written, "
            f"so it was never acknowledged; it was left out ({torn} bytes).")


# -- repair -------------------------------------------------------------------------------------


@dataclass(frozen=True)
class RepairReport:
    """What `repair` did: records kept, lines dropped (line, why), where the original went."""

    kept: int
    dropped: tuple[tuple[int, str], ...]
    torn: bool
    aside: Path | None

    @property
    def changed(self) -> bool:
        """Whether the journal was rewritten (and the original moved aside)."""
        return self.aside is not None


def _tree_problem(record: dict[str, Any]) -> str | None:
    if record["op"] not in ("start", "commit"):
        return None
    from .files import tree_from_dict  # here, not at the top: files is heavy and the journal is not

    try:
        tree_from_dict(record["tree"], source="the tree")
    except BTUFError as exc:
        return exc.message
    return None


def _move_aside(path: Path) -> Path:
    """Keep the original under journal.jsonl.damaged-N (the first free N); never overwrites."""
    for n in range(1, 10_000):
        aside = path.with_name(f"{path.name}.damaged-{n}")
        try:
            os.link(path, aside, follow_symlinks=False)
            return aside
        except FileExistsError:
            continue
        except OSError:  # a filesystem without hard links: copy, still refusing to overwrite
            try:
                fd = os.open(aside, os.O_WRONLY | os.O_CREAT | os.O_EXCL | _NOFOLLOW | _CLOEXEC, 0o600)
            except FileExistsError:
                continue
            try:
                os.write(fd, path.read_bytes())
                os.fsync(fd)
            finally:
                os.close(fd)
            return aside
    raise SessionError(f"There are too many damaged copies of {path} already.")


def repair(path: str | os.PathLike[str], *, lock: bool = True) -> RepairReport:
    """Mend a damaged journal: keep every intact record, move the original aside, write atomically.

    A record is intact when its line is whole, its checksum matches and its
    tree loads. With `lock`, the session folder is locked first, so a session
    open in another BTUF is never repaired under it (`SessionLocked`).
    """
    from .lock import lock_session

    path = Path(path)
    held = lock_session(path.parent) if lock else None
    try:
        fd = _open(path, os.O_RDONLY)
        try:
            scan = scan_journal(_read_all(fd), lenient=True, path=path)
        finally:
            os.close(fd)
        kept: list[dict[str, Any]] = []
        dropped = list(scan.damaged)
        for number, record in zip(scan.lines, scan.records):
            problem = _tree_problem(record)
            if problem is None:
                kept.append(record)
            else:
                dropped.append((number, problem))
        dropped.sort()
        if not dropped and not scan.torn and not scan.needs_newline:
            return RepairReport(len(kept), (), False, None)
        aside = _move_aside(path)
        write_regular_file(path, b"".join(frame_record(r) for r in kept), mode=0o600)
        return RepairReport(len(kept), tuple(dropped), bool(scan.torn), aside)
    finally:
        if held is not None:
            held.release()
