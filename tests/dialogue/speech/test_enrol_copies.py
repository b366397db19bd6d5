"""Issue 15: enrolment accepted 20 copies of one clip for 20 different sentences; near-copies are refused now."""

from __future__ import annotations

import numpy as np
import pytest

from dialogue.speech.adaptation import AdaptationError, enrolment_sentences, refuse_copies
from dialogue.speech.audio import read_wav

from ...espeak import needs_espeak, speak


@needs_espeak
def test_copies_of_one_clip_are_refused_naming_the_sentences(tmp_path):
    sentences = enrolment_sentences()[:6]
    clips = [read_wav(speak(s, tmp_path / f"{i}.wav")).samples for i, s in enumerate(sentences)]
    refuse_copies(clips, sentences)  # six different sentences: fine
    louder = (clips[0].astype(np.int32) * 2).clip(-32768, 32767).astype(np.int16)  # the same clip, louder
    with pytest.raises(AdaptationError, match=f"Recordings 1 and 3 sound the same.*'{sentences[0]}' and '{sentences[2]}'"):
        refuse_copies([clips[0], clips[1], louder], sentences[:3])
    with pytest.raises(AdaptationError, match="sound the same"):
        refuse_copies([clips[0]] * 20, [f"sentence {i}" for i in range(20)])


def test_silence_and_very_short_clips_are_left_to_the_other_checks():
    refuse_copies([np.zeros(16000, np.int16)] * 3 + [np.ones(10, np.int16)] * 2, list("abcde"))
