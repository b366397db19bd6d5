"""The recogniser protocol: what every engine gives and takes, and the block feeder they share.

`Recognizer.stream()` decodes one utterance while it is spoken (`feed`
samples as they come, `finish` when it has ended); `Recognizer.recognise(audio)`
does the same for a whole recording. Either gives a `Hypothesis`: the words
heard, a confidence, and what the engine can say about how well the words fit
the sound. The engines are `pocketsphinx_engine` and `vosk_engine`;
`recognition.make_recognizer` picks one. Nothing here imports an engine.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Protocol

import numpy as np

from ..errors import SpeechError
from .audio import Audio

__all__ = ["Hypothesis", "Stream", "Recognizer", "RecognitionError", "OnPartial", "BlockFeeder", "WholeRecordings"]

OnPartial = Callable[[str], None]  # told the words heard so far, while an utterance is decoded


class RecognitionError(SpeechError):
    """A recogniser that cannot start or decode, said in words."""


@dataclass(frozen=True)
class Hypothesis:
    """The words an engine heard in one utterance, with what it can tell of how sure it is."""

    text: str
    confidence: float
    alternatives: tuple[str, ...] = field(default_factory=tuple)
    # How well the words heard match the sounds heard with no grammar at all (0 to 1), where the
    # recogniser can tell: speech that is not a command fits the grammar's words badly.
    fit: float | None = None
    # How much better the sounds are explained by free phones than by the words heard: the acoustic
    # log likelihood per second the phone loop gains (near 0 when the words are what was said).
    gap: float | None = None
    # Heard with a model adapted to the speaker (`dialogue.speech.adaptation`), whose scores are the
    # speaker's own, so `dialogue.speech.listening` also reads the gap.
    adapted: bool = False
    # Which engine heard it: their confidences are not on one scale, so each may have its own levels.
    engine: str = ""


class Stream(Protocol):
    """One utterance, decoded as it is spoken."""

    def feed(self, samples: np.ndarray) -> None: ...

    def finish(self) -> Hypothesis: ...


class Recognizer(Protocol):
    """An engine: streams for utterances as they are spoken, or a whole recording at once."""

    def stream(self, on_partial: OnPartial | None = None) -> Stream: ...

    def recognise(self, audio: Audio) -> Hypothesis: ...


class BlockFeeder:
    """Audio handed to a decoder in blocks of BLOCK samples, whatever size it came in, so what is
    heard never depends on how it was cut. A stream says what one block does (`_block`)."""

    BLOCK = 1600  # 100 ms

    _pending = b""

    def _push(self, data: bytes) -> None:
        self._pending += data
        step = self.BLOCK * 2
        while len(self._pending) >= step:
            block, self._pending = self._pending[:step], self._pending[step:]
            self._block(block)

    def _flush(self) -> None:
        if self._pending:
            block, self._pending = self._pending, b""
            self._block(block)

    def _block(self, block: bytes) -> None:
        raise NotImplementedError


class WholeRecordings:
    """`recognise(audio)` for a recogniser with streams: the whole recording fed as one piece."""

    def stream(self, on_partial: OnPartial | None = None) -> Stream:
        raise NotImplementedError

    def recognise(self, audio: Audio, on_partial: OnPartial | None = None) -> Hypothesis:
        """One whole utterance, decoded exactly as a stream of the same samples would be."""
        stream = self.stream(on_partial)
        stream.feed(audio.samples)
        return stream.finish()
