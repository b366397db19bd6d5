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

tests/benchmarks/bench_speech.py measures what the thresholds do; the garbage
path's were chosen with tests/benchmarks/tune_speech_rejection.py.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from btuf.model import Tree

from .audio import RATE, Audio
from .endpoint import speech_region, trim_to_speech
from .microphone import Cutter
from .recognition import Hypothesis, Recognizer, Stream
from ..language.intents import INTENTS, changes_tree, is_answer, is_destructive
from ..language.understanding import Understanding, Understood, snap

__all__ = ["Heard", "Listener", "listen", "decide", "APPLY", "HIGH", "CONFIRM", "DESTRUCTIVE", "EDIT_KINDS", "FIT_FLOOR",
           "ADAPTED_GAP_CEILING", "SURE", "ADAPTED_SURE", "ADAPTED_APPLY", "ADAPTED_APPLY_GAP", "ADAPTED_HIGH_GAP", "ANSWERS"]

HIGH = 0.85  # destructive commands are applied without asking only above this
APPLY = 0.55  # other commands
CONFIRM = 0.05  # below this, ask to repeat
SNAP = 75  # how close (rapidfuzz ratio) misheard words must be to a grammar sentence
# Below this fit, and below SURE confidence, the words are taken for talk that is not a command.
# Chosen with tests/benchmarks/tune_speech_rejection.py, on voices and room talk the benchmark does
# not use: of its 60 room sentences, 30 were otherwise asked about and 3 still are; of the commands
# heard right, it turns away 1% in quiet, 10% in white noise and 35% in babble at 10 dB (0.18 let
# 6 room sentences through, for 1%, 7% and 30%).
FIT_FLOOR = 0.20
SURE = 0.5
# A model adapted to the speaker (`btuf enrol`) hears their phones better, room talk's too: with the
# tuning voices enrolled (tune_speech_rejection.py --enrol), the fit alone still asked about 32% of
# the room sentences. Its acoustic scores are the speaker's own, so how much better free phones
# explain the sounds (`Hypothesis.gap`) tells talk from commands as well. With this ceiling beside
# the floor, and read up to a confidence of ADAPTED_SURE, 3% of them are asked about, and of the
# commands heard right none is turned away in quiet, 1% in white noise and 10% in babble at 10 dB
# (a ceiling of 0.34: 5%, 1% and 9%). For the bundled model the gap added nothing to the fit.
ADAPTED_GAP_CEILING = 0.32
ADAPTED_SURE = 0.6
# The same gap says when an adapted model's words are sure enough to apply without asking. With the
# tuning voices enrolled (tune_speech_rejection.py --enrol), of the 327 commands not asked again the
# score alone at APPLY and HIGH applied 147 right and 3 wrong; these apply 180 right and none wrong.
# (A gap of 0.16, destructive 0.14, applied 208 right and none wrong there; in a run with noise at
# 5 dB as well, 0.16 applied 2 wrong commands of some 450 where 0.14 applied 1.)
ADAPTED_APPLY = 0.75
ADAPTED_APPLY_GAP = 0.14  # other commands are applied at or below this gap
ADAPTED_HIGH_GAP = 0.12  # destructive ones at or below this
# Intent names, for the benchmarks; which intents they are is said once, in dialogue.language.intents.
DESTRUCTIVE = {kind.name for kind in INTENTS if is_destructive(kind)}
EDIT_KINDS = {kind.name for kind in INTENTS if changes_tree(kind)}  # an edit as the benchmark counts it: the tree changes
ANSWERS = {kind.name for kind in INTENTS if is_answer(kind)}


@dataclass(frozen=True)
class Heard:
    heard: str  # the recogniser's words
    text: str  # what they were taken to mean, as a sentence of the grammar
    confidence: float
    decision: str  # "apply", "confirm" or "repeat"
    understood: Understood | None = None

    @property
    def intents(self) -> list[dict]:
        return self.understood.intents if self.understood is not None and self.understood.understood else []


