"""The noisy room: `btuf voice`'s listening loop on a simulated microphone (no device), switching to push-to-talk once."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dialogue.speech.endpoint import FRAME
from dialogue.speech.microphone import Endpointer, PushToTalk
from dialogue.speech.room import TOO_NOISY, NoisyRoom, hear_in_room, too_noisy_db
from dialogue.speech.thresholds import Thresholds


@dataclass(frozen=True)
class Said:
    heard: str
    decision: str


class ScriptedListener:
    """Stands in for `Listener`: gives the scripted `Said` at the frames numbered in `script`, else None."""

    def __init__(self, script: dict[int, Said]) -> None:
        self.script, self.count = script, 0

    def feed(self, frame, tree=None):
        self.count += 1
        return self.script.get(self.count)


def room_frames(seconds: float, level: float, seed: int = 0) -> list[np.ndarray]:
    samples = np.random.default_rng(seed).normal(0, level, int(16000 * seconds)).astype(np.int16)
    return [samples[i:i + FRAME] for i in range(0, len(samples) - FRAME + 1, FRAME)]


def run(frames, script, limit_db=7.0):
    key, told, heard = PushToTalk(Endpointer()), [], []
    hear_in_room(frames, ScriptedListener(script), key, NoisyRoom(limit_db), heard.append, lambda: told.append(TOO_NOISY))
    return key, told, heard


def test_a_quiet_room_stays_hands_free():
    key, told, heard = run(room_frames(4, 30), {50: Said("undo", "apply"), 90: Said("run it", "repeat")})
    assert told == [] and key.endpointer is not None and [h.heard for h in heard] == ["undo", "run it"]


def test_a_room_too_loud_for_the_engine_says_so_once_and_switches_to_push_to_talk():
    key, told, heard = run(room_frames(6, 1500), {})  # noise nearly as loud as usual speech: about 2.5 dB
    assert told == [TOO_NOISY] and key.endpointer is None


def test_two_commands_in_a_row_asked_again_switch_to_push_to_talk():
    script = {20: Said("remove", "repeat"), 40: Said("add", "apply"), 60: Said("mmm", "repeat"), 80: Said("hmm", "repeat"),
              100: Said("again", "repeat")}
    key, told, heard = run(room_frames(4, 30), script)
    assert told == [TOO_NOISY] and key.endpointer is None and len(heard) == 5  # typing and the key still work


def test_the_level_is_the_engines():
    class WhisperRecognizer:
        pass

    t = Thresholds()
    assert too_noisy_db(WhisperRecognizer(), t) == t.whisper_too_noisy_db
    assert too_noisy_db(object(), t) == t.pocketsphinx_too_noisy_db


def test_speech_raises_the_level_the_room_is_judged_against():
    room = NoisyRoom(7.0)
    for frame in room_frames(1, 200):
        room.frame(frame)
    before = room.snr_db
    for frame in room_frames(1, 8000, seed=1):
        room.frame(frame)
    assert room.snr_db > before
