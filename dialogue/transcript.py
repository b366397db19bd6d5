"""Transcripts (DESIGN.md §6) and replaying them through the dialogue manager.

A transcript is UTF-8 text, one operator input per line. Blank lines and
lines starting with ``#`` are ignored; ``@path/to/file.wav`` feeds audio
(relative to the transcript); lines starting with ``<`` are expected
replies to the input before them, checked only with ``--check`` (a
substring, or ``/regex/``).

Replaying feeds the inputs to the manager exactly as `btuf chat` would. A
"stop" right after "execute" arrives while the run is going, as it would
from a person: the manager asks between ticks whether the next input is a
stop (`InputFeed.stop_requested`), so the run halts within one tick.
"""

from __future__ import annotations

import os
import re
import stat
import threading
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from btuf import BTUFError

from .errors import DialogueError

from .manager import DialogueManager, Turn

__all__ = ["TranscriptLine", "read_transcript", "InputFeed", "Replay", "replay", "means_stop"]


class TranscriptError(DialogueError):
    """A transcript that cannot be read or replayed."""


@dataclass(frozen=True)
class TranscriptLine:
    number: int
    kind: str  # "say", "audio" or "expect"
    text: str


MAX_TRANSCRIPT_BYTES = 10 * 1024 * 1024  # a day of teaching is a few kilobytes; /dev/zero is endless


def _read_regular(path: Path) -> bytes:
    """The bytes of a regular file of at most MAX_TRANSCRIPT_BYTES; a FIFO or device is refused at once."""
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))  # opening a FIFO must not wait for a writer
    except OSError as exc:
        raise TranscriptError(f"Cannot read the transcript {path}: {exc.strerror or exc}.") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise TranscriptError(f"The transcript {path} is not a regular file (a folder, device or pipe); "
                                  "give a text file.")
        if info.st_size > MAX_TRANSCRIPT_BYTES:
            raise TranscriptError(f"The transcript {path} is {info.st_size:,} bytes; a transcript is at most "
                                  f"{MAX_TRANSCRIPT_BYTES:,}.")
        chunks, total = [], 0
        while chunk := os.read(fd, 1 << 20):
            total += len(chunk)
            if total > MAX_TRANSCRIPT_BYTES:  # it grew while being read
                raise TranscriptError(f"The transcript {path} is more than {MAX_TRANSCRIPT_BYTES:,} bytes.")
            chunks.append(chunk)
        return b"".join(chunks)
    except OSError as exc:
        raise TranscriptError(f"Cannot read the transcript {path}: {exc.strerror or exc}.") from None
    finally:
        os.close(fd)


