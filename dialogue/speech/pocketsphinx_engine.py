"""PocketSphinx behind the recogniser protocol: the grammar's JSGF, and a phone loop beside it.

The grammar decoder decodes with the JSGF that `dialogue.language.grammar`
writes, so what it hears is always a sentence of the grammar (or nothing);
words its dictionary lacks are reported when it starts, never silently
dropped. Beside it runs a garbage path: a phone loop over the same audio,
whose phones the words heard must fit (`Hypothesis.fit`) for talk in the room
to be told from a command, and whose acoustic score says how much better free
phones explain the sound (`Hypothesis.gap`).

PocketSphinx's confidence is its best path's score, which is not calibrated
(see `PocketSphinxRecognizer._hypothesis`); tests/benchmarks/bench_speech.py
measures what `Thresholds` does with it.
"""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path

import numpy as np
from rapidfuzz.distance import Levenshtein

from ..language.grammar import Grammar
from .cleaning import SpeechCleaner
from .models import dictionary_path, in_dictionary, phone_model_path, pronunciation
from .recogniser import BlockFeeder, Hypothesis, OnPartial, RecognitionError, WholeRecordings
from .thresholds import Thresholds

__all__ = ["PocketSphinxRecognizer", "PocketSphinxStream", "SPEECH_LEAVE_OUT", "NOT_PHONES"]

# Politeness around commands is fine to type but makes the search space of speech much bigger:
# leaving it out of the speech grammar made decoding ten times faster in a first measurement.
SPEECH_LEAVE_OUT = ("opener", "closer", "joiner")
NOT_PHONES = {"SIL", "+NSN+", "+SPN+", "(NULL)"}  # silence and noise in the phone loop's output


class PocketSphinxRecognizer(WholeRecordings):
    """PocketSphinx with its bundled US English model, constrained by the grammar's JSGF.

    `model` is a speaker's adapted model folder (`dialogue.speech.profiles`), used by both decoders.
    """

    def __init__(self, grammar: Grammar, model: str | os.PathLike[str] | None = None,
                 thresholds: Thresholds = Thresholds()) -> None:
        try:
            from pocketsphinx import Decoder
        except ImportError:
            raise RecognitionError("PocketSphinx is not installed (pip install pocketsphinx).") from None
        self.thresholds = thresholds
        self.unknown_words = sorted(w for w in grammar.words() if not in_dictionary(w))
        jsgf = grammar.to_jsgf(leave_out=SPEECH_LEAVE_OUT)
        for word in self.unknown_words:  # the decoder refuses a grammar with words it cannot say
            jsgf = _without_word(jsgf, word)
        with tempfile.NamedTemporaryFile("w", suffix=".gram", delete=False) as handle:
            handle.write(jsgf)
        acoustic = {"hmm": str(model), "dict": str(dictionary_path())} if model is not None else {}
        try:
            # No lattice best-path pass at the end of an utterance: it costs seconds on long commands
            # and the FSG search's own best path is what we use.
            self.decoder = Decoder(jsgf=handle.name, loglevel="FATAL", bestpath=False, cmninit=thresholds.cmn_start,
                                   **acoustic)
            # The garbage path: the same audio decoded as free phones (PocketSphinx's phone bigram), to
            # see whether the grammar's words are what was said or only the nearest sentence to it.
            self.phone_loop = Decoder(allphone=str(phone_model_path()), loglevel="FATAL", bestpath=False,
                                      lw=thresholds.phone_loop_weight, beam=1e-20, pbeam=1e-20, **acoustic)
        except (RuntimeError, ValueError) as exc:  # a damaged model folder, a mean that is not numbers
            what = f"the model in {model}" if model is not None else "the grammar"
            raise RecognitionError(f"PocketSphinx could not start with {what}: {exc}") from None
        finally:
            Path(handle.name).unlink(missing_ok=True)
        self.adapted = model is not None
        self.utterances = 0  # streams started, for telling a session that is still settling

    def stream(self, on_partial: OnPartial | None = None) -> "PocketSphinxStream":
        """Start an utterance: feed it samples as they come, `finish()` when it has ended."""
        return PocketSphinxStream(self, on_partial)

    def _hypothesis(self, hyp) -> Hypothesis:
        if hyp is None or not hyp.hypstr:
            return Hypothesis("", 0.0)
        # The best path's score as a probability. It is not calibrated: it falls with length, so long
        # commands tend to be asked about, which is the safe side (docs/tuning.md says what else was tried).
        confidence, fit = min(1.0, max(0.0, float(hyp.best_score))), self._fit(hyp.hypstr)
        return Hypothesis(hyp.hypstr, confidence, fit=fit, gap=self._gap(), adapted=self.adapted,
                          engine="pocketsphinx")

    def _fit(self, text: str) -> float:
        """1 minus the edit distance between the words' phones and the phone loop's, as a share of the longer."""
        said = [phone for word in text.split() for phone in pronunciation(word)]
        heard = [segment.word for segment in self.phone_loop.seg() if segment.word not in NOT_PHONES]
        return 1.0 - Levenshtein.normalized_distance(said, heard) if said else 0.0

    def _gap(self) -> float:
        """The phone loop's acoustic log likelihood less the words', per second (100 frames)."""
        words, phones = list(self.decoder.seg() or []), list(self.phone_loop.seg() or [])
        frames = max([1] + [segment.end_frame + 1 for segment in words + phones])

        def log_likelihood(segments) -> float:  # PocketSphinx gives each segment's score as a probability
            return sum(math.log(max(segment.ascore, 1e-300)) for segment in segments if segment.start_frame >= 0)

        return (log_likelihood(phones) - log_likelihood(words)) * 100 / frames

    def _mean_energy(self) -> float:
        return float(self.decoder.get_cmn().split(",", 1)[0])

    def _start(self) -> None:
        self.phone_loop.set_cmn(self.decoder.get_cmn())  # the grammar decoder's mean is the one kept up to date
        for decoder in (self.decoder, self.phone_loop):
            decoder.start_utt()

    def _process(self, data: bytes) -> None:
        for decoder in (self.decoder, self.phone_loop):
            decoder.process_raw(data, False, False)

    def _end(self):
        for decoder in (self.decoder, self.phone_loop):
            decoder.end_utt()
        return self.decoder.hyp()


