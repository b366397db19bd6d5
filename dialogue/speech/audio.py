"""Audio in: WAV files at any rate and channel count, as 16 kHz mono 16-bit samples.

Recognisers want 16 kHz mono. This reads PCM WAV (8, 16, 24 or 32 bit),
32-bit float and WAVE_FORMAT_EXTENSIBLE, at 8 to 192 kHz and 1 to 32
channels, checking the header before allocating anything; it mixes down to mono and resamples with linear
interpolation after a simple low-pass, which is plenty for speech. `espeak`
makes such a file from text with espeak-ng: a synthetic speaker for
enrolling, the spoken demo, the speech benchmark and test audio.
"""

from __future__ import annotations

import os
import shutil
import stat
import struct
import subprocess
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


MIN_RATE, MAX_RATE = 8000, 192000  # telephone speech to studio audio; anything else is a damaged header
MAX_CHANNELS = 32
_PCM, _FLOAT, _EXTENSIBLE = 0x0001, 0x0003, 0xFFFE
_HEADER_BYTES = 1 << 16  # chunks before the samples (fmt, LIST, ...) are small; more is not a WAV we read
_NONBLOCK = getattr(os, "O_NONBLOCK", 0)


@dataclass(frozen=True)
class _Format:
    tag: int  # _PCM or _FLOAT (an extensible file's sub-format)
    channels: int
    rate: int
    bits: int

    @property
    def frame_bytes(self) -> int:
        return self.channels * self.bits // 8


def read_wav(path: str | Path) -> Audio:
    """The WAV file at `path` as 16 kHz mono; AudioError, in words, for a file that cannot be used.

    Reads PCM (8, 16, 24, 32 bit), 32-bit float and WAVE_FORMAT_EXTENSIBLE of
    either. The header is checked before anything is allocated (rate 8 to 192
    kHz, 1 to 32 channels, at most MAX_SECONDS), and a file cut off in the
    middle of a frame is read up to its last whole frame.
    """
    path = Path(path)
    try:
        fd = os.open(path, os.O_RDONLY | _NONBLOCK)  # a FIFO must not block the reader
    except FileNotFoundError:
        raise AudioError(f"There is no audio file {path}.") from None
    except OSError as exc:
        raise AudioError(f"{path} cannot be read ({exc.strerror or exc}).") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise AudioError(f"{path} is not an audio file (it is a folder, a device or a pipe).")
        with os.fdopen(os.dup(fd), "rb") as handle:
            fmt, size = _read_header(handle, path, info.st_size)
            frames = size // fmt.frame_bytes
            if frames > MAX_SECONDS * fmt.rate:
                raise AudioError(f"{path} is longer than {MAX_SECONDS} seconds; a command is a few seconds.")
            raw = handle.read(frames * fmt.frame_bytes)
    except OSError as exc:
        raise AudioError(f"{path} cannot be read ({exc.strerror or exc}).") from None
    finally:
        os.close(fd)
    raw = raw[: len(raw) - len(raw) % fmt.frame_bytes]  # cut off mid-frame: keep the whole frames
    if not raw:
        raise AudioError(f"{path} holds no sound.")
    data = _to_float(raw, fmt, path).reshape(-1, fmt.channels).mean(axis=1)
    return Audio(resample(data, fmt.rate), fmt.rate, fmt.channels)


def _read_header(handle, path: Path, file_size: int) -> tuple[_Format, int]:
    """The format and the bytes of samples that are really there (the data chunk, cut to the file)."""
    riff = handle.read(12)
    if len(riff) < 12 or riff[:4] != b"RIFF" or riff[8:12] != b"WAVE":
        raise AudioError(f"{path} is not a WAV file.")
    fmt: _Format | None = None
    while handle.tell() < _HEADER_BYTES:
        head = handle.read(8)
        if len(head) < 8:
            break
        chunk, size = head[:4], struct.unpack("<I", head[4:])[0]
        if chunk == b"fmt ":
            if not 16 <= size <= 1024:
                raise AudioError(f"{path} has a damaged format header.")
            fmt = _parse_format(handle.read(size), path)
            handle.read(size & 1)
        elif chunk == b"data":
            if fmt is None:
                raise AudioError(f"{path} has its sound before its format header.")
            return fmt, max(0, min(size, file_size - handle.tell()))
        else:
            handle.seek(size + (size & 1), os.SEEK_CUR)
    raise AudioError(f"{path} has no sound in it (no data chunk).")


def _parse_format(body: bytes, path: Path) -> _Format:
    if len(body) < 16:
        raise AudioError(f"{path} has a damaged format header.")
    tag, channels, rate, _byte_rate, _align, bits = struct.unpack("<HHIIHH", body[:16])
    if tag == _EXTENSIBLE:
        if len(body) < 40:
            raise AudioError(f"{path} has a damaged extensible format header.")
        tag = struct.unpack("<H", body[24:26])[0]  # the sub-format GUID starts with the format code
    if tag not in (_PCM, _FLOAT):
        raise AudioError(f"{path} is compressed audio (format {tag:#06x}); save it as PCM or float WAV.")
    if not MIN_RATE <= rate <= MAX_RATE:
        raise AudioError(f"{path} says its rate is {rate} Hz; BTUF reads {MIN_RATE} to {MAX_RATE} Hz.")
    if not 1 <= channels <= MAX_CHANNELS:
        raise AudioError(f"{path} says it has {channels} channels; BTUF reads 1 to {MAX_CHANNELS}.")
    allowed = (32, 64) if tag == _FLOAT else (8, 16, 24, 32)
    if bits not in allowed:
        kind = "float" if tag == _FLOAT else "PCM"
        raise AudioError(f"{path} uses {bits}-bit {kind} samples, which I cannot read.")
    return _Format(tag, channels, rate, bits)


def espeak(text: str, wav: str | Path, voice: str = "en-us", rate: int | None = None) -> Audio:
    """`text` said into the WAV file `wav` by espeak-ng's `voice` at `rate` words a minute (its own 175 when None)."""
    if shutil.which("espeak-ng") is None:
        raise AudioError("espeak-ng is not installed (sudo apt-get install espeak-ng).")
    command = ["espeak-ng", "-v", voice, *(["-s", str(rate)] if rate else []), "-w", str(wav), text]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0 or not Path(wav).is_file():
        raise AudioError(f"espeak-ng could not speak with the voice '{voice}' ('espeak-ng --voices' lists them).")
    return read_wav(wav)


def _to_float(raw: bytes, fmt: _Format, path: Path) -> np.ndarray:
    """Samples on the 16-bit scale, whatever their format."""
    if fmt.tag == _FLOAT:
        data = np.frombuffer(raw, dtype="<f4" if fmt.bits == 32 else "<f8")
        # clipped before the cast to float32, which a huge 64-bit sample overflows (numpy warned the user)
        return (np.nan_to_num(np.clip(data, -1.0, 1.0), nan=0.0) * 32767).astype(np.float32)
    width = fmt.bits // 8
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
    raise AudioError(f"{path} uses {fmt.bits}-bit samples, which I cannot read.")


def resample(data: np.ndarray, rate: int) -> np.ndarray:
    """Samples at `rate` as 16 kHz int16."""
    if rate != RATE and len(data):
        if rate > RATE:  # a moving average against aliasing before dropping samples
            taps = max(1, round(rate / RATE))
            data = np.convolve(data, np.ones(taps) / taps, mode="same")
        count = max(1, round(len(data) * RATE / rate))
        data = np.interp(np.linspace(0, len(data) - 1, count), np.arange(len(data)), data)
    return np.clip(np.round(data), -32768, 32767).astype(np.int16)
