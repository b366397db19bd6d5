"""Writing files without harming anything else: regular files only, no links followed.

`write_regular_file` is how BTUF replaces a file: the data goes to a temp file
in the target's folder, is fsynced, and is renamed over the target, so a
reader sees the old file or the new one, never half of one. It refuses a
target that is a symbolic link, a folder, a device node or a FIFO, because a
rename would replace the node itself (as root, `--out /dev/null` would replace
/dev/null) and writing through a link lets another user choose the file.

Crash logs go to a per-user folder (0700) under a fresh name opened with
O_EXCL and O_NOFOLLOW, never to a fixed name in a shared folder.
"""

from __future__ import annotations

import datetime as _dt
import errno as _errno
import os
import re
import secrets
import stat
import time
from pathlib import Path
from typing import Callable, Iterable

from .errors import WriteFailed, WriteRefused

__all__ = [
    "write_regular_file",
    "check_writable",
    "temp_name",
    "clean_temp_files",
    "fsync_folder",
    "state_dir",
    "crash_log_path",
    "write_crash_log",
]

_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
_CLOEXEC = getattr(os, "O_CLOEXEC", 0)
# .TARGET.PID.RANDOM.tmp (and .TARGET.PID.tmp, the name older BTUF versions used).
_TEMP = re.compile(r"^\.(?P<target>.+)\.(?P<pid>\d{1,10})(?:\.[0-9a-f]{8})?\.tmp$")
STALE_TEMP_SECONDS = 24 * 3600  # a temp file this old is stale even if its pid was reused


def _kind(mode: int) -> str:
    if stat.S_ISLNK(mode):
        return "a symbolic link"
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def check_writable(path: str | os.PathLike[str]) -> os.stat_result | None:
    """The target's lstat if it is a regular file, None if absent; `WriteRefused` otherwise."""
    path = Path(path)
    try:
        info = os.lstat(path)
    except FileNotFoundError:
        return None
    except NotADirectoryError:
        raise WriteRefused(f"Cannot write {path}: a part of that path is a file, not a folder.") from None
    except OSError as exc:
        raise WriteFailed(f"Cannot write {path}: {exc.strerror}.", path, exc.errno) from None
    if stat.S_ISREG(info.st_mode):
        return info
    kind = _kind(info.st_mode)
    what = "does not write through links" if kind == "a symbolic link" else "writes only regular files"
    raise WriteRefused(f"{path} is {kind}; BTUF {what}, so it left it alone.")


def _make_parent(folder: Path) -> None:
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        raise WriteRefused(f"Cannot write into {folder}: it (or a folder above it) is a file, not a folder.") from None
    except OSError as exc:
        raise WriteFailed(f"Cannot make the folder {folder}: {exc.strerror}.", folder, exc.errno) from None
    if not folder.is_dir():
        raise WriteRefused(f"Cannot write into {folder}: it is not a folder.")


def temp_name(target: str) -> str:
    """A temp file name for `target` in the same folder, marked with this process's pid."""
    return f".{target}.{os.getpid()}.{secrets.token_hex(4)}.tmp"


def write_regular_file(path: str | os.PathLike[str], data: bytes, *, mode: int = 0o666,
                       before_replace: Callable[[Path], None] | None = None) -> Path:
    """Replace (or create) the regular file `path` with `data`, atomically and durably.

    `before_replace(path)` runs once the new data is safely on disk and before
    the rename, e.g. to keep the old version. An existing file keeps its
    permissions; a new one gets `mode` (less the umask). On any failure the
    temp file is removed and the old file is unchanged.
    """
    path = Path(path)
    if path.name in ("", ".", ".."):
        raise WriteRefused(f"{path} is not a file name.")
    _make_parent(path.parent)
    old = check_writable(path)
    tmp = path.with_name(temp_name(path.name))
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | _NOFOLLOW | _CLOEXEC, mode)
        try:
            if old is not None:
                os.fchmod(fd, stat.S_IMODE(old.st_mode))
            _write_all(fd, data)
            os.fsync(fd)
        finally:
            os.close(fd)
        if before_replace is not None:
            before_replace(path)
        check_writable(path)  # again: it may have changed while the data was written
        os.replace(tmp, path)
        fsync_folder(path.parent)
    except OSError as exc:
        _remove_quietly(tmp)
        reason = "no space left on the disk" if exc.errno == _errno.ENOSPC else exc.strerror or str(exc)
        raise WriteFailed(f"Could not write {path}: {reason}.", path, exc.errno, reason) from None
    except BaseException:
        _remove_quietly(tmp)
        raise
    return path


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


def _remove_quietly(path: Path) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass


