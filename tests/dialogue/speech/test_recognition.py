"""The PocketSphinx adapter: it starts on the grammar, and what it hears ends as a sentence of the grammar.

PocketSphinx's JSGF search can end a little outside the grammar (a stray "the"), so the words go
through `listening.decide`, which snaps them back or asks again. Accuracy is not asserted here:
that is what the speech benchmark measures.
"""

from __future__ import annotations

import numpy as np
import pytest

from dialogue.speech.audio import read_wav
from dialogue.language.grammar import normalise
from dialogue.speech.pocketsphinx_engine import PocketSphinxRecognizer
from dialogue.speech.thresholds import Thresholds
from dialogue.language.understanding import Understanding

from ...espeak import needs_espeak, speak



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
    from dialogue.speech.listening import listen

    wav = tmp_path / "said.wav"
    speak(said, wav, rate=150)
    heard = listen(recognizer, understanding, read_wav(wav))
    assert 0.0 <= heard.confidence <= 1.0
    assert heard.decision == "repeat" or understanding.grammar.parse(normalise(heard.text)) is not None


@needs_espeak
@pytest.mark.parametrize("said, intent", [("undo", "undo"), ("run it", "execute")])
def test_short_commands_are_heard(tmp_path, understanding, recognizer, said, intent):
    """Not an accuracy test (the benchmark is): two short commands this setup is known to hear."""
    from dialogue.speech.listening import listen

    wav = tmp_path / "said.wav"
    speak(said, wav, rate=150)
    assert listen(recognizer, understanding, read_wav(wav)).intents == [{"intent": intent}]


def test_silence_is_heard_as_nothing_or_a_sentence(understanding, recognizer):
    import numpy as np

    from dialogue.speech.audio import Audio

    heard = recognizer.recognise(Audio(np.zeros(16000, dtype=np.int16), 16000, 1))
    assert heard.text == "" or understanding.grammar.parse(normalise(heard.text)) is not None


def test_words_the_dictionary_lacks_are_reported_and_left_out():
    from btuf import SkillKind, SkillSpec
    from skills import load_registry

    registry = load_registry(plugins=False)
    registry.register(SkillSpec("Zorblax", SkillKind.ACTION, "zorblax the cube", ("zorblax the cube", "spin the cube")))
    recognizer = PocketSphinxRecognizer(Understanding(registry).grammar)
    assert recognizer.unknown_words == ["zorblax"]  # named, not silently dropped; "spin the cube" stays speakable


def test_a_fresh_recogniser_hears_its_first_commands(understanding):
    """The cepstral mean starts where speech at a usual level puts it, not at PocketSphinx's own start."""
    from pathlib import Path

    from dialogue.speech.endpoint import trim_to_speech

    for name, words in (("run_it", "run it"), ("remove_step_three", "remove step three")):
        audio = trim_to_speech(read_wav(Path(__file__).parent / "audio" / f"{name}.wav"))
        assert PocketSphinxRecognizer(understanding.grammar).recognise(audio).text == words


def test_an_utterance_heard_as_nothing_while_the_mean_moves_is_decoded_again(understanding):
    """From PocketSphinx's own start for the mean: the first pass hears nothing, the second, with the mean it learned, does.

    That is for a session's first utterances only; later the mean moves with the noise.
    """
    from pathlib import Path

    from dialogue.speech.endpoint import trim_to_speech

    for name, words in (("run_it", "run it"), ("remove_step_three", "remove step three")):
        audio = trim_to_speech(read_wav(Path(__file__).parent / "audio" / f"{name}.wav"))
        elsewhere = PocketSphinxRecognizer(understanding.grammar)
        elsewhere.decoder.set_cmn("40,3,-1")
        assert elsewhere.recognise(audio).text == words
        never_settling = Thresholds(cmn_settled=float("inf"))  # one pass only, as PocketSphinx alone does
        one_pass = PocketSphinxRecognizer(understanding.grammar, thresholds=never_settling)
        one_pass.decoder.set_cmn("40,3,-1")
        assert one_pass.recognise(audio).text == ""
        settled = PocketSphinxRecognizer(understanding.grammar)
        settled.utterances = Thresholds().settling_utterances  # past a session's start, one pass only
        settled.decoder.set_cmn("40,3,-1")
        assert settled.recognise(audio).text == ""


def test_a_stream_hears_what_the_whole_recording_gives_however_it_is_cut(understanding):
    """Decoding while the person speaks: the same samples in 30 ms frames or odd pieces give the same hypothesis."""
    from pathlib import Path

    from dialogue.speech.endpoint import trim_to_speech

    audio = trim_to_speech(read_wav(Path(__file__).parent / "audio" / "remove_step_three.wav"))
    heard = []
    for pieces in ([audio.samples], np.array_split(audio.samples, len(audio.samples) // 480), np.array_split(audio.samples, 7)):
        recognizer = PocketSphinxRecognizer(understanding.grammar)  # each from the same cepstral mean
        partials: list[str] = []
        stream = recognizer.stream(on_partial=partials.append)
        for piece in pieces:
            stream.feed(piece)
        heard.append(stream.finish())
        assert partials and partials[-1]  # words were heard before the utterance ended
    assert heard[0].text == "remove step three"
    assert heard[1] == heard[0] and heard[2] == heard[0]


@needs_espeak
def test_the_words_said_fit_the_sounds_better_than_other_words(tmp_path, understanding):
    """The phone loop's fit: how well words match the sounds heard with no grammar at all."""
    from dialogue.speech.endpoint import trim_to_speech

    recognizer = PocketSphinxRecognizer(understanding.grammar)
    wav = tmp_path / "command.wav"
    speak("put lift object before inspect object", wav, rate=150)
    heard = recognizer.recognise(trim_to_speech(read_wav(wav)))
    assert heard.text == "put lift object before inspect object"
    other = recognizer._fit("where did i put my glasses")  # the phone loop still holds this utterance
    assert 0.0 <= other < heard.fit <= 1.0
