"""Endpointing utterances out of a stream (no device needed), and a missing microphone said plainly."""

from __future__ import annotations

import shutil
import subprocess

import numpy as np
import pytest

from dialogue.audio import RATE, read_wav
from dialogue.endpoint import FRAME, trim_to_speech
from dialogue.microphone import Endpointer, Microphone, MicrophoneError


def frames_of(samples: np.ndarray):
    for i in range(len(samples) // FRAME):
        yield samples[i * FRAME:(i + 1) * FRAME]


@pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng makes the test audio")
def test_two_commands_with_a_pause_are_two_utterances(tmp_path):
    said = []
    for text in ("add reach object", "run it"):
        wav = tmp_path / f"{len(said)}.wav"
        subprocess.run(["espeak-ng", "-v", "en-us", "-w", str(wav), text], check=True)
        said.append(read_wav(wav).samples)
    rng = np.random.default_rng(0)
    quiet = lambda seconds: rng.normal(0, 30, int(RATE * seconds)).astype(np.int16)  # noqa: E731
    stream = np.concatenate([quiet(0.5), said[0], quiet(1.0), said[1], quiet(1.0)])
    endpointer = Endpointer()
    utterances = [u for u in (endpointer.feed(f) for f in frames_of(stream)) if u is not None]
    assert len(utterances) == 2
    for utterance, original in zip(utterances, said):
        assert len(original) / RATE - 0.1 < utterance.seconds < len(original) / RATE + 1.0


def test_silence_and_clicks_are_no_utterance():
    stream = np.zeros(RATE * 2, dtype=np.int16)
    stream[RATE] = 30000  # a click
    endpointer = Endpointer()
    assert all(endpointer.feed(f) is None for f in frames_of(stream)) and endpointer.flush() is None


def test_trim_keeps_the_speech(tmp_path):
    if shutil.which("espeak-ng") is None:
        pytest.skip("espeak-ng makes the test audio")
    wav = tmp_path / "undo.wav"
    subprocess.run(["espeak-ng", "-v", "en-us", "-w", str(wav), "undo"], check=True)
    audio = read_wav(wav)
    padded = type(audio)(np.concatenate([np.zeros(RATE, dtype=np.int16), audio.samples, np.zeros(RATE, dtype=np.int16)]), RATE, 1)
    trimmed = trim_to_speech(padded)
    assert audio.seconds - 0.2 < trimmed.seconds < audio.seconds + 0.6


def test_no_input_device_is_a_message(monkeypatch):
    try:
        import sounddevice
    except OSError:  # no PortAudio on this machine: that is the message then
        with pytest.raises(MicrophoneError, match="Listening needs the sounddevice package and PortAudio"):
            Microphone()
        return

    def none(*args, **kwargs):
        raise ValueError("No input device matching")

    monkeypatch.setattr(sounddevice, "query_devices", none)
    with pytest.raises(MicrophoneError, match="There is no microphone here"):
        Microphone()
