"""A crash-safe session journal: one JSON line per accepted change.

Each record is written, flushed and fsynced before the change is acknowledged,
so after a crash (even kill -9) every acknowledged edit is on disk. A torn
last line — a change that was never acknowledged — is dropped on reopening.
Records carry the whole resulting tree, so replaying needs no registry and a
journal written by one version of the grammar reads back the same.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from .errors import BTUFError

__all__ = ["Journal"]


class Journal:
    """Append-only JSON-lines file. Use `Journal.open(path)` to also read it back."""

    def __init__(self, path: str | os.PathLike[str], records: list[dict[str, Any]] | None = None) -> None:
        self.path = Path(path)
        self.records: list[dict[str, Any]] = records or []
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._handle = open(self.path, "ab")

    @classmethod
    def open(cls, path: str | os.PathLike[str]) -> "Journal":
        """Open (or create) a journal; `records` holds what was acknowledged before."""
        path = Path(path)
        records: list[dict[str, Any]] = []
        if path.exists():
            good = 0
            with open(path, "rb") as handle:
                for line in handle:
                    try:
                        record = json.loads(line)
                    except ValueError:
                        break  # torn write: never acknowledged
                    if not isinstance(record, dict) or not line.endswith(b"\n"):
                        break
                    records.append(record)
                    good += len(line)
            if good != path.stat().st_size:
                with open(path, "r+b") as handle:
                    handle.truncate(good)
        return cls(path, records)

    def append(self, record: dict[str, Any]) -> None:
        """Write one record durably; returns only once it is on disk."""
        line = json.dumps(record, ensure_ascii=False, separators=(",", ":")).encode("utf-8") + b"\n"
        try:
            self._handle.write(line)
            self._handle.flush()
            os.fsync(self._handle.fileno())
        except OSError as exc:
            raise BTUFError(f"Could not write the session journal {self.path}: {exc.strerror}.") from None
        self.records.append(record)

    def close(self) -> None:
        self._handle.close()

    def __enter__(self) -> "Journal":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
