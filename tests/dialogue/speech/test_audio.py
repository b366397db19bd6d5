"""Reading WAV files at any rate and channel count; bad audio files are messages."""

from __future__ import annotations

import os
import struct
import time
import wave
from pathlib import Path

import numpy as np
import pytest

from dialogue.speech.audio import RATE, AudioError, read_wav


def write(path, samples: np.ndarray, rate: int, width: int = 2):
    channels = 1 if samples.ndim == 1 else samples.shape[1]
    with wave.open(str(path), "wb") as handle:
        handle.setnchannels(channels)
        handle.setsampwidth(width)
        handle.setframerate(rate)
        handle.writeframes(samples.astype({1: np.uint8, 2: "<i2", 4: "<i4"}[width]).tobytes())
    return path


def tone(rate: int, seconds: float = 0.5, hz: float = 440.0) -> np.ndarray:
    t = np.arange(int(rate * seconds)) / rate
    return (np.sin(2 * np.pi * hz * t) * 10000).astype(np.int16)


@pytest.mark.parametrize("rate", [8000, 16000, 22050, 44100, 48000])
def test_any_rate_becomes_16k_of_the_same_length(tmp_path, rate):
    audio = read_wav(write(tmp_path / "a.wav", tone(rate), rate))
    assert audio.source_rate == rate and audio.seconds == pytest.approx(0.5, abs=0.01)
    spectrum = np.abs(np.fft.rfft(audio.samples.astype(float)))
    assert np.fft.rfftfreq(len(audio.samples), 1 / RATE)[spectrum.argmax()] == pytest.approx(440, abs=5)


def test_stereo_is_mixed_down(tmp_path):
    left = tone(16000)
    audio = read_wav(write(tmp_path / "s.wav", np.stack([left, left], axis=1), 16000))
    assert audio.source_channels == 2 and np.array_equal(audio.samples, left)


def test_8_and_32_bit_samples(tmp_path):
    eight = (tone(16000) // 256 + 128).astype(np.uint8)
    assert abs(int(read_wav(write(tmp_path / "8.wav", eight, 16000, width=1)).samples.max()) - 9984) < 300
    wide = tone(16000).astype(np.int32) * 65536
    assert np.array_equal(read_wav(write(tmp_path / "32.wav", wide, 16000, width=4)).samples, tone(16000))


@pytest.mark.parametrize("content, message", [
    (b"", "is not a WAV file"),
    (b"RIFF\x00\x00\x00\x00WAVEjunk", "no data chunk"),
    (b"hello, I am text", "is not a WAV file"),
])
def test_bad_files_are_messages(tmp_path, content, message):
    path = tmp_path / "bad.wav"
    path.write_bytes(content)
    with pytest.raises(AudioError, match=message):
        read_wav(path)


def test_missing_file(tmp_path):
    with pytest.raises(AudioError, match="There is no audio file"):
        read_wav(tmp_path / "nothing.wav")


@pytest.mark.parametrize("cut", [1, 3, 1001])
def test_a_file_cut_off_mid_frame_is_read_to_its_last_whole_frame(tmp_path, cut):
    # Issue 15: WAVs truncated mid-sample or mid-frame crashed transcribe, replay and enrol.
    whole = write(tmp_path / "whole.wav", np.stack([tone(16000)] * 2, axis=1), 16000)
    short = tmp_path / "cut.wav"
    short.write_bytes(whole.read_bytes()[:-cut])
    audio = read_wav(short)
    assert len(audio.samples) == len(tone(16000)) - (cut + 3) // 4
    assert np.array_equal(audio.samples, tone(16000)[: len(audio.samples)])


def header(tag=1, channels=1, rate=16000, bits=16, data_size=None, frames=b"", extensible_tag=None):
    """A WAV header written by hand, so its fields can lie."""
    block = channels * bits // 8
    if extensible_tag is not None:
        fmt = struct.pack("<HHIIHH", 0xFFFE, channels, rate, (rate * block) & 0xFFFFFFFF, block & 0xFFFF, bits)
        fmt += struct.pack("<HHI", 22, bits, 0) + struct.pack("<H", extensible_tag) + bytes(14)
    else:
        fmt = struct.pack("<HHIIHH", tag, channels, rate, (rate * block) & 0xFFFFFFFF, block & 0xFFFF, bits)
    size = len(frames) if data_size is None else data_size
    body = b"WAVE" + b"fmt " + struct.pack("<I", len(fmt)) + fmt + b"data" + struct.pack("<I", size) + frames
    return b"RIFF" + struct.pack("<I", len(body)) + body


@pytest.mark.parametrize("fields, message", [
    ({"rate": 0xFFFFFFFF}, "rate is 4294967295 Hz"),
    ({"rate": 0}, "rate is 0 Hz"),
    ({"rate": 4000}, "8000 to 192000"),
    ({"channels": 0}, "0 channels"),
    ({"channels": 33}, "33 channels"),
    ({"bits": 12}, "12-bit PCM"),
    ({"tag": 0x55}, "compressed"),
])
def test_headers_are_checked_before_anything_is_allocated(tmp_path, fields, message):
    path = tmp_path / "lying.wav"
    path.write_bytes(header(data_size=0xFFFFFFF0, **fields))
    started = time.perf_counter()
    with pytest.raises(AudioError, match=message):
        read_wav(path)
    assert time.perf_counter() - started < 1


def test_a_header_that_claims_hours_is_refused_without_reading(tmp_path):
    path = tmp_path / "long.wav"
    path.write_bytes(header(rate=8000, frames=bytes(2 * 8000 * 121)))  # 121 s really there
    with pytest.raises(AudioError, match="longer than 120 seconds"):
        read_wav(path)
    claims = tmp_path / "claims.wav"  # claims 4 GB but holds a second: read as the second it holds
    claims.write_bytes(header(data_size=0xFFFFFFF0, frames=tone(16000, 1.0).tobytes()))
    assert read_wav(claims).seconds == pytest.approx(1.0, abs=0.01)


def test_float32_and_extensible_pcm_are_read(tmp_path):
    # Issue 15: float WAVs and WAVE_FORMAT_EXTENSIBLE were refused though "any rate and channel count" is promised.
    samples = tone(16000)
    floats = (samples.astype("<f4") / 32767).tobytes()
    (tmp_path / "f.wav").write_bytes(header(tag=3, bits=32, frames=floats))
    assert np.abs(read_wav(tmp_path / "f.wav").samples.astype(int) - samples).max() <= 1
    (tmp_path / "x.wav").write_bytes(header(bits=16, extensible_tag=1, frames=samples.tobytes()))
    assert np.array_equal(read_wav(tmp_path / "x.wav").samples, samples)
    (tmp_path / "xf.wav").write_bytes(header(bits=32, extensible_tag=3, frames=floats))
    assert np.abs(read_wav(tmp_path / "xf.wav").samples.astype(int) - samples).max() <= 1


def test_a_fifo_and_a_device_are_refused_at_once(tmp_path):
    fifo = tmp_path / "pipe.wav"
    os.mkfifo(fifo)
    for path in (fifo, Path("/dev/zero")):
        started = time.perf_counter()
        with pytest.raises(AudioError, match="not an audio file"):
            read_wav(path)
        assert time.perf_counter() - started < 1


def test_an_unreadable_path_is_a_message(tmp_path):
    folder = tmp_path / "folder.wav"
    folder.mkdir()
    with pytest.raises(AudioError):
        read_wav(folder)