def fsync_folder(folder: str | os.PathLike[str]) -> None:
    """Make a rename in `folder` durable; silently skipped where folders cannot be fsynced."""
    try:
        fd = os.open(folder, os.O_RDONLY | _CLOEXEC)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _alive(pid: int) -> bool:
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # someone else's process: alive
    except (OverflowError, OSError):
        return False
    return True


def clean_temp_files(folder: str | os.PathLike[str], suffixes: Iterable[str] = (".yaml", ".json")) -> list[Path]:
    """Remove temp files that interrupted writes left in `folder`; returns what was removed.

    Only BTUF's own pattern (.TARGET.PID[.RANDOM].tmp, TARGET ending in one of
    `suffixes` or a numbered version of one), only regular files, and only when
    the writing process is gone (or the file is a day old): a save in progress
    in another BTUF is left alone.
    """
    folder = Path(folder)
    suffixes = tuple(suffixes)
    removed: list[Path] = []
    try:
        names = os.listdir(folder)
    except OSError:
        return removed
    now = time.time()
    for name in names:
        match = _TEMP.match(name)
        if match is None:
            continue
        target = re.sub(r"\.\d+$", "", match["target"])  # NAME.yaml.3 -> NAME.yaml
        if not target.endswith(suffixes):
            continue
        path = folder / name
        try:
            info = os.lstat(path)
        except OSError:
            continue
        if not stat.S_ISREG(info.st_mode):
            continue
        pid = int(match["pid"])
        if pid == os.getpid() or (_alive(pid) and now - info.st_mtime < STALE_TEMP_SECONDS):
            continue
        try:
            os.unlink(path)
            removed.append(path)
        except OSError:
            pass
    return removed


# -- crash logs -------------------------------------------------------------------------------


def state_dir() -> Path:
    """$XDG_STATE_HOME/btuf (~/.local/state/btuf); a relative XDG_STATE_HOME is ignored, as the spec says."""
    base = os.environ.get("XDG_STATE_HOME", "")
    root = Path(base) if base and os.path.isabs(base) else Path.home() / ".local" / "state"
    return root / "btuf"


def crash_log_path(when: _dt.datetime | None = None, pid: int | None = None) -> Path:
    """Where a crash log of this process goes: STATE/btuf/crash-YYYYmmdd-HHMMSS-PID.txt."""
    when = when or _dt.datetime.now()
    return state_dir() / f"crash-{when:%Y%m%d-%H%M%S}-{os.getpid() if pid is None else pid}.txt"


def _private_folder(folder: Path) -> int:
    """An fd of `folder` (made 0700 if missing), refusing links and other users' folders."""
    try:
        folder.parent.mkdir(parents=True, exist_ok=True)
        try:
            os.mkdir(folder, 0o700)
        except FileExistsError:
            pass
        fd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0) | _NOFOLLOW | _CLOEXEC)
    except OSError as exc:
        raise WriteFailed(f"Cannot use the folder {folder} for crash logs: {exc.strerror}.", folder, exc.errno) from None
    info = os.fstat(fd)
    if hasattr(os, "getuid") and info.st_uid != os.getuid():
        os.close(fd)
        raise WriteRefused(f"{folder} belongs to another user; BTUF keeps its crash logs only in a folder of yours.")
    if stat.S_IMODE(info.st_mode) & 0o077:
        os.fchmod(fd, 0o700)  # crash logs may quote what the operator said
    return fd


def write_crash_log(text: str) -> Path:
    """Write `text` to a new crash log (mode 0600) and return its path; never overwrites anything."""
    base = crash_log_path()
    dir_fd = _private_folder(base.parent)
    try:
        for attempt in range(100):  # two crashes in one second of one process: -2, -3, ...
            name = base.name if attempt == 0 else f"{base.stem}-{attempt + 1}{base.suffix}"
            try:
                fd = os.open(name, os.O_WRONLY | os.O_CREAT | os.O_EXCL | _NOFOLLOW | _CLOEXEC, 0o600, dir_fd=dir_fd)
            except FileExistsError:
                continue
            except OSError as exc:
                raise WriteFailed(f"Cannot write a crash log in {base.parent}: {exc.strerror}.", base.parent, exc.errno) from None
            try:
                _write_all(fd, text.encode("utf-8", "backslashreplace"))
                os.fsync(fd)
            except OSError as exc:
                raise WriteFailed(f"Cannot write the crash log {base.parent / name}: {exc.strerror}.",
                                  base.parent / name, exc.errno) from None
            finally:
                os.close(fd)
            return base.parent / name
        raise WriteRefused(f"Too many crash logs named {base.name} already in {base.parent}.")
    finally:
        os.close(dir_fd)