def read_transcript(path: str | Path) -> list[TranscriptLine]:
    """The lines of a transcript file (a regular UTF-8 file of at most 10 MB)."""
    path = Path(path)
    raw = _read_regular(path)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise TranscriptError(f"{path} is not UTF-8 text.") from None
    lines = []
    for number, line in enumerate(text.splitlines(), start=1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        if line.startswith("<"):
            lines.append(TranscriptLine(number, "expect", line[1:].strip()))
        elif line.startswith("@"):
            lines.append(TranscriptLine(number, "audio", str((path.parent / line[1:].strip()).resolve())))
        else:
            lines.append(TranscriptLine(number, "say", line))
    return lines


def expectation_met(expected: str, reply: str) -> bool:
    if len(expected) >= 2 and expected.startswith("/") and expected.endswith("/"):
        return re.search(expected[1:-1], reply) is not None
    return expected.lower() in reply.lower()


class InputFeed:
    """Operator inputs waiting to be handled; a stop can jump in while a run goes."""

    def __init__(self, is_stop: Callable[[str], bool]) -> None:
        self._lines: deque[Any] = deque()
        self._lock = threading.Condition()
        self._is_stop = is_stop
        self._judged: tuple[Any, bool] | None = None  # the head input and whether it is a stop
        self.stops: list[Any] = []  # inputs taken as a stop during a run, for the caller to log

    def put(self, item: Any) -> None:
        with self._lock:
            self._lines.append(item)
            self._lock.notify()

    def get(self, timeout: float | None = None) -> Any:
        with self._lock:
            if not self._lines:
                self._lock.wait(timeout)
            return self._lines.popleft() if self._lines else None

    def stop_requested(self) -> bool:
        """If the next input is a stop, take it: the run in progress should halt."""
        with self._lock:
            if not self._lines:
                return False
            head = self._lines[0]
            # Asked every tick of a run: parse the waiting input once, not once per tick.
            if self._judged is None or self._judged[0] is not head:
                self._judged = (head, self._is_stop(_text_of(head)))
            if self._judged[1]:
                self.stops.append(self._lines.popleft())
                self._judged = None
                return True
        return False


def _text_of(item: Any) -> str:
    return str(getattr(item, "text", item))  # a typed line, a transcript line, or something heard


@dataclass
class Replay:
    turns: list[tuple[TranscriptLine, Turn]] = field(default_factory=list)
    failures: list[dict[str, Any]] = field(default_factory=list)
    checked: int = 0


def replay(manager: DialogueManager, lines: list[TranscriptLine], *,
           on_input: Callable[[TranscriptLine], None] | None = None,
           on_turn: Callable[[TranscriptLine, Turn], None] | None = None,
           listen: Callable[[str], Any] | None = None) -> Replay:
    """Feed every input to `manager`; check expectations against the replies they got.

    `listen(path)` turns an audio line's file into a `listening.Heard`.
    """
    for line in lines:
        if line.kind == "audio" and listen is None:
            raise TranscriptError(f"line {line.number}: audio input ('@{Path(line.text).name}') needs a recogniser.")
    feed = InputFeed(lambda text: means_stop(manager, text))
    for line in lines:
        if line.kind != "expect":
            feed.put(line)
    manager.should_stop = feed.stop_requested
    result = Replay()
    expectations: dict[int, list[TranscriptLine]] = {}
    current = None
    for line in lines:
        if line.kind == "expect":
            if current is None:
                raise TranscriptError(f"line {line.number}: an expected reply before any input.")
            expectations.setdefault(current.number, []).append(line)
        else:
            current = line
    while (line := feed.get(timeout=0)) is not None:
        if on_input is not None:
            on_input(line)
        turn = _hear(manager, listen, line) if line.kind == "audio" else manager.handle(line.text)
        result.turns.append((line, turn))
        if on_turn is not None:
            on_turn(line, turn)
        while feed.stops:  # stops that came in during that run
            stop_line = feed.stops.pop(0)
            stop_turn = manager.stop_during_run(stop_line.text)
            result.turns.append((stop_line, stop_turn))
            if on_input is not None:
                on_input(stop_line)
            if on_turn is not None:
                on_turn(stop_line, stop_turn)
    for line, turn in result.turns:
        for expected in expectations.get(line.number, []):
            result.checked += 1
            if not expectation_met(expected.text, turn.reply):
                result.failures.append({"line": expected.number, "input": line.text, "expected": expected.text,
                                        "reply": turn.reply})
    return result


def _hear(manager: DialogueManager, listen: Callable[[str], Any], line: TranscriptLine) -> Turn:
    """An audio line: what was heard, acted on; an unreadable file is one failed turn, and the replay goes on."""
    try:
        heard = listen(line.text)
    except BTUFError as error:
        manager.turns += 1
        return Turn(f"@{Path(line.text).name}", [error.message])
    return manager.handle_heard(heard)


def means_stop(manager: DialogueManager, text: str) -> bool:
    """The input stops a run: any wording with a stop word ("halt", "hold on, stop the arm"), never refused."""
    read = manager.reader.read(text, manager.tree, manager.situation(running=True))
    intents = read.intents if read.understood else read.pending
    return bool(intents) and intents[0].name == "stop"
