"""Reading WAV files at any rate and channel count; bad audio files are messages."""

from __future__ import annotations

import wave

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
    (b"", "is not a PCM WAV file"),
    (b"RIFF\x00\x00\x00\x00WAVEjunk", "is not a PCM WAV file"),
    (b"hello, I am text", "is not a PCM WAV file"),
])
def test_bad_files_are_messages(tmp_path, content, message):
    path = tmp_path / "bad.wav"
    path.write_bytes(content)
    with pytest.raises(AudioError, match=message):
        read_wav(path)


def test_missing_file(tmp_path):
    with pytest.raises(AudioError, match="There is no audio file"):
        read_wav(tmp_path / "nothing.wav")


def test_a_file_cut_short_inside_a_sample_is_a_message(tmp_path):
    whole = write(tmp_path / "whole.wav", np.stack([tone(16000)] * 2, axis=1), 16000)
    cut = tmp_path / "cut.wav"
    cut.write_bytes(whole.read_bytes()[:-3])  # the last stereo frame is not whole
    with pytest.raises(AudioError, match="cut short"):
        read_wav(cut)


def test_an_unreadable_path_is_a_message(tmp_path):
    folder = tmp_path / "folder.wav"
    folder.mkdir()
    with pytest.raises(AudioError):
        read_wav(folder)
