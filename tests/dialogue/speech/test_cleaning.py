"""The cleaner that lets decoding run while the person speaks: what it takes out, what it adds, and that cutting does not matter."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from dialogue.speech.audio import RATE
from dialogue.speech.cleaning import SpeechCleaner, clean


def tone(seconds: float, hz: float = 440.0) -> np.ndarray:
    t = np.arange(int(RATE * seconds)) / RATE
    return np.sin(2 * np.pi * hz * t) * 10000


def word_in_pauses(seconds: float = 2.0) -> np.ndarray:
    speech = np.zeros(int(RATE * seconds))
    speech[RATE // 2:RATE] = tone(0.5)
    return speech


def test_steady_noise_is_taken_out_of_the_pauses_and_the_word_survives():
    speech = word_in_pauses(3.0)
    noisy = (speech + np.random.default_rng(0).normal(0, 1500, len(speech))).astype(np.int16)
    cleaned = clean(noisy)
    # After the first second, cleaned with what was learned from it: the hiss is gone, and only the faint
    # floor (19 dB under the speech) that every cleaned utterance gets is left.
    later_pause = slice(2 * RATE, 3 * RATE - 1000)
    assert np.std(cleaned[later_pause].astype(float)) < 0.5 * np.std(noisy[later_pause].astype(float))
    word = slice(RATE // 2 + 1000, RATE - 1000)
    assert np.corrcoef(cleaned[word], speech[word])[0, 1] > 0.95


def test_digital_silence_gets_a_faint_noise_floor():
    floored = clean(word_in_pauses().astype(np.int16))
    assert 10 < floored[:1000].std() < 0.2 * floored[RATE // 2:RATE].std()


def test_audio_with_no_pauses_to_learn_the_noise_from_is_left_as_it_is():
    hiss = np.random.default_rng(1).normal(0, 2000, 2 * RATE).astype(np.int16)
    assert np.array_equal(clean(hiss), hiss)


def test_the_same_audio_is_cleaned_the_same_every_time():
    audio = word_in_pauses().astype(np.int16)
    assert np.array_equal(clean(audio), clean(audio))


def test_nothing_comes_out_until_the_room_and_voice_are_learned():
    cleaner = SpeechCleaner()
    assert len(cleaner.feed(np.zeros(RATE // 2, dtype=np.int16))) == 0
    assert len(cleaner.feed(np.zeros(RATE // 2, dtype=np.int16))) > 0  # one second in, it streams


@settings(max_examples=25, deadline=None)
@given(cuts=st.lists(st.integers(1, 3000), min_size=1, max_size=40), noisy=st.booleans(), seconds=st.floats(0.05, 2.5))
def test_how_the_audio_is_cut_into_pieces_does_not_change_what_comes_out(cuts, noisy, seconds):
    audio = word_in_pauses(2.5)[: int(RATE * seconds)]
    if noisy:
        audio = audio + np.random.default_rng(2).normal(0, 700, len(audio))
    audio = audio.astype(np.int16)
    cleaner, out, at = SpeechCleaner(), [], 0
    for cut in cuts:
        out.append(cleaner.feed(audio[at:at + cut]))
        at += cut
    out += [cleaner.feed(audio[at:]), cleaner.finish()]
    streamed = np.concatenate(out)
    assert len(streamed) == len(audio)
    assert np.array_equal(streamed, clean(audio))
