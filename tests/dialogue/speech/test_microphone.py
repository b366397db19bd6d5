"""Endpointing utterances out of a stream (no device needed), and a missing microphone said plainly."""

from __future__ import annotations


import numpy as np
import pytest

from dialogue.speech.audio import RATE, read_wav
from dialogue.speech.endpoint import FRAME, trim_to_speech
from dialogue.speech.microphone import Endpointer, Microphone, MicrophoneError, PushToTalk
from dialogue.speech.thresholds import Thresholds

from ...espeak import needs_espeak, speak


def frames_of(samples: np.ndarray):
    for i in range(len(samples) // FRAME):
        yield samples[i * FRAME:(i + 1) * FRAME]


@needs_espeak
def test_two_commands_with_a_pause_are_two_utterances(tmp_path):
    said = []
    for text in ("add reach object", "run it"):
        wav = tmp_path / f"{len(said)}.wav"
        speak(text, wav)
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


@needs_espeak
def test_trim_keeps_the_speech(tmp_path):
    wav = tmp_path / "undo.wav"
    speak("undo", wav)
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


def tone(seconds: float, level: float = 8000) -> np.ndarray:
    t = np.arange(int(RATE * seconds)) / RATE
    return (level * np.sin(2 * np.pi * 220 * t) * (1 + 0.5 * np.sin(2 * np.pi * 3 * t))).astype(np.int16)


def test_push_to_talk_keeps_what_is_between_the_presses():
    key = PushToTalk()
    stream = list(frames_of(tone(2.0)))
    assert all(key.feed(f) is None for f in stream[:10])  # before the press: nothing is kept
    assert key.toggle() is True and key.talking
    assert all(key.feed(f) is None for f in stream[10:40])
    assert key.toggle() is False
    utterance = key.feed(stream[40])
    assert utterance is not None and len(utterance.samples) == 30 * FRAME
    assert key.feed(stream[41]) is None


def test_push_to_talk_ends_a_forgotten_utterance_at_the_limit():
    key = PushToTalk(thresholds=Thresholds(push_to_talk_seconds=0.3))
    key.toggle()
    heard = [u for u in (key.feed(f) for f in frames_of(tone(1.0))) if u is not None]
    assert len(heard) == 1 and abs(heard[0].seconds - 0.3) < 0.05 and not key.talking


def test_between_presses_the_endpointer_still_listens():
    """Speech is found by itself; a press takes over and the half-heard audio is not heard twice."""
    rng = np.random.default_rng(1)
    quiet = lambda seconds: rng.normal(0, 30, int(RATE * seconds)).astype(np.int16)  # noqa: E731
    key = PushToTalk(Endpointer())
    found = [u for u in (key.feed(f) for f in frames_of(np.concatenate([quiet(0.5), tone(1.0), quiet(1.0)]))) if u is not None]
    assert len(found) == 1
    half = list(frames_of(np.concatenate([quiet(0.5), tone(0.3)])))
    assert all(key.feed(f) is None for f in half)
    key.toggle()
    pressed = [key.feed(f) for f in frames_of(tone(0.6))]
    key.toggle()
    pressed.append(key.feed(np.zeros(FRAME, dtype=np.int16)))
    after = [u for u in (key.feed(f) for f in frames_of(quiet(1.0))) if u is not None]
    assert [u.seconds for u in pressed if u is not None] == [pytest.approx(0.6, abs=0.05)] and after == []


def test_a_room_that_never_falls_quiet_asks_for_push_to_talk(monkeypatch):
    """Talk all around (the VAD hears voice in every frame): only the length limit ends utterances."""
    endpointer = Endpointer(Thresholds(longest_seconds=1.0))
    room = {"talking": True}
    monkeypatch.setattr(endpointer, "_voiced", lambda frame: room["talking"])
    frames = list(frames_of(np.zeros(RATE * 4, dtype=np.int16)))
    cut = [u for u in (endpointer.feed(f) for f in frames) if u is not None]
    assert len(cut) >= 2 and endpointer.too_noisy
    while not endpointer.in_speech:
        endpointer.feed(frames[0])
    room["talking"] = False
    ended = [u for u in (endpointer.feed(f) for f in frames[:30]) if u is not None]
    assert ended and not endpointer.too_noisy  # an utterance that ended by itself: the room is fine again


@needs_espeak
def test_what_is_certain_grows_with_the_utterance_and_is_where_it_starts(tmp_path):
    """The endpointer keeps 240 ms of the silence that ended an utterance; what it was sure of is its start."""
    wav = tmp_path / "command.wav"
    speak("add reach object", wav)
    speech = trim_to_speech(read_wav(wav)).samples
    rng = np.random.default_rng(2)
    quiet = lambda seconds: rng.normal(0, 30, int(RATE * seconds)).astype(np.int16)  # noqa: E731
    endpointer = Endpointer()
    certain_lengths, utterance = [], None
    for frame in frames_of(np.concatenate([quiet(0.5), speech, quiet(1.0)])):
        utterance = endpointer.feed(frame) or utterance
        if utterance is None:
            certain_lengths.append(len(endpointer.certain))
            if endpointer.certain:
                last_certain = np.concatenate(endpointer.certain)
    assert utterance is not None and certain_lengths == sorted(certain_lengths) and max(certain_lengths) > 20
    assert np.array_equal(utterance.samples[:len(last_certain)], last_certain)
    assert len(speech) / RATE - 0.3 < utterance.seconds < len(speech) / RATE + 0.5  # not the 600 ms of silence
    assert endpointer.certain == []