class PocketSphinxStream(BlockFeeder):
    """One utterance being decoded while it is spoken: cleaned, then fed to both decoders in blocks.

    The cleaner (`dialogue.speech.cleaning`) learns the room and the voice from the
    first second and cleans the rest as it comes, so when the utterance ends
    only its last block and the decoders' final step are left to do.

    PocketSphinx follows the speaker's cepstral mean from utterance to
    utterance. While it is still settling (the first utterances of a
    session, with a new voice, microphone or room), an utterance heard as
    nothing is decoded a second time with the mean it has just learned.
    """

    def __init__(self, recognizer: PocketSphinxRecognizer, on_partial: OnPartial | None = None) -> None:
        self.recognizer = recognizer
        self.on_partial = on_partial
        self.cleaner = SpeechCleaner(thresholds=recognizer.thresholds)
        self.energy = recognizer._mean_energy()
        self.settling = recognizer.utterances < recognizer.thresholds.settling_utterances
        recognizer.utterances += 1
        self._cleaned: list[bytes] = []  # kept for a second pass, while settling
        recognizer._start()

    def feed(self, samples: np.ndarray) -> None:
        self._decode(self.cleaner.feed(samples))

    def _decode(self, cleaned: np.ndarray) -> None:
        data = cleaned.astype("<i2").tobytes()
        if self.settling:
            self._cleaned.append(data)
        self._push(data)

    def _block(self, block: bytes) -> None:
        self.recognizer._process(block)
        if self.on_partial is not None and self.recognizer.decoder.hyp() is not None:
            self.on_partial(self.recognizer.decoder.hyp().hypstr)

    def finish(self) -> Hypothesis:
        recognizer = self.recognizer
        self._decode(self.cleaner.finish())
        self._flush()
        hyp = recognizer._end()
        # Only an utterance heard as nothing is decoded again: doing so for unsure ones cost time for no gain.
        heard_nothing = hyp is None or not hyp.hypstr
        moved = abs(recognizer._mean_energy() - self.energy)
        if self.settling and heard_nothing and moved > recognizer.thresholds.cmn_settled:
            recognizer._start()
            self.on_partial = None  # the second pass is not heard as it goes
            self._push(b"".join(self._cleaned))
            self._flush()
            hyp = recognizer._end()
        return recognizer._hypothesis(hyp)


def _without_word(jsgf: str, word: str) -> str:
    """Drop alternatives that use `word` from the slot lines (the unknown words come from names)."""
    lines = []
    for line in jsgf.splitlines():
        if f" {word} " in f" {line.replace('|', ' | ').replace(';', ' ;')} " and line.startswith("<"):
            head, _, body = line.partition(" = ")
            options = [o.strip() for o in body.rstrip(";").split("|")]
            kept = [o for o in options if word not in o.split()]
            line = f"{head} = {' | '.join(kept) if kept else '<VOID>'};"
        lines.append(line)
    return "\n".join(lines) + "\n"
