"""Folders BTUF owns: made fresh or marked, and cleaned of only what BTUF wrote.

`btuf replay --session DIR` once deleted DIR and everything in it. Now a
folder BTUF writes sessions or demo output into is *claimed*: created fresh
with a marker file (`.btuf-owned`), reused only when it holds that marker,
and refused when it already holds someone else's files. The marker lists,
one JSON line each, every file and folder BTUF made there; `clean()` removes
exactly those (never following a link) and leaves anything else in place.
"""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path, PurePath
from typing import Collection

from .errors import WriteFailed, WriteRefused
from .names import printable
from .safe_files import write_regular_file

__all__ = ["MARKER", "OwnedFolder"]

MARKER = ".btuf-owned"
_HEADER = {"btuf_owned": 1, "about": "BTUF made this folder; the lines below are what it wrote here, "
                                     "and BTUF deletes only those."}
_KINDS = ("file", "dir", "owned")  # a file, a folder BTUF made, a nested owned folder
_MAX_MARKER_BYTES = 10_000_000
_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)


def _line(entry: dict[str, object]) -> bytes:
    return json.dumps(entry, ensure_ascii=True, separators=(",", ":")).encode("ascii") + b"\n"


class OwnedFolder:
    """A folder BTUF made; use `OwnedFolder.claim(path)`."""

    def __init__(self, path: Path, entries: dict[str, str]) -> None:
        self.path = path
        self._entries = entries  # relative path -> kind, in recording order

    # -- claiming ---------------------------------------------------------------------------

    @classmethod
    def claim(cls, path: str | os.PathLike[str], *, adopt: Collection[str] = ()) -> "OwnedFolder":
        """Make `path` fresh, or reuse it if BTUF marked it; refuse a folder of other files.

        `adopt` names entries an unmarked folder may hold and still be taken
        (e.g. the files an older BTUF wrote); they are kept, not recorded, so
        cleaning never removes them.
        """
        path = Path(path)
        try:
            info = os.lstat(path)
        except NotADirectoryError:
            raise WriteRefused(f"Cannot use {path}: a part of that path is a file, not a folder.") from None
        except PermissionError as exc:
            raise WriteFailed(f"Cannot use {path}: {exc.strerror}.", path, exc.errno) from None
        except FileNotFoundError:
            try:
                path.mkdir(parents=True)
            except FileExistsError:
                return cls.claim(path, adopt=adopt)  # made meanwhile by someone else: look again
            except (NotADirectoryError, OSError) as exc:
                raise WriteRefused(f"Cannot make the folder {path}: {exc.strerror}.") from None
            return cls._mark(path)
        if stat.S_ISLNK(info.st_mode):
            raise WriteRefused(f"{path} is a symbolic link; BTUF writes its sessions only into real folders.")
        if not stat.S_ISDIR(info.st_mode):
            raise WriteRefused(f"{path} is a file, not a folder.")
        marker = path / MARKER
        try:
            marker_info = os.lstat(marker)
        except FileNotFoundError:
            marker_info = None
        if marker_info is not None:
            if not stat.S_ISREG(marker_info.st_mode):
                raise WriteRefused(f"{marker} is not BTUF's marker file (it is not a regular file).")
            return cls(path, cls._read(marker))
        entries = sorted(os.listdir(path))
        if set(entries) <= set(adopt):
            return cls._mark(path)
        shown = ", ".join(printable(e) for e in entries[:3]) + (", …" if len(entries) > 3 else "")
        raise WriteRefused(
            f"{path} already holds files BTUF did not write ({shown}). BTUF uses a new or empty folder, "
            "or one it made itself, so that it never deletes anything of yours; choose another folder."
        )

    @classmethod
    def _mark(cls, path: Path) -> "OwnedFolder":
        try:
            fd = os.open(path / MARKER, os.O_WRONLY | os.O_CREAT | os.O_EXCL | _NOFOLLOW, 0o644)
        except FileExistsError:
            return cls.claim(path)  # another BTUF marked it meanwhile
        except OSError as exc:
            raise WriteFailed(f"Cannot write in {path}: {exc.strerror}.", path, exc.errno) from None
        try:
            os.write(fd, _line(_HEADER))
            os.fsync(fd)
        finally:
            os.close(fd)
        return cls(path, {})

    @staticmethod
    def _read(marker: Path) -> dict[str, str]:
        entries: dict[str, str] = {}
        fd = os.open(marker, os.O_RDONLY | _NOFOLLOW)
        try:
            raw = os.read(fd, _MAX_MARKER_BYTES)
        finally:
            os.close(fd)
        for line in raw.splitlines()[1:]:
            try:
                entry = json.loads(line)
            except (ValueError, RecursionError):
                continue  # a torn or mangled line: that file is simply not cleaned
            if not isinstance(entry, dict) or len(entry) != 1:
                continue
            kind, rel = next(iter(entry.items()))
            if kind in _KINDS and isinstance(rel, str) and _safe_relative(rel) is not None:
                entries[rel] = kind
        return entries

    # -- recording --------------------------------------------------------------------------

    @property
    def recorded(self) -> dict[str, str]:
        """What BTUF recorded writing here: relative path -> 'file', 'dir' or 'owned'."""
        return dict(self._entries)

    def _relative(self, where: str | os.PathLike[str]) -> str:
        where = PurePath(where)
        if where.is_absolute():
            try:
                where = where.relative_to(os.path.abspath(self.path))
            except ValueError:
                raise WriteRefused(f"{where} is not inside {self.path}.") from None
        rel = _safe_relative(str(where))
        if rel is None:
            raise WriteRefused(f"'{where}' is not a plain path inside {self.path}.")
        return rel

    def _append(self, rel: str, kind: str) -> None:
        if self._entries.get(rel) == kind:
            return
        try:
            fd = os.open(self.path / MARKER, os.O_WRONLY | os.O_APPEND | _NOFOLLOW)
            try:
                os.write(fd, _line({kind: rel}))
                os.fsync(fd)  # recorded before it is written, so a crash never leaves an unrecorded file
            finally:
                os.close(fd)
        except OSError as exc:
            raise WriteFailed(f"Cannot record a file in {self.path}: {exc.strerror}.", self.path, exc.errno) from None
        self._entries[rel] = kind

    def _make_parents(self, rel: str) -> None:
        parts = PurePath(rel).parts[:-1]
        for i in range(1, len(parts) + 1):
            sub = "/".join(parts[:i])
            folder = self.path / sub
            try:
                info = os.lstat(folder)
            except FileNotFoundError:
                self._append(sub, "dir")
                try:
                    os.mkdir(folder)
                except FileExistsError:
                    pass
                except OSError as exc:
                    raise WriteFailed(f"Cannot make the folder {folder}: {exc.strerror}.", folder, exc.errno) from None
                continue
            if not stat.S_ISDIR(info.st_mode):
                raise WriteRefused(f"{folder} is not a folder (a link or a file), so BTUF will not write into it.")

    def file(self, relative: str | os.PathLike[str]) -> Path:
        """Record that BTUF writes `relative` here, make its folders, and return its path."""
        rel = self._relative(relative)
        self._make_parents(rel)
        self._append(rel, "file")
        return self.path / rel

    def record(self, path: str | os.PathLike[str]) -> Path:
        """Record a file written here by other code (a path inside this folder, or relative to it)."""
        return self.file(path)

    def folder(self, relative: str | os.PathLike[str]) -> "OwnedFolder":
        """A nested owned folder (its own marker), cleaned along with this one."""
        rel = self._relative(relative)
        self._make_parents(rel)
        self._append(rel, "owned")
        return OwnedFolder.claim(self.path / rel)

    # -- cleaning ---------------------------------------------------------------------------

    def clean(self) -> list[Path]:
        """Remove what BTUF recorded writing here, and nothing else; returns the removed paths.

        Links are removed as links (their targets are untouched); a recorded
        file that became a folder, and folders that still hold other files,
        stay. The folder itself and its marker stay: it is still BTUF's.
        """
        removed: list[Path] = []
        kept: dict[str, str] = {}
        for rel, kind in self._entries.items():
            if kind == "owned":
                if not self._clean_nested(self.path / rel, removed):
                    kept[rel] = kind
            elif kind == "file":
                path = self.path / rel
                try:
                    info = os.lstat(path)
                except FileNotFoundError:
                    continue
                except OSError:
                    kept[rel] = kind
                    continue
                if stat.S_ISDIR(info.st_mode):
                    kept[rel] = kind
                    continue
                try:
                    os.unlink(path)
                    removed.append(path)
                except OSError:
                    kept[rel] = kind
        folders = [rel for rel, kind in self._entries.items() if kind == "dir"]
        for rel in sorted(folders, key=lambda r: r.count("/"), reverse=True):
            path = self.path / rel
            try:
                if stat.S_ISLNK(os.lstat(path).st_mode):
                    continue
                os.rmdir(path)
                removed.append(path)
            except FileNotFoundError:
                continue
            except OSError:
                kept[rel] = "dir"  # not empty: someone else's files are inside
        self._entries = {rel: self._entries[rel] for rel in self._entries if rel in kept}
        data = b"".join([_line(_HEADER), *(_line({kind: rel}) for rel, kind in self._entries.items())])
        write_regular_file(self.path / MARKER, data)
        return removed

    @staticmethod
    def _clean_nested(path: Path, removed: list[Path]) -> bool:
        """Clean a nested owned folder and remove it if only its marker is left; True when gone."""
        try:
            info = os.lstat(path)
        except FileNotFoundError:
            return True
        if not stat.S_ISDIR(info.st_mode) or not os.path.lexists(path / MARKER):
            return False  # no longer BTUF's folder: leave it
        nested = OwnedFolder.claim(path)
        removed.extend(nested.clean())
        if os.listdir(path) == [MARKER]:
            os.unlink(path / MARKER)
            try:
                os.rmdir(path)
            except OSError:
                return False
            removed.append(path)
            return True
        return False


def _safe_relative(text: str) -> str | None:
    """A normalised relative path inside a folder, or None (absolute, '..', the marker itself)."""
    path = PurePath(text)
    if path.is_absolute() or not path.parts:
        return None
    if any(part in ("..", ".", "") for part in path.parts) or path.parts[0] == MARKER:
        return None
    return "/".join(path.parts)
