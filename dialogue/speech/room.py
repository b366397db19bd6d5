"""How loud the room is, heard as `btuf voice` listens, and when it is too loud for the recogniser.

`NoisyRoom` follows the room's noise floor from every microphone frame (the
quietest level, drifting up slowly and dropping at once, as the endpointer
follows it) and the level of speech (frames well above that floor). Their
ratio is the signal-to-noise ratio the engines benchmark measured accuracy
at (tests/benchmarks/bench_speech_engines.py). Below the engine's
`Thresholds.*_too_noisy_db` the room is too noisy for it, and `btuf voice`
says `TOO_NOISY` once and switches to push-to-talk. Two commands in a row
asked again, or an endpointer that cannot tell where speech ends, do the same.
"""

from __future__ import annotations

import math
from typing import Callable, Iterable

import numpy as np

from .thresholds import Thresholds

__all__ = ["NoisyRoom", "TOO_NOISY", "too_noisy_db", "hear_in_room"]

TOO_NOISY = "It's too noisy for me to hear you reliably — you can type instead, or press Enter to talk."


def too_noisy_db(recognizer: object, t: Thresholds = Thresholds()) -> float:
    """The signal-to-noise ratio (dB) below which `recognizer`'s engine is no longer reliable."""
    return t.whisper_too_noisy_db if type(recognizer).__name__ == "WhisperRecognizer" else t.pocketsphinx_too_noisy_db


class NoisyRoom:
    """The room's noise floor and speech level as frames come, and whether it is time for push-to-talk (once)."""

    def __init__(self, limit_db: float, thresholds: Thresholds = Thresholds()) -> None:
        self.limit_db = limit_db
        self.thresholds = thresholds
        self.floor: float | None = None
        self.speech = thresholds.usual_speech_level  # until speech is heard, a usual speaking level is assumed
        self.frames = 0
        self.asked_again = 0  # commands in a row that were asked again
        self.warned = False

    @property
    def snr_db(self) -> float:
        """Speech over the noise floor, in dB (infinite before any frame)."""
        if self.floor is None:
            return math.inf
        return 20 * math.log10(max(self.speech, 1.0) / max(self.floor, 1.0))

    def frame(self, frame: np.ndarray) -> bool:
        """One microphone frame; True when the room has just been found too noisy (only once)."""
        level = float(np.sqrt(np.mean(frame.astype(float) ** 2)))
        self.floor = level if self.floor is None else min(self.floor * 1.002 + 0.01, level)
        if level > self.thresholds.voiced_over_floor * self.floor and level > self.thresholds.voiced_margin:
            self.speech += 0.05 * (level - self.speech)  # speech's level, followed over its loud frames
        self.frames += 1
        return self.frames >= self.thresholds.room_settle_frames and self.snr_db < self.limit_db and self._warn()

    def heard(self, decision: str) -> bool:
        """A command's decision ("apply", "confirm", "repeat"); True when it makes two asked again in a row (once)."""
        self.asked_again = self.asked_again + 1 if decision == "repeat" else 0
        return self.asked_again >= self.thresholds.repeats_before_push_to_talk and self._warn()

    def cut_short(self) -> bool:
        """The endpointer found no end to speech (`Endpointer.too_noisy`): True the first time."""
        return self._warn()

    def _warn(self) -> bool:
        if self.warned:
            return False
        self.warned = True
        return True


def hear_in_room(frames: Iterable[np.ndarray], listener, key, room: NoisyRoom, on_heard: Callable[[object], None],
                 on_too_noisy: Callable[[], None], tree: Callable[[], object] = lambda: None) -> None:
    """Frames from a microphone through `listener` (whose cutter is the push-to-talk `key`), watching the room.

    Each `Heard` goes to `on_heard`. While utterances are found by themselves (`key` has an
    endpointer), a room too loud for the engine, two commands in a row asked again, or an
    endpointer that finds no end to speech switch `key` to push-to-talk and call `on_too_noisy`, once.
    """
    for frame in frames:
        heard = listener.feed(frame, tree())
        hands_free = key.endpointer is not None
        loud = hands_free and room.frame(frame)
        if heard is not None:
            on_heard(heard)
            cut_short = hands_free and key.endpointer.too_noisy
            loud = (hands_free and room.heard(heard.decision)) or (cut_short and room.cut_short()) or loud
        if loud:
            key.only_on_key()
            on_too_noisy()
