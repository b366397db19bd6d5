"""`btuf enrol` and `--speaker` as a user runs them."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from dialogue.speech.adaptation import enrolment_sentences, missing_tools
from dialogue.speech.audio import RATE, read_wav
from dialogue.speech.listening import ADAPTED_APPLY_GAP

from ..espeak import needs_espeak, speak
from .test_check import btuf

AUDIO = Path(__file__).resolve().parents[1] / "dialogue" / "speech" / "audio"
TRANSCRIPTS = Path(__file__).resolve().parents[1] / "transcripts"
can_enrol = pytest.mark.skipif(shutil.which("espeak-ng") is None or bool(missing_tools()),
                               reason="enrolling needs espeak-ng (for the voice) and sphinxtrain's tools")


@pytest.fixture(autouse=True)
def data_folder(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "data"))
    return tmp_path / "data"


def test_enrol_lists_the_sentences_and_asks_for_a_name():
    listed = btuf("enrol", "--sentences")
    assert listed.returncode == 0 and listed.stdout.startswith(" 1. please open the window")
    nameless = btuf("enrol")
    assert nameless.returncode == 1 and "Give the speaker a name" in nameless.stderr


def test_enrol_refuses_too_few_recordings_and_writes_nothing(data_folder):
    result = btuf("enrol", "mum", AUDIO / "run_it.wav", AUDIO / "remove_step_three.wav")
    assert result.returncode == 1
    assert "at least 10" in result.stderr and "Traceback" not in result.stderr
    assert not data_folder.exists()


def test_an_unknown_speaker_is_said_plainly():
    result = btuf("transcribe", AUDIO / "run_it.wav", "--speaker", "dad", "--json")
    assert result.returncode == 1
    assert "There is no speaker called 'dad'" in result.stderr and "btuf enrol dad" in result.stderr
    vosk = btuf("transcribe", AUDIO / "run_it.wav", "--asr", "vosk", "--speaker", "dad", "--json")
    assert vosk.returncode == 1 and "Vosk cannot use them" in vosk.stderr


@pytest.mark.parametrize("command", [["voice", "--quiet"], ["replay", TRANSCRIPTS / "phase1.txt", "--json"]])
def test_an_unknown_speaker_is_said_before_anything_starts(command, tmp_path):
    # voice builds its recogniser only once a microphone opens, replay at the first audio line
    result = btuf(*command, "--speaker", "dad", "--store", tmp_path / "trees")
    assert result.returncode == 1 and "There is no speaker called 'dad'" in result.stderr
    assert "Traceback" not in result.stderr and result.stdout == ""


@can_enrol
def test_enrol_then_hear_with_the_speaker(data_folder):
    enrolled = btuf("enrol", "Mum", "--espeak", "en-us+f3")
    assert enrolled.returncode == 0, enrolled.stderr
    assert "Speaker 'Mum' enrolled from 20 sentences" in enrolled.stdout
    assert (data_folder / "btuf" / "speakers" / "mum" / "speaker.json").is_file()
    heard = btuf("transcribe", AUDIO / "run_it.wav", "--speaker", "mum", "--json")
    assert heard.returncode == 0, heard.stderr
    line = json.loads(heard.stdout)
    assert line["intents"] == [{"intent": "execute"}] and line["decision"] == "apply"
    assert 0.0 <= line["gap"] <= ADAPTED_APPLY_GAP  # its words fit the sound closely


class RoomMicrophone:
    """A microphone in a quiet room where someone reads `spoken` one after another, pausing between them."""

    name = "test room"

    def __init__(self, spoken):
        self.spoken = spoken

    def frames(self):
        from dialogue.speech.endpoint import FRAME

        pause = np.zeros(RATE, np.int16)
        stream = np.concatenate([part for audio in self.spoken for part in (pause, audio.samples)] + [pause])
        for start in range(0, len(stream) - FRAME + 1, FRAME):
            yield stream[start:start + FRAME]


@needs_espeak
def test_enrolling_from_the_microphone_takes_one_utterance_per_sentence(tmp_path, monkeypatch, capsys):
    import dialogue.speech.microphone
    from btuf_cli.enrol import _from_microphone

    sentences = enrolment_sentences()[:4]
    spoken = []
    for i, sentence in enumerate(sentences):
        wav = tmp_path / f"{i}.wav"
        speak(sentence, wav, "en-gb")
        spoken.append(read_wav(wav))
    monkeypatch.setattr(dialogue.speech.microphone, "Microphone", lambda: RoomMicrophone(spoken))
    recordings = _from_microphone(sentences)
    assert [text for _, text in recordings] == sentences
    for (audio, _), said in zip(recordings, spoken):  # each is its sentence, with a little silence kept around it
        assert said.seconds - 0.1 < audio.seconds < said.seconds + 0.8
    shown = capsys.readouterr().out
    assert "1/4: please open the window" in shown and shown.count("(heard ") == 4


def test_a_microphone_that_stops_is_said(monkeypatch):
    import dialogue.speech.microphone
    from btuf import BTUFError
    from btuf_cli.enrol import _from_microphone

    monkeypatch.setattr(dialogue.speech.microphone, "Microphone", lambda: RoomMicrophone([]))
    with pytest.raises(BTUFError, match="stopped before sentence 1"):
        _from_microphone(enrolment_sentences())
