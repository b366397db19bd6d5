"""The PocketSphinx adapter: it starts on the grammar, and what it hears ends as a sentence of the grammar.

PocketSphinx's JSGF search can end a little outside the grammar (a stray "the"), so the words go
through `listening.decide`, which snaps them back or asks again. Accuracy is not asserted here:
that is what the speech benchmark measures.
"""

from __future__ import annotations

import shutil
import subprocess

import pytest

from dialogue.audio import read_wav
from dialogue.grammar import normalise
from dialogue.recognition import PocketSphinxRecognizer
from dialogue.understanding import Understanding

needs_espeak = pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng makes the test audio; it is not installed")


@pytest.fixture(scope="module")
def understanding(registry):
    return Understanding(registry)


@pytest.fixture(scope="module")
def recognizer(understanding):
    return PocketSphinxRecognizer(understanding.grammar)


def test_every_grammar_word_is_in_the_dictionary(recognizer):
    assert recognizer.unknown_words == []


@needs_espeak
@pytest.mark.parametrize("said", ["undo", "run it", "check if obstacle removed otherwise remove obstacle"])
def test_what_it_hears_ends_in_the_grammar(tmp_path, understanding, recognizer, said):
    from dialogue.listening import listen

    wav = tmp_path / "said.wav"
    subprocess.run(["espeak-ng", "-v", "en-us", "-s", "150", "-w", str(wav), said], check=True)
    heard = listen(recognizer, understanding, read_wav(wav))
    assert 0.0 <= heard.confidence <= 1.0
    assert heard.decision == "repeat" or understanding.grammar.parse(normalise(heard.text)) is not None


@needs_espeak
@pytest.mark.parametrize("said, intent", [("undo", "undo"), ("run it", "execute")])
def test_short_commands_are_heard(tmp_path, understanding, recognizer, said, intent):
    """Not an accuracy test (the benchmark is): two short commands this setup is known to hear."""
    from dialogue.listening import listen

    wav = tmp_path / "said.wav"
    subprocess.run(["espeak-ng", "-v", "en-us", "-s", "150", "-w", str(wav), said], check=True)
    assert listen(recognizer, understanding, read_wav(wav)).intents == [{"intent": intent}]


def test_silence_is_heard_as_nothing_or_a_sentence(understanding, recognizer):
    import numpy as np

    from dialogue.audio import Audio

    heard = recognizer.recognise(Audio(np.zeros(16000, dtype=np.int16), 16000, 1))
    assert heard.text == "" or understanding.grammar.parse(normalise(heard.text)) is not None


def test_words_the_dictionary_lacks_are_reported_and_left_out():
    from btuf import SkillKind, SkillSpec
    from skills import load_registry

    registry = load_registry(plugins=False)
    registry.register(SkillSpec("Zorblax", SkillKind.ACTION, "zorblax the cube", ("zorblax the cube", "spin the cube")))
    recognizer = PocketSphinxRecognizer(Understanding(registry).grammar)
    assert recognizer.unknown_words == ["zorblax"]  # named, not silently dropped; "spin the cube" stays speakable


def test_a_fresh_recogniser_hears_its_first_command(understanding):
    """The first utterance meets a cepstral mean made for another voice; it is decoded again once the mean has moved."""
    from pathlib import Path

    from dialogue.endpoint import trim_to_speech

    audio = trim_to_speech(read_wav(Path(__file__).parent / "audio" / "run_it.wav"))
    fresh = PocketSphinxRecognizer(understanding.grammar)
    assert fresh.recognise(audio).text == "run it"
    stale = PocketSphinxRecognizer(understanding.grammar)
    stale.CMN_SETTLED = float("inf")  # one pass only, as PocketSphinx alone does
    assert stale.recognise(audio).text != "run it"


@needs_espeak
def test_the_words_said_fit_the_sounds_better_than_other_words(tmp_path, understanding):
    """The phone loop's fit: how well words match the sounds heard with no grammar at all."""
    import subprocess

    from dialogue.endpoint import trim_to_speech

    recognizer = PocketSphinxRecognizer(understanding.grammar)
    wav = tmp_path / "command.wav"
    subprocess.run(["espeak-ng", "-v", "en-us", "-s", "150", "-w", str(wav), "put lift object before inspect object"], check=True)
    heard = recognizer.recognise(trim_to_speech(read_wav(wav)))
    assert heard.text == "put lift object before inspect object"
    other = recognizer._fit("where did i put my glasses")  # the phone loop still holds this utterance
    assert 0.0 <= other < heard.fit <= 1.0
