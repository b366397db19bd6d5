"""From audio to something the dialogue can act on: recognise, snap to the grammar, decide.

The recogniser's words go through the same parser as typed text. When they
do not parse (a word misheard), they are snapped to the closest sentence
of the grammar. A combined confidence — the recogniser's, times how far the
words had to be snapped, times the parser's — decides:

* **apply** — confident enough; destructive or structural commands (remove,
  move, load, new) only when the confidence is high. A model adapted to the
  speaker is also sure enough when its words explain the sound nearly as well
  as a free phone decoder does (`Hypothesis.gap`);
* **confirm** — "Did you say 'remove step 3'?", answered yes or no by voice;
* **repeat** — "Sorry, I did not catch that": nothing heard, out-of-grammar
  speech (people talking in the room), or too unsure. It never becomes an edit.

Out-of-grammar speech is told by the recogniser's garbage path where it has
one: words that fit badly what a free phone decoder heard (`Hypothesis.fit`)
are taken for talk in the room unless the recogniser was fairly sure.

The numbers that decide are a `Thresholds` value passed in (the defaults
when none is); docs/tuning.md has how each was chosen, with
tests/benchmarks/tune_speech_rejection.py, and tests/benchmarks/bench_speech.py
measures what they do on voices the tuning did not use.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from btuf.model import Tree

from .audio import RATE, Audio
from .endpoint import speech_region, trim_to_speech
from .microphone import Cutter
from .recogniser import Hypothesis, Recognizer, Stream
from .thresholds import Thresholds
from ..language.intents import INTENTS, changes_tree, is_answer, is_destructive
from ..language.understanding import Understanding, Understood, snap

__all__ = ["Heard", "Listener", "listen", "decide", "DESTRUCTIVE", "EDIT_KINDS", "ANSWERS", "ADAPTED_APPLY_GAP"]

# tests/cli/test_enrol.py reads this one from here; it is `Thresholds.adapted_apply_gap`.
ADAPTED_APPLY_GAP = Thresholds().adapted_apply_gap

# Intent names, for the benchmarks; which intents they are is said once, in dialogue.language.intents.
DESTRUCTIVE = {kind.name for kind in INTENTS if is_destructive(kind)}
EDIT_KINDS = {kind.name for kind in INTENTS if changes_tree(kind)}  # an edit as the benchmark counts it: the tree changes
ANSWERS = {kind.name for kind in INTENTS if is_answer(kind)}


@dataclass(frozen=True)
class Heard:
    """What was heard in one utterance, what it was taken to mean, and what to do with it."""

    heard: str  # the recogniser's words
    text: str  # what they were taken to mean, as a sentence of the grammar
    confidence: float
    decision: str  # "apply", "confirm" or "repeat"
    understood: Understood | None = None

    @property
    def intents(self) -> list[dict]:
        return self.understood.intents if self.understood is not None and self.understood.understood else []


def decide(hypothesis: Hypothesis, understanding: Understanding, tree: Tree | None = None,
           thresholds: Thresholds = Thresholds()) -> Heard:
    """Apply, confirm or ask again: what to do with the words a recogniser heard, as `thresholds` say."""
    t = thresholds
    if not hypothesis.text.strip():
        return Heard("", "", 0.0, "repeat")
    sure = t.adapted_sure if hypothesis.adapted else t.sure
    if hypothesis.fit is not None and hypothesis.confidence < sure and _sounds_like_talk(hypothesis, t):
        return Heard(hypothesis.text, hypothesis.text, 0.0, "repeat")  # talk in the room, not a command
    parsed = understanding.parse(hypothesis.text, tree)
    text, snapped = parsed.text or hypothesis.text, 1.0
    if not parsed.understood and parsed.question and parsed.text:
        # The parser's own guess ("remove stepp three" -> "remove step three"), at its confidence.
        text, snapped = parsed.text, parsed.confidence
        parsed = understanding.parse(text, tree)
    if not parsed.understood:
        best = snap(hypothesis.text, understanding.snap_index, t.snap)  # the typed side's snapper, at speech's cut-off
        if best is None:
            return Heard(hypothesis.text, hypothesis.text, 0.0, "repeat", parsed)
        text, snapped = best.text, best.confidence
        parsed = understanding.parse(text, tree)
        if not parsed.understood:
            return Heard(hypothesis.text, text, 0.0, "repeat", parsed)
    confidence = hypothesis.confidence * snapped * parsed.confidence
    destructive = any(is_destructive(intent) for intent in parsed.intents)
    if all(is_answer(intent) for intent in parsed.intents):
        decision = "apply" if confidence >= t.answer else "repeat"  # an answer is not asked about again
    elif _sure_enough(hypothesis, confidence, destructive, as_heard=text == hypothesis.text, t=t):
        decision = "apply"
    elif confidence >= t.confirm:
        decision = "confirm"
    else:
        decision = "repeat"
    return Heard(hypothesis.text, text, confidence, decision, parsed)


def _sure_enough(hypothesis: Hypothesis, confidence: float, destructive: bool, as_heard: bool, t: Thresholds) -> bool:
    """Apply without asking? For an adapted model, also when the words heard (not a guess from them) fit the sound.
    A destructive command is never applied on a guess: only as the recogniser heard it, never as snapped."""
    if destructive and not as_heard:
        return False
    if not hypothesis.adapted:
        high, apply = (t.pocketsphinx_high, t.pocketsphinx_apply) if hypothesis.engine == "pocketsphinx" else (t.high, t.apply)
        return confidence >= (high if destructive else apply)
    if confidence >= (t.high if destructive else t.adapted_apply):
        return True
    ceiling = t.adapted_high_gap if destructive else t.adapted_apply_gap
    return as_heard and hypothesis.gap is not None and hypothesis.gap <= ceiling


def _sounds_like_talk(hypothesis: Hypothesis, t: Thresholds) -> bool:
    """Words that fit the free phones badly (or, for an adapted model, trail them far): talk in the room."""
    if hypothesis.fit < t.fit_floor:
        return True
    return hypothesis.adapted and hypothesis.gap is not None and hypothesis.gap > t.adapted_gap_ceiling


def listen(recognizer: Recognizer, understanding: Understanding, audio: Audio, tree: Tree | None = None,
           thresholds: Thresholds = Thresholds()) -> Heard:
    """Recognise one utterance (trimmed to its speech) and decide what to do with it."""
    return decide(recognizer.recognise(trim_to_speech(audio)), understanding, tree, thresholds)


class Listener:
    """Frames from a microphone in, a `Heard` out when an utterance has ended, decoded while it was spoken.

    `cutter` (an endpointer or push-to-talk) says which frames are surely
    part of the utterance going on; they go to the recogniser's stream at
    once, so when the utterance ends little is left to decode. What is
    decoded is always what `listen` would decode from the whole utterance:
    when trimming it to its speech cuts something the stream already had,
    or the cutter started over, it is decoded again from the start.
    """

    def __init__(self, cutter: Cutter, recognizer: Recognizer, understanding: Understanding,
                 thresholds: Thresholds = Thresholds()) -> None:
        self.cutter = cutter
        self.thresholds = thresholds
        self.recognizer = recognizer
        self.understanding = understanding
        self._stream: Stream | None = None
        self._fed: list[np.ndarray] = []  # the frames the stream has, oldest first
        self.redecoded = 0  # utterances that had to be decoded again from the start

    def feed(self, frame: np.ndarray, tree: Tree | None = None) -> Heard | None:
        """One 30 ms frame; a `Heard` when it ended an utterance, else None."""
        utterance = self.cutter.feed(frame)
        if utterance is None:
            self._follow(self.cutter.certain)
            return None
        return decide(self._finish(utterance.samples), self.understanding, tree, self.thresholds)

    def _follow(self, certain: list[np.ndarray]) -> None:
        if self._fed and not (certain and certain[0] is self._fed[0]):
            self._drop()  # the utterance was given up, or a key press started another
        if not certain:
            return
        if self._stream is None:
            self._stream = self.recognizer.stream()
        for frame in certain[len(self._fed):]:
            self._stream.feed(frame)
            self._fed.append(frame)

    def _finish(self, samples: np.ndarray) -> Hypothesis:
        region = speech_region(samples) or (0, len(samples))
        fed = np.concatenate(self._fed) if self._fed else samples[:0]
        start, end = region
        if self._stream is not None and start == 0 and end == len(samples) and np.array_equal(samples[:len(fed)], fed):
            stream, self._stream, self._fed = self._stream, None, []
            stream.feed(samples[len(fed):])
            return stream.finish()
        if self._fed:
            self.redecoded += 1
        self._drop()
        return self.recognizer.recognise(Audio(samples[start:end], RATE, 1))

    def _drop(self) -> None:
        if self._stream is not None:
            self._stream.finish()  # ends the decoders' utterance; what it heard is not wanted
        self._stream, self._fed = None, []
