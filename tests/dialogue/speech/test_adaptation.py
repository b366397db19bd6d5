"""Speaker adaptation: enrolment sentences in, a whole adapted model out, or a clear refusal that changes nothing.

The gain itself is measured by tests/benchmarks/bench_speech.py --enrol; here one voice is enrolled and
must hear a few commands in noise better than the bundled model does.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from dialogue.speech.adaptation import MIN_RECORDINGS, AdaptationError, _read_sendump, _talked_over, _write_s3_3d, adapt, missing_tools
from dialogue.speech.audio import RATE, Audio, read_wav
from dialogue.speech.listening import listen
from dialogue.speech.models import bundled_models, in_dictionary
from dialogue.speech.pocketsphinx_engine import PocketSphinxRecognizer
from dialogue.speech.profiles import ProfileError, enrolment_sentences, profile_model, profile_names
from dialogue.speech.recogniser import RecognitionError
from dialogue.language.understanding import Understanding

from ...espeak import needs_espeak, speak

needs_tools = pytest.mark.skipif(bool(missing_tools()), reason=f"enrolment needs {', '.join(missing_tools())} (Debian)")
VOICE = "en-us+f3"  # the bundled model's weakest voice among the benchmark's


def spoken(text: str, folder: Path, rate: int = 160, voice: str = VOICE) -> Audio:
    wav = folder / f"{abs(hash((text, rate, voice)))}.wav"
    speak(text, wav, voice, rate)
    return read_wav(wav)


@pytest.fixture(scope="module")
def understanding(registry):
    return Understanding(registry)


@pytest.fixture(scope="module")
def profile(tmp_path_factory):
    if shutil.which("espeak-ng") is None or missing_tools():
        pytest.skip("enrolment needs espeak-ng and sphinxtrain's tools")
    folder = tmp_path_factory.mktemp("enrol")
    recordings = [(spoken(sentence, folder), sentence) for sentence in enrolment_sentences()]
    out = folder / "speakers" / "mum"
    return out, adapt(recordings, out)


def test_the_sentences_can_be_said_and_none_is_a_command(understanding):
    sentences = enrolment_sentences()
    assert len(sentences) >= MIN_RECORDINGS
    assert [w for s in sentences for w in s.split() if not in_dictionary(w)] == []
    # None is a sentence the recogniser listens for ("open the window ..." would be typed as a tree's name).
    assert set(sentences).isdisjoint(understanding.sentences)


def test_packed_mixture_weights_are_read_as_probabilities(tmp_path):
    weights = _read_sendump(bundled_models() / "en-us" / "sendump")
    assert weights.shape == (5126, 3, 128)  # senones, feature streams, Gaussians of the PTM model
    assert np.all(weights > 0)
    np.testing.assert_allclose(weights.sum(axis=2), 1.0, rtol=1e-5)
    _write_s3_3d(tmp_path / "mixw", weights[:2])
    data = (tmp_path / "mixw").read_bytes()
    header_end = data.index(b"endhdr\n") + len(b"endhdr\n")
    assert header_end % 4 == 0  # the numbers start aligned, as sphinxtrain writes them
    sizes = np.frombuffer(data, "<i4", 5, header_end)
    assert sizes[0] == 0x11223344 and list(sizes[1:]) == [2, 3, 128, 768]
    np.testing.assert_array_equal(np.frombuffer(data, "<f4", offset=header_end + 20).reshape(2, 3, 128), weights[:2])


def test_each_sentence_is_also_learned_talked_over():
    rng = np.random.default_rng(0)
    tone = np.sin(np.arange(2 * RATE) * 2 * np.pi * 220 / RATE)
    voices = [(3000 * tone * rng.uniform(0.5, 1.5) + rng.normal(0, 30, 2 * RATE)).astype(np.int16) for _ in range(12)]
    over = _talked_over(voices)
    assert len(over) == len(voices)
    assert not any(np.array_equal(a[:len(b)], b) for a, b in zip(over, voices))  # something was said over each
    assert all(np.array_equal(a, b) for a, b in zip(over, _talked_over(voices)))  # the same recordings, the same model


def test_too_few_sentences_are_refused(tmp_path):
    silence = Audio(np.zeros(RATE, np.int16), RATE, 1)
    with pytest.raises(AdaptationError, match=f"at least {MIN_RECORDINGS} sentences"):
        adapt([(silence, "hello")] * (MIN_RECORDINGS - 1), tmp_path / "mum")
    assert not (tmp_path / "mum").exists()


@needs_espeak
def test_a_recording_with_no_speech_or_of_another_sentence_is_refused(tmp_path):
    sentences = enrolment_sentences()[:MIN_RECORDINGS]
    recordings = [(spoken(s, tmp_path), s) for s in sentences]
    silent = recordings[:3] + [(Audio(np.zeros(2 * RATE, np.int16), RATE, 1), sentences[3])] + recordings[4:]
    with pytest.raises(AdaptationError, match="Recording 4 .* has no speech"):
        adapt(silent, tmp_path / "mum")
    long_one = "the quick brown fox jumps over the lazy dog " * 6
    swapped = [(spoken(long_one, tmp_path), sentences[0])] + recordings[1:]
    with pytest.raises(AdaptationError, match="Recording 1 is .* long, which does not fit"):
        adapt(swapped, tmp_path / "mum")
    assert not (tmp_path / "mum").exists()


@needs_tools
def test_a_profile_is_a_whole_model_with_what_was_measured(profile):
    out, report = profile
    assert {p.name for p in out.iterdir()} >= {"means", "variances", "mixture_weights", "mdef", "speaker.json"}
    assert json.loads((out / "speaker.json").read_text()) == report
    assert report["sentences"] == len(enrolment_sentences())
    assert report["talked_over"] == report["sentences"]  # each also learned with the speaker's other sentences over it
    assert report["frames"] > 2 * 100 * report["speech_seconds"] * 0.9  # nearly every 10 ms frame of both was aligned
    bundled = np.fromfile(bundled_models() / "en-us" / "means", np.uint8)
    assert not np.array_equal(np.fromfile(out / "means", np.uint8), bundled)  # the model did move
    assert not list(out.parent.glob(".mum-*"))  # no half-written folder left beside it


@needs_tools
def test_a_failed_enrolment_leaves_the_old_profile(profile, tmp_path):
    out, _ = profile
    before = (out / "means").read_bytes()
    silence = Audio(np.zeros(RATE, np.int16), RATE, 1)
    with pytest.raises(AdaptationError):
        adapt([(silence, s) for s in enrolment_sentences()], out)
    assert (out / "means").read_bytes() == before


@needs_tools
def test_the_adapted_model_hears_its_speaker_better_in_noise(profile, understanding, tmp_path):
    out, _ = profile
    commands = ["add reach object", "remove step three", "insert inspect object at position four", "undo",
                "add lift object", "move step two to position one", "show the tree", "then grasp the object"]
    rng = np.random.default_rng(7)
    noisy = []
    for command in commands:  # a rate and a noise the enrolment did not have: white noise at 10 dB
        clean = spoken(command, tmp_path, rate=175).samples.astype(float)
        noise = rng.normal(0, 1, len(clean) + RATE // 2)
        noise *= np.sqrt(np.mean(clean ** 2) / 10 / np.mean(noise ** 2))
        mixed = noise.copy()
        mixed[RATE // 4:RATE // 4 + len(clean)] += clean
        noisy.append(Audio(np.clip(mixed, -32768, 32767).astype(np.int16), RATE, 1))

    def right(recognizer) -> int:
        return sum(listen(recognizer, understanding, audio).intents == understanding.parse(command).intents
                   for command, audio in zip(commands, noisy))

    bundled, adapted = right(PocketSphinxRecognizer(understanding.grammar)), right(PocketSphinxRecognizer(understanding.grammar, out))
    assert adapted >= 6 and adapted > bundled, (bundled, adapted)


def test_speakers_are_found_by_name_and_a_broken_profile_is_said(tmp_path):
    with pytest.raises(ProfileError, match="There is no speaker called 'dad'.*Nobody has enrolled yet"):
        profile_model("dad", tmp_path)
    mum = tmp_path / "mum"
    mum.mkdir()
    (mum / "speaker.json").write_text("{}")
    assert profile_names(tmp_path) == ["mum"]
    with pytest.raises(ProfileError, match="There is no speaker called 'dad'.*enrolled are: mum"):
        profile_model("dad", tmp_path)
    with pytest.raises(ProfileError, match="incomplete .*lacks mdef, means"):
        profile_model("Mum", tmp_path)


@needs_tools
def test_a_damaged_model_is_refused_in_words(profile, understanding, tmp_path):
    damaged = tmp_path / "damaged"
    shutil.copytree(profile[0], damaged)
    (damaged / "means").write_bytes((damaged / "means").read_bytes()[:1000])
    with pytest.raises(RecognitionError, match="PocketSphinx could not start with the model in"):
        PocketSphinxRecognizer(understanding.grammar, damaged)
