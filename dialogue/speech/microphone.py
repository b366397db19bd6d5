"""Utterances from a microphone, cut out by voice-activity endpointing or push-to-talk.

`Endpointer` and `PushToTalk` are the logic alone — frames in, finished
utterances out, and the part of an unfinished one that is sure to stay, so
it can be decoded while it is spoken (`dialogue.speech.listening.Listener`) — so
they are tested with synthesised audio and no device.
`Endpointer` finds speech by itself; `PushToTalk` is the fallback for rooms
too noisy for that: a key starts and ends each utterance. `Microphone`
feeds either from `sounddevice` at 16 kHz mono (recording at the device's
own rate when it cannot do 16 kHz) and says plainly when there is no input
device.
"""

from __future__ import annotations

import threading
from collections import deque
from typing import Iterator, Protocol

import numpy as np

from ..errors import SpeechError

from .audio import RATE, Audio, resample
from .endpoint import FRAME
from .thresholds import Thresholds

__all__ = ["Cutter", "Endpointer", "PushToTalk", "Microphone", "MicrophoneError"]


class MicrophoneError(SpeechError):
    """No microphone, or one that cannot be opened, said in words."""


class Cutter(Protocol):
    """Something that cuts utterances out of a stream of 30 ms frames.

    `certain` is the start of the utterance being cut, as far as it is sure
    to be part of it when it ends, so it can be decoded while it goes on.
    """

    def feed(self, frame: np.ndarray) -> Audio | None: ...

    @property
    def certain(self) -> list[np.ndarray]: ...


class Endpointer:
    """Cuts utterances out of a stream of 30 ms frames with WebRTC's VAD.

    How sure it must be that speech started or ended, and how long an utterance
    may run, are `thresholds` (`Thresholds.vad_aggressiveness` to `voiced_margin`).
    """

    def __init__(self, thresholds: Thresholds = Thresholds()) -> None:
        import webrtcvad

        self.thresholds = thresholds
        self.vad = webrtcvad.Vad(thresholds.vad_aggressiveness)
        # Of the silence that ends an utterance, some stays with it, as trimming a recording keeps it.
        self.dropped_frames = max(0, thresholds.end_silence_frames - thresholds.kept_silence_frames)
        self.longest = int(thresholds.longest_seconds * RATE / FRAME)
        self._lead: deque[np.ndarray] = deque(maxlen=thresholds.lead_frames)  # audio just before the speech started
        self._frames: list[np.ndarray] = []
        self._voiced_run = 0
        self._silent_run = 0
        self._floor: float | None = None  # the room's noise level, followed slowly
        self._cut_short = 0  # utterances in a row that ran into the length limit

    @property
    def too_noisy(self) -> bool:
        """True when the room never falls quiet enough to tell where speech ends: time for push-to-talk."""
        return self._cut_short >= self.thresholds.too_noisy_after

    @property
    def in_speech(self) -> bool:
        return bool(self._frames)

    @property
    def certain(self) -> list[np.ndarray]:
        return self._frames[: max(0, len(self._frames) - self.dropped_frames)]

    def feed(self, frame: np.ndarray) -> Audio | None:
        """One frame of FRAME samples; returns an utterance when one has just ended."""
        voiced = self._voiced(frame)
        if not self._frames:
            self._lead.append(frame)
            self._voiced_run = self._voiced_run + 1 if voiced else 0
            if self._voiced_run >= self.thresholds.start_frames:
                self._frames = list(self._lead)
                self._lead.clear()
                self._silent_run = 0
            return None
        self._frames.append(frame)
        self._silent_run = 0 if voiced else self._silent_run + 1
        if self._silent_run >= self.thresholds.end_silence_frames:
            self._cut_short = 0
            if self.dropped_frames:
                del self._frames[-self.dropped_frames:]
            return self._finish()
        if len(self._frames) >= self.longest:
            self._cut_short += 1
            return self._finish()
        return None

    def _voiced(self, frame: np.ndarray) -> bool:
        # WebRTC's VAD also fires on steady hiss, so a frame must be clearly above the room's
        # noise floor as well (the floor drifts up slowly and drops at once).
        level = float(np.sqrt(np.mean(frame.astype(float) ** 2)))
        self._floor = level if self._floor is None else min(self._floor * 1.002 + 0.01, level)
        above = self.thresholds.voiced_over_floor * self._floor + self.thresholds.voiced_margin
        return level > above and self.vad.is_speech(frame.astype("<i2").tobytes(), RATE)

    def flush(self) -> Audio | None:
        return self._finish() if self._frames else None

    def reset(self) -> None:
        self._frames, self._voiced_run, self._silent_run = [], 0, 0
        self._lead.clear()

    def _finish(self) -> Audio:
        samples = np.concatenate(self._frames)
        self.reset()
        return Audio(samples, RATE, 1)


