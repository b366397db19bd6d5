"""Cleaning speech as it arrives, so the recogniser can decode while the person is still speaking.

Two things help PocketSphinx with the audio it gets:

* **spectral subtraction** of steady background noise: the noise spectrum is
  the average of the quietest 15% of 32 ms frames (the pauses), taken
  `Thresholds.over_subtraction` times from every frame's magnitude, never
  below `Thresholds.keep` of it (which keeps "musical noise" down);
* a faint **noise floor** under the speech where the audio has none (or no
  longer has one, once denoised): synthesised or gated recordings fall
  digitally silent between words, which an acoustic model trained on real
  rooms has never heard.

docs/tuning.md has what each did in measurement. Both need to know the room
and the voice. `SpeechCleaner` learns them from the first
`Thresholds.learn_seconds` of an utterance (a microphone utterance starts
with 240 ms of the room before the speech), then cleans the rest a hop at a
time with what it learned. So only the first second waits; the rest of the
utterance is decoded while it is spoken, and when it ends little is left to
do. The output depends only on the samples, never on how they were handed
in, so a file and a microphone stream of the same audio are heard alike.
"""

from __future__ import annotations

import zlib

import numpy as np

from .audio import RATE
from .thresholds import Thresholds

__all__ = ["SpeechCleaner", "clean"]

SIZE, HOP = 512, 128  # 32 ms frames, 8 ms apart
_WINDOW = np.hanning(SIZE)


class SpeechCleaner:
    """16 kHz int16 samples in, cleaned int16 samples out, in order, as soon as they are final.

    The room and the voice are learned from the first `learn_samples` (`Thresholds.learn_seconds`
    when None).
    """

    def __init__(self, learn_samples: int | None = None, thresholds: Thresholds = Thresholds()) -> None:
        self.thresholds = thresholds
        self.learn_samples = int(thresholds.learn_seconds * RATE) if learn_samples is None else learn_samples
        self._learned = False
        self._noise: np.ndarray | None = None  # None: this audio is not denoised
        self._floor: float | None = None  # None: this audio gets no noise floor
        self._rng: np.random.Generator | None = None
        self._input = np.zeros(0)  # the samples from _offset on, still needed for frames to come
        self._offset = 0
        self._next_frame = 0  # where the next 32 ms frame starts, counted from the utterance's start
        self._sums = np.zeros(0)  # overlap-add sums and window weights from _emitted on
        self._weights = np.zeros(0)
        self._emitted = 0

    def feed(self, samples: np.ndarray) -> np.ndarray:
        self._input = np.concatenate([self._input, samples.astype(float)])
        if not self._learned:
            if self._offset + len(self._input) < self.learn_samples:
                return np.zeros(0, dtype=np.int16)
            self._learn(self._input[: self.learn_samples])  # exactly these, however the audio came in
        return self._run(final=False)

    def finish(self) -> np.ndarray:
        if not self._learned:
            self._learn(self._input)
        return self._run(final=True)

    def _learn(self, x: np.ndarray) -> None:
        """The room's noise and the voice's level, from the start of the utterance."""
        self._learned = True
        self._rng = np.random.default_rng(zlib.crc32(x.astype("<i2").tobytes()))  # the same audio, the same floor
        if len(x) >= SIZE * 4:
            magnitude = np.abs(_spectra(x, range(0, len(x) - SIZE + 1, HOP)))
            level = np.sqrt((magnitude ** 2).sum(axis=1))
            quiet = level <= np.percentile(level, 15)
            noise = magnitude[quiet].mean(axis=0)
            # Digitally silent pauses, or no pauses to learn the noise from: leave the audio as it is.
            if noise.any() and level[quiet].mean() <= 0.5 * np.percentile(level, 90):
                self._noise = noise
        cleaned = x
        if self._noise is not None:  # the floor is measured on the audio as it will be cleaned
            trial = SpeechCleaner(thresholds=self.thresholds)
            trial._learned, trial._noise = True, self._noise
            cleaned = np.concatenate([trial.feed(x), trial.finish()]).astype(float)
        rms = float(np.sqrt(np.mean(cleaned ** 2))) if len(cleaned) else 0.0
        least, most = self.thresholds.floor_least, self.thresholds.floor_most
        if rms > 0.0 and _quietest(cleaned) <= rms * most:  # it has no floor of its own (any more)
            # As loud as the room was before cleaning, within bounds: a quiet room gets a quiet floor.
            self._floor = float(np.clip(_quietest(x), rms * least, rms * most))

    def _run(self, final: bool) -> np.ndarray:
        if self._noise is None:
            ready, self._input = self._input, np.zeros(0)
        else:
            ready = self._subtract(final)
        if self._floor is not None and len(ready):
            ready = ready + self._rng.normal(0.0, self._floor, len(ready))
        return np.clip(np.round(ready), -32768, 32767).astype(np.int16)

    def _cleaned(self, spectra: np.ndarray) -> np.ndarray:
        """Spectra with the noise taken away, never below their `keep` share."""
        magnitude, t = np.abs(spectra), self.thresholds
        return np.maximum(magnitude - t.over_subtraction * self._noise, t.keep * magnitude) * np.exp(1j * np.angle(spectra))

    def _subtract(self, final: bool) -> np.ndarray:
        """Every whole frame not yet cleaned, overlap-added; the samples no later frame will touch."""
        end = self._offset + len(self._input)
        starts = list(range(self._next_frame, end - SIZE + 1, HOP))
        if end - self._emitted > len(self._sums):
            grow = np.zeros(end - self._emitted - len(self._sums))
            self._sums, self._weights = np.concatenate([self._sums, grow]), np.concatenate([self._weights, grow])
        if starts:
            spectra = _spectra(self._input, [s - self._offset for s in starts])
            frames = np.fft.irfft(self._cleaned(spectra), n=SIZE, axis=1)
            for frame, start in zip(frames, starts):
                at = start - self._emitted
                self._sums[at:at + SIZE] += frame * _WINDOW
                self._weights[at:at + SIZE] += _WINDOW ** 2
            self._next_frame = starts[-1] + HOP
        done = end if final else self._next_frame
        count = done - self._emitted
        ready = self._sums[:count] / np.maximum(self._weights[:count], 1e-3)
        self._sums, self._weights, self._emitted = self._sums[count:], self._weights[count:], done
        drop = self._next_frame - self._offset
        self._input, self._offset = self._input[drop:], self._next_frame
        return ready


def _quietest(x: np.ndarray) -> float:
    """The level of the quietest tenth of 10 ms frames."""
    frames = x[: len(x) // 160 * 160].reshape(-1, 160)
    return float(np.percentile(np.sqrt(np.mean(frames ** 2, axis=1)), 10)) if len(frames) else 0.0


def _spectra(x: np.ndarray, starts) -> np.ndarray:
    return np.fft.rfft(np.stack([x[i:i + SIZE] * _WINDOW for i in starts]), axis=1)


def clean(samples: np.ndarray, learn_samples: int | None = None, thresholds: Thresholds = Thresholds()) -> np.ndarray:
    """A whole utterance, cleaned as `SpeechCleaner` cleans it streamed."""
    cleaner = SpeechCleaner(learn_samples, thresholds)
    return np.concatenate([cleaner.feed(samples), cleaner.finish()])
