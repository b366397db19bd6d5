"""Audio in: WAV files at any rate and channel count, as 16 kHz mono 16-bit samples.

Recognisers want 16 kHz mono. This reads PCM WAV (8, 16, 24 or 32 bit; any
rate; any channels), mixes down to mono and resamples with linear
interpolation after a simple low-pass, which is plenty for speech. `espeak`
makes such a file from text with espeak-ng: a synthetic speaker for
enrolling, the spoken demo, the speech benchmark and test audio.
"""

from __future__ import annotations

import shutil
import subprocess
import wave
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import SpeechError

__all__ = ["AudioError", "Audio", "read_wav", "resample", "espeak", "RATE"]

RATE = 16000
MAX_SECONDS = 120  # a spoken command is a few seconds; longer files are refused, not read into memory


class AudioError(SpeechError):
    """An audio file that cannot be used, said in words."""


@dataclass(frozen=True)
class Audio:
    """One recording as a recogniser takes it, with the rate and channels it came in."""

    samples: np.ndarray  # int16, mono, 16 kHz
    source_rate: int
    source_channels: int

    @property
    def seconds(self) -> float:
        return len(self.samples) / RATE


def read_wav(path: str | Path) -> Audio:
    """The PCM WAV file at `path` as 16 kHz mono; AudioError, in words, for a file that cannot be used."""
    path = Path(path)
    if not path.is_file():
        raise AudioError(f"There is no audio file {path}.")
    try:
        with wave.open(str(path), "rb") as handle:
            channels, width, rate, frames = handle.getnchannels(), handle.getsampwidth(), handle.getframerate(), handle.getnframes()
            if rate <= 0 or channels <= 0:
                raise AudioError(f"{path} has no usable sample rate or channels.")
            if frames > MAX_SECONDS * rate:
                raise AudioError(f"{path} is longer than {MAX_SECONDS} seconds; a command is a few seconds.")
            raw = handle.readframes(frames)
    except (wave.Error, EOFError) as exc:
        raise AudioError(f"{path} is not a PCM WAV file ({exc}).") from None
    except OSError as exc:
        raise AudioError(f"{path} cannot be read ({exc.strerror or exc}).") from None
    if len(raw) % (width * channels):
        raise AudioError(f"{path} is cut short: its last frame of samples is not whole.")
    data = _to_float(raw, width, path).reshape(-1, channels).mean(axis=1)
    return Audio(resample(data, rate), rate, channels)


def espeak(text: str, wav: str | Path, voice: str = "en-us", rate: int | None = None) -> Audio:
    """`text` said into the WAV file `wav` by espeak-ng's `voice` at `rate` words a minute (its own 175 when None)."""
    if shutil.which("espeak-ng") is None:
        raise AudioError("espeak-ng is not installed (sudo apt-get install espeak-ng).")
    command = ["espeak-ng", "-v", voice, *(["-s", str(rate)] if rate else []), "-w", str(wav), text]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0 or not Path(wav).is_file():
        raise AudioError(f"espeak-ng could not speak with the voice '{voice}' ('espeak-ng --voices' lists them).")
    return read_wav(wav)


def _to_float(raw: bytes, width: int, path: Path) -> np.ndarray:
    if width == 1:
        return (np.frombuffer(raw, dtype=np.uint8).astype(np.float32) - 128) * 256
    if width == 2:
        return np.frombuffer(raw, dtype="<i2").astype(np.float32)
    if width == 3:
        bytes3 = np.frombuffer(raw, dtype=np.uint8).reshape(-1, 3).astype(np.int32)
        value = bytes3[:, 0] | (bytes3[:, 1] << 8) | (bytes3[:, 2] << 16)
        value = np.where(value & 0x800000, value - 0x1000000, value)
        return value.astype(np.float32) / 256
    if width == 4:
        return np.frombuffer(raw, dtype="<i4").astype(np.float32) / 65536
    raise AudioError(f"{path} uses {width * 8}-bit samples, which I cannot read.")


def resample(data: np.ndarray, rate: int) -> np.ndarray:
    """Samples at `rate` as 16 kHz int16."""
    if rate != RATE and len(data):
        if rate > RATE:  # a moving average against aliasing before dropping samples
            taps = max(1, round(rate / RATE))
            data = np.convolve(data, np.ones(taps) / taps, mode="same")
        count = max(1, round(len(data) * RATE / rate))
        data = np.interp(np.linspace(0, len(data) - 1, count), np.arange(len(data)), data)
    return np.clip(np.round(data), -32768, 32767).astype(np.int16)
