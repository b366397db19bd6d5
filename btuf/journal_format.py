"""The journal's line format: a checksummed JSON record per line, and reading lines back.

Pure functions on bytes (no files), so the format can be tested and fuzzed on
its own; `btuf.journal` does the file handling. A line is::

    {"crc32":"1c291ca3","record":{"op":"commit","label":"...","tree":{...}}}

where the CRC32 covers the record's exact bytes. Lines without the frame are
records written by a BTUF from before checksums, read as they are, but only
before the first checksummed line.
"""

from __future__ import annotations

import json
import re
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .errors import JournalDamaged

__all__ = ["MAX_STEPS", "Scan", "check_record", "frame_record", "journal_damaged", "scan_journal"]

MAX_STEPS = 1_000_000  # undo/redo steps in one record; far more than any session holds
_OPS = ("start", "commit", "undo", "redo", "run")
_FRAME = re.compile(rb'\{"crc32":"([0-9a-f]{8})","record":(.*)\}', re.DOTALL)
_FRAME_START = b'{"crc32":'


def check_record(record: Any) -> str | None:
    """Why `record` is not a journal record BTUF writes, or None if it is one."""
    if not isinstance(record, dict):
        return "it is not a record"
    op = record.get("op")
    if op not in _OPS:
        return f"it has no known operation (op is {_short(op)})"
    if op == "run":  # what a run did, for the teaching history: plain text fields, or none
        for key, value in record.items():
            if key != "op" and value is not None and not isinstance(value, (str, bool)):
                return f"the run record's {key} is not text"
        return None
    if op in ("start", "commit"):
        if not isinstance(record.get("tree"), dict):
            return f"the {op} record holds no tree"
        if not isinstance(record.get("label", ""), str):
            return f"the {op} record's label is not text"
    else:
        steps = record.get("steps", 1)
        if isinstance(steps, bool) or not isinstance(steps, int) or not 1 <= steps <= MAX_STEPS:
            return f"the {op} record's steps should be a whole number from 1 to {MAX_STEPS:,}, not {_short(steps)}"
    return None


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _no_constants(name: str) -> Any:
    raise ValueError(f"{name} is not a number BTUF writes")


def frame_record(record: dict[str, Any]) -> bytes:
    """One checksummed line; refuses (ValueError) what could not be read back."""
    reason = check_record(record)
    if reason is not None:
        raise ValueError(f"not a journal record: {reason}")
    body = json.dumps(record, ensure_ascii=False, separators=(",", ":"), allow_nan=False).encode("utf-8")
    return b'{"crc32":"%08x","record":%s}\n' % (zlib.crc32(body), body)


def _decode(chunk: bytes, framed_before: bool) -> tuple[dict[str, Any] | None, bool, str]:
    """(record, framed, why-not) for one line without its newline."""
    framed = chunk.startswith(_FRAME_START)
    if framed:
        match = _FRAME.fullmatch(chunk)
        if match is None:
            return None, True, "the line is not a checksummed record"
        body = match[2]
        if zlib.crc32(body) != int(match[1], 16):
            return None, True, "its checksum does not match (the line was changed or damaged)"
    elif framed_before:
        return None, False, "it has no checksum, though the records before it have one"
    else:
        body = chunk  # written by a BTUF from before checksums
    try:
        record = json.loads(body, parse_constant=_no_constants)
    except RecursionError:
        return None, framed, "it is nested too deeply"
    except ValueError as exc:  # also UnicodeDecodeError and integers past Python's digit limit
        return None, framed, f"it is not valid JSON ({str(exc).split(':')[0]})"
    reason = check_record(record)
    if reason is not None:
        return None, framed, reason
    return record, framed, ""


@dataclass
class Scan:
    """What reading a journal's bytes found; `damaged` is only filled when reading leniently."""

    records: list[dict[str, Any]] = field(default_factory=list)
    lines: list[int] = field(default_factory=list)
    damaged: list[tuple[int, str]] = field(default_factory=list)
    end: int = 0  # bytes that hold whole records
    torn: int = 0  # bytes of a torn last record
    needs_newline: bool = False  # a complete last record that lost only its newline


def scan_journal(raw: bytes, *, lenient: bool, path: Path) -> Scan:
    """Read records; a damaged complete line raises (or, when `lenient`, is listed)."""
    scan = Scan()
    pos, number, framed_before = 0, 0, False
    while pos < len(raw):
        number += 1
        newline = raw.find(b"\n", pos)
        chunk = raw[pos:] if newline < 0 else raw[pos:newline]
        record, framed, reason = _decode(chunk, framed_before)
        if newline < 0:  # the last line, cut off before its newline
            if record is not None:
                scan.records.append(record)
                scan.lines.append(number)
                scan.end, scan.needs_newline = len(raw), True
            else:
                scan.torn = len(raw) - pos
            break
        pos = newline + 1
        if record is None:
            if not lenient:
                raise journal_damaged(path, number, reason)
            scan.damaged.append((number, reason))
            continue
        framed_before = framed_before or framed
        scan.records.append(record)
        scan.lines.append(number)
        scan.end = pos
    return scan


def journal_damaged(path: Path, line: int, reason: str) -> JournalDamaged:
    """The error for a damaged record at `line`, with the way out (used by `History.recover` too)."""
    reason = reason.rstrip(".")
    return JournalDamaged(
        f"The session journal {path} is damaged at line {line}: {reason}. Nothing was changed. "
        "Repairing it (btuf session repair) keeps every intact record and moves the damaged file aside.",
        path, line, reason,
    )