class PushToTalk:
    """Utterances between two presses of a key: `toggle()` starts one, the next ends it.

    Between utterances the frames go to `endpointer` when there is one, so
    speech is still found by itself and the key is there for when the room
    is too noisy. The key is read on another thread than the audio, so the
    state is kept under a lock. An utterance that runs past
    `Thresholds.push_to_talk_seconds` ends there.
    """

    def __init__(self, endpointer: Endpointer | None = None, thresholds: Thresholds = Thresholds()) -> None:
        self.endpointer = endpointer
        self.longest = int(thresholds.push_to_talk_seconds * RATE / FRAME)
        self._lock = threading.Lock()
        self._talking = False
        self._ended = False
        self._frames: list[np.ndarray] = []

    @property
    def talking(self) -> bool:
        return self._talking

    @property
    def certain(self) -> list[np.ndarray]:
        with self._lock:
            if self._talking or self._ended:
                return list(self._frames)
        return self.endpointer.certain if self.endpointer is not None else []

    def only_on_key(self) -> None:
        """From now on utterances are only between key presses: the endpointer is no longer asked."""
        with self._lock:
            self.endpointer = None

    def toggle(self) -> bool:
        """Start or end an utterance; True when one has just started."""
        with self._lock:
            if self._talking:
                self._talking, self._ended = False, True
            else:
                self._talking, self._frames = True, []
                if self.endpointer is not None:
                    self.endpointer.reset()  # what it had half-heard is part of this utterance now
            return self._talking

    def feed(self, frame: np.ndarray) -> Audio | None:
        with self._lock:
            if not (self._talking or self._ended):
                return self.endpointer.feed(frame) if self.endpointer is not None else None
            if self._talking:
                self._frames.append(frame)
                if len(self._frames) >= self.longest:
                    self._talking, self._ended = False, True
            if not self._ended:
                return None
            self._ended = False
            frames, self._frames = self._frames, []
        return Audio(np.concatenate(frames), RATE, 1) if frames else None


class Microphone:
    """The default input device (or `device`), read as 30 ms frames of 16 kHz mono samples."""

    def __init__(self, device: int | str | None = None) -> None:
        try:
            import sounddevice
        except (ImportError, OSError) as exc:  # OSError: the PortAudio library itself is missing
            raise MicrophoneError(f"Listening needs the sounddevice package and PortAudio ({exc}; "
                                  "sudo apt-get install libportaudio2).") from None
        self.sd = sounddevice
        try:
            info = sounddevice.query_devices(device, kind="input")
        except Exception:
            raise MicrophoneError("There is no microphone here (no audio input device); "
                                  "recordings can go to 'btuf transcribe'.") from None
        self.device = device
        self.name = info["name"]
        self.rate = RATE
        try:
            sounddevice.check_input_settings(device=device, samplerate=RATE, channels=1, dtype="int16")
        except Exception:
            self.rate = int(info["default_samplerate"])  # record at the device's rate, resample to 16 kHz

    def frames(self) -> Iterator[np.ndarray]:
        """30 ms frames at 16 kHz, for as long as the caller keeps reading."""
        block = int(self.rate * FRAME / RATE)
        pending = np.zeros(0, dtype=np.int16)
        try:
            with self.sd.InputStream(device=self.device, samplerate=self.rate, channels=1, dtype="int16",
                                     blocksize=block) as stream:
                while True:
                    data, _overflowed = stream.read(block)
                    samples = data[:, 0]
                    if self.rate != RATE:
                        samples = resample(samples.astype(float), self.rate)
                    pending = np.concatenate([pending, samples])
                    while len(pending) >= FRAME:
                        yield pending[:FRAME]
                        pending = pending[FRAME:]
        except self.sd.PortAudioError as exc:
            raise MicrophoneError(f"The microphone '{self.name}' stopped working: {exc}") from None