def decide(hypothesis: Hypothesis, understanding: Understanding, tree: Tree | None = None) -> Heard:
    if not hypothesis.text.strip():
        return Heard("", "", 0.0, "repeat")
    sure = ADAPTED_SURE if hypothesis.adapted else SURE
    if hypothesis.fit is not None and hypothesis.confidence < sure and _sounds_like_talk(hypothesis):
        return Heard(hypothesis.text, hypothesis.text, 0.0, "repeat")  # talk in the room, not a command
    parsed = understanding.parse(hypothesis.text, tree)
    text, snapped = parsed.text or hypothesis.text, 1.0
    if not parsed.understood and parsed.question and parsed.text:
        # The parser's own guess ("remove stepp three" -> "remove step three"), at its confidence.
        text, snapped = parsed.text, parsed.confidence
        parsed = understanding.parse(text, tree)
    if not parsed.understood:
        best = snap(hypothesis.text, understanding.sentences, SNAP)  # the typed side's snapper, at speech's cut-off
        if best is None:
            return Heard(hypothesis.text, hypothesis.text, 0.0, "repeat", parsed)
        text, snapped = best.text, best.confidence
        parsed = understanding.parse(text, tree)
        if not parsed.understood:
            return Heard(hypothesis.text, text, 0.0, "repeat", parsed)
    confidence = hypothesis.confidence * snapped * parsed.confidence
    destructive = any(is_destructive(intent) for intent in parsed.intents)
    if all(is_answer(intent) for intent in parsed.intents):
        decision = "apply" if confidence >= CONFIRM else "repeat"  # an answer is not asked about again
    elif _sure_enough(hypothesis, confidence, destructive, as_heard=text == hypothesis.text):
        decision = "apply"
    elif confidence >= CONFIRM:
        decision = "confirm"
    else:
        decision = "repeat"
    return Heard(hypothesis.text, text, confidence, decision, parsed)


def _sure_enough(hypothesis: Hypothesis, confidence: float, destructive: bool, as_heard: bool) -> bool:
    """Apply without asking? For an adapted model, also when the words heard (not a guess from them) fit the sound."""
    if not hypothesis.adapted:
        return confidence >= (HIGH if destructive else APPLY)
    if confidence >= (HIGH if destructive else ADAPTED_APPLY):
        return True
    ceiling = ADAPTED_HIGH_GAP if destructive else ADAPTED_APPLY_GAP
    return as_heard and hypothesis.gap is not None and hypothesis.gap <= ceiling


def _sounds_like_talk(hypothesis: Hypothesis) -> bool:
    if hypothesis.fit < FIT_FLOOR:
        return True
    return hypothesis.adapted and hypothesis.gap is not None and hypothesis.gap > ADAPTED_GAP_CEILING


def listen(recognizer: Recognizer, understanding: Understanding, audio: Audio, tree: Tree | None = None) -> Heard:
    """Recognise one utterance (trimmed to its speech) and decide what to do with it."""
    return decide(recognizer.recognise(trim_to_speech(audio)), understanding, tree)


class Listener:
    """Frames from a microphone in, a `Heard` out when an utterance has ended, decoded while it was spoken.

    `cutter` (an endpointer or push-to-talk) says which frames are surely
    part of the utterance going on; they go to the recogniser's stream at
    once, so when the utterance ends little is left to decode. What is
    decoded is always what `listen` would decode from the whole utterance:
    when trimming it to its speech cuts something the stream already had,
    or the cutter started over, it is decoded again from the start.
    """

    def __init__(self, cutter: Cutter, recognizer: Recognizer, understanding: Understanding) -> None:
        self.cutter = cutter
        self.recognizer = recognizer
        self.understanding = understanding
        self._stream: Stream | None = None
        self._fed: list[np.ndarray] = []  # the frames the stream has, oldest first
        self.redecoded = 0  # utterances that had to be decoded again from the start

    def feed(self, frame: np.ndarray, tree: Tree | None = None) -> Heard | None:
        utterance = self.cutter.feed(frame)
        if utterance is None:
            self._follow(self.cutter.certain)
            return None
        return decide(self._finish(utterance.samples), self.understanding, tree)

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
