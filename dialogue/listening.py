"""From audio to something the dialogue can act on: recognise, snap to the grammar, decide.

The recogniser's words go through the same parser as typed text. When they
do not parse (a word misheard), they are snapped to the closest sentence
of the grammar. A combined confidence — the recogniser's, times how far the
words had to be snapped, times the parser's — decides:

* **apply** — confident enough; destructive or structural commands (remove,
  move, load, new) only when the confidence is high;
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

from rapidfuzz import fuzz, process

from btuf.model import Tree

from .audio import Audio
from .recognition import Hypothesis, Recognizer
from .understanding import Understanding, Understood

__all__ = ["Heard", "listen", "decide", "APPLY", "HIGH", "CONFIRM", "DESTRUCTIVE", "EDIT_KINDS"]

HIGH = 0.85  # destructive commands are applied without asking only above this
APPLY = 0.55  # other commands
CONFIRM = 0.05  # below this, ask to repeat
SNAP = 75  # how close (rapidfuzz ratio) misheard words must be to a grammar sentence
# Below this fit, and below SURE confidence, the words are taken for talk that is not a command.
# Chosen with tests/benchmarks/tune_speech_rejection.py, on voices and room talk the benchmark does
# not use: it turned away 27 of the 37 (of 60) such sentences that were otherwise asked about, and
# 1% of the commands heard right in quiet, 4% in white noise and 22% in babble at 10 dB.
FIT_FLOOR = 0.18
SURE = 0.5
DESTRUCTIVE = {"remove", "move", "load", "new"}
EDIT_KINDS = {"add_action", "add_condition", "add_chain", "remove", "move", "add_alternative", "undo", "redo", "new", "load"}
ANSWERS = {"yes", "no"}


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
    if hypothesis.fit is not None and hypothesis.fit < FIT_FLOOR and hypothesis.confidence < SURE:
        return Heard(hypothesis.text, hypothesis.text, 0.0, "repeat")  # talk in the room, not a command
    parsed = understanding.parse(hypothesis.text, tree)
    text, snapped = parsed.text or hypothesis.text, 1.0
    if not parsed.understood and parsed.question and parsed.text:
        # The parser's own guess ("remove stepp three" -> "remove step three"), at its confidence.
        text, snapped = parsed.text, parsed.confidence
        parsed = understanding.parse(text, tree)
    if not parsed.understood:
        best = process.extractOne(hypothesis.text, understanding.sentences, scorer=fuzz.ratio, score_cutoff=SNAP)
        if best is None:
            return Heard(hypothesis.text, hypothesis.text, 0.0, "repeat", parsed)
        text, snapped = best[0], best[1] / 100
        parsed = understanding.parse(text, tree)
        if not parsed.understood:
            return Heard(hypothesis.text, text, 0.0, "repeat", parsed)
    confidence = hypothesis.confidence * snapped * parsed.confidence
    kinds = {intent["intent"] for intent in parsed.intents}
    if kinds <= ANSWERS:
        decision = "apply" if confidence >= CONFIRM else "repeat"  # an answer is not asked about again
    elif confidence >= (HIGH if kinds & DESTRUCTIVE else APPLY):
        decision = "apply"
    elif confidence >= CONFIRM:
        decision = "confirm"
    else:
        decision = "repeat"
    return Heard(hypothesis.text, text, confidence, decision, parsed)


def listen(recognizer: Recognizer, understanding: Understanding, audio: Audio, tree: Tree | None = None) -> Heard:
    """Recognise one utterance (trimmed to its speech) and decide what to do with it."""
    from .endpoint import trim_to_speech

    return decide(recognizer.recognise(trim_to_speech(audio)), understanding, tree)
