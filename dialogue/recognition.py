"""Speech recognition behind one small protocol, constrained by the grammar source.

`Recognizer.recognise(audio)` gives a `Hypothesis`: the words heard, a
confidence, and alternatives. The PocketSphinx backend decodes with the JSGF
that `dialogue.grammar` writes, so what it hears is always a sentence of
the grammar (or nothing); words its dictionary lacks are reported when it
starts, never silently dropped. Beside it runs a garbage path: a phone
loop over the same audio, whose phones the words heard must fit
(`Hypothesis.fit`) for talk in the room to be told from a command.

The Vosk backend takes the grammar's phrase list (with ``[unk]`` when the
model has it) through ``KaldiRecognizer(model, rate, grammar)``. Only models
with a dynamic graph (``graph/HCLr.fst`` and ``graph/Gr.fst``) honour a
runtime grammar; a model with a fixed ``HCLG.fst`` would silently decode
its whole vocabulary, so it is refused. Words the model does not know are
listed when it starts, and the phrases that use them are left out.

PocketSphinx's confidence is its best path's score, which is not calibrated
(see `PocketSphinxRecognizer.recognise`); tests/benchmarks/bench_speech.py
measures what the thresholds in `dialogue.listening` do with it.
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from rapidfuzz.distance import Levenshtein

from btuf import BTUFError

from .audio import Audio
from .grammar import Grammar

__all__ = ["Hypothesis", "Recognizer", "RecognitionError", "PocketSphinxRecognizer", "VoskRecognizer", "vosk_model_dir",
           "make_recognizer"]


class RecognitionError(BTUFError):
    """A recogniser that cannot start or decode, said in words."""


@dataclass(frozen=True)
class Hypothesis:
    text: str
    confidence: float
    alternatives: tuple[str, ...] = field(default_factory=tuple)
    # How well the words heard match the sounds heard with no grammar at all (0 to 1), where the
    # recogniser can tell: speech that is not a command fits the grammar's words badly.
    fit: float | None = None


class Recognizer(Protocol):
    def recognise(self, audio: Audio) -> Hypothesis: ...


# Politeness around commands is fine to type but makes the search space of speech much bigger:
# leaving it out of the speech grammar made decoding ten times faster in a first measurement.
SPEECH_LEAVE_OUT = ("opener", "closer", "joiner")


class PocketSphinxRecognizer:
    """PocketSphinx with its bundled US English model, constrained by the grammar's JSGF."""

    def __init__(self, grammar: Grammar) -> None:
        try:
            from pocketsphinx import Decoder
        except ImportError:
            raise RecognitionError("PocketSphinx is not installed (pip install pocketsphinx).") from None
        self.unknown_words = sorted(w for w in grammar.words() if not _in_dictionary(w))
        jsgf = grammar.to_jsgf(leave_out=SPEECH_LEAVE_OUT)
        for word in self.unknown_words:  # the decoder refuses a grammar with words it cannot say
            jsgf = _without_word(jsgf, word)
        with tempfile.NamedTemporaryFile("w", suffix=".gram", delete=False) as handle:
            handle.write(jsgf)
        try:
            # No lattice best-path pass at the end of an utterance: it costs seconds on long commands
            # and the FSG search's own best path is what we use.
            self.decoder = Decoder(jsgf=handle.name, loglevel="FATAL", bestpath=False)
            # The garbage path: the same audio decoded as free phones (PocketSphinx's phone bigram), to
            # see whether the grammar's words are what was said or only the nearest sentence to it.
            # The weights were chosen on voices and sentences the benchmark does not use.
            from pocketsphinx import get_model_path

            phones = Path(get_model_path()) / "en-us" / "en-us-phone.lm.bin"
            self.phone_loop = Decoder(allphone=str(phones), loglevel="FATAL", bestpath=False, lw=2.0, beam=1e-20, pbeam=1e-20)
        except RuntimeError as exc:
            raise RecognitionError(f"PocketSphinx could not load the grammar: {exc}") from None
        finally:
            Path(handle.name).unlink(missing_ok=True)

    CHUNK = 4000  # samples fed at a time (a quarter second), as a microphone would
    # How far the cepstral mean's energy term may move in one utterance before it is decoded again.
    # A new voice, microphone or room moves it by 3 to 10 at first (the first "run it" of a session
    # was heard as nothing), and by under 1 once it has settled.
    CMN_SETTLED = 1.5
    SURE_ENOUGH = 0.5  # a first pass heard at least this well is kept: a second costs latency

    def recognise(self, audio: Audio, on_partial=None) -> Hypothesis:
        """Decode one utterance in microphone-sized chunks; `on_partial(text)` hears partial results.

        The utterance is cleaned first (spectral subtraction, and a noise
        floor for digitally silent audio), and both look at all of it, so
        everything here happens after the speech ended: all of it counts as
        latency. (A cleaner that looks only backwards, so decoding could
        run while the person speaks, cost 6 to 7 points of accuracy on
        clean espeak-ng commands; it is not used.)

        PocketSphinx follows the speaker's cepstral mean from utterance to
        utterance. While it is still settling (a new voice or room), an
        utterance heard badly is decoded a second time with the mean it
        has just learned.
        """
        data = audio.denoised().with_noise_floor().to_bytes()
        energy = self._mean_energy()
        hyp = self._decode(data, on_partial)
        unsure = hyp is None or not hyp.hypstr or hyp.best_score < self.SURE_ENOUGH
        if unsure and abs(self._mean_energy() - energy) > self.CMN_SETTLED:
            hyp = self._decode(data, None)
        if hyp is None or not hyp.hypstr:
            return Hypothesis("", 0.0)
        # The best path's score as a probability. It is not calibrated: it falls with length, so long
        # commands tend to be asked about, which is the safe side (normalised per word, it let 20% of
        # out-of-grammar sentences through as edits). The lattice posterior `hyp.prob` was worse (about
        # 0.01 for everything). tests/benchmarks/bench_speech.py measures what the thresholds do with it.
        confidence, fit = min(1.0, max(0.0, float(hyp.best_score))), self._fit(hyp.hypstr)
        return Hypothesis(hyp.hypstr, confidence, fit=fit)

    def _fit(self, text: str) -> float:
        """1 minus the edit distance between the words' phones and the phone loop's, as a share of the longer."""
        said = [phone for word in text.split() for phone in _pronunciation(word)]
        heard = [segment.word for segment in self.phone_loop.seg() if segment.word not in NOT_PHONES]
        return 1.0 - Levenshtein.normalized_distance(said, heard) if said else 0.0

    def _mean_energy(self) -> float:
        return float(self.decoder.get_cmn().split(",", 1)[0])

    def _decode(self, data: bytes, on_partial):
        """One pass of both decoders over the audio, a chunk at a time; the grammar's hypothesis."""
        step = self.CHUNK * 2
        self.phone_loop.set_cmn(self.decoder.get_cmn())  # the grammar decoder's mean is the one kept up to date
        for decoder in (self.decoder, self.phone_loop):
            decoder.start_utt()
        last = max(0, (len(data) - 1) // step * step)
        for start in range(0, last, step):
            for decoder in (self.decoder, self.phone_loop):
                decoder.process_raw(data[start:start + step], False, False)
            if on_partial is not None and self.decoder.hyp() is not None:
                on_partial(self.decoder.hyp().hypstr)
        for decoder in (self.decoder, self.phone_loop):
            decoder.process_raw(data[last:], False, False)
            decoder.end_utt()
        return self.decoder.hyp()


def vosk_model_dir(given: str | os.PathLike[str] | None = None) -> Path:
    """The Vosk model to use: `given`, else $BTUF_VOSK_MODEL."""
    chosen = given or os.environ.get("BTUF_VOSK_MODEL")
    if not chosen:
        raise RecognitionError(
            "Vosk needs a model: give --vosk-model DIR or set BTUF_VOSK_MODEL. English models with a "
            "dynamic graph (for example vosk-model-small-en-us-0.15) are at https://alphacephei.com/vosk/models."
        )
    return Path(chosen)


class VoskRecognizer:
    """Vosk (Kaldi) with a runtime phrase list. `phrases` are the sentences it should expect."""

    CHUNK = 4000  # samples fed at a time (a quarter second), as a microphone would

    def __init__(self, model_dir: str | os.PathLike[str], phrases: list[str]) -> None:
        model_dir = Path(model_dir)
        if not (model_dir / "am" / "final.mdl").is_file():
            raise RecognitionError(f"{model_dir} is not a Vosk model (there is no am/final.mdl).")
        graph = model_dir / "graph"
        if not ((graph / "HCLr.fst").is_file() and (graph / "Gr.fst").is_file()):
            raise RecognitionError(
                f"The Vosk model in {model_dir} has a fixed graph, so it cannot take BTUF's grammar and would "
                "hear any words at all. Use a model with a dynamic graph (graph/HCLr.fst and graph/Gr.fst), "
                "such as the 'small' or '-lgraph' models."
            )
        try:
            import vosk
        except ImportError:
            raise RecognitionError("Vosk is not installed (pip install vosk).") from None
        vosk.SetLogLevel(-1)
        self._vosk = vosk
        self.model = vosk.Model(str(model_dir))
        words = sorted({w for phrase in phrases for w in phrase.split()})
        self.unknown_words = [w for w in words if self.model.vosk_model_find_word(w) < 0]
        unknown = set(self.unknown_words)
        self.phrases = [p for p in phrases if not unknown.intersection(p.split())]
        if not self.phrases:
            raise RecognitionError(f"The Vosk model in {model_dir} knows none of the words of the grammar.")
        self.has_unk = self.model.vosk_model_find_word("[unk]") >= 0
        self.grammar = json.dumps(self.phrases + (["[unk]"] if self.has_unk else []), ensure_ascii=False)

    def stream(self):
        recognizer = self._vosk.KaldiRecognizer(self.model, 16000, self.grammar)
        recognizer.SetWords(True)
        return recognizer

    def recognise(self, audio: Audio, on_partial=None) -> Hypothesis:
        """Decode one utterance in microphone-sized chunks; `on_partial(text)` hears the partial results.

        It is given the utterance once it has ended, so all of the decoding counts as latency.
        """
        recognizer = self.stream()
        data = audio.to_bytes()
        pieces: list[dict] = []
        step = self.CHUNK * 2
        last = max(0, (len(data) - 1) // step * step)
        for start in range(0, last, step):
            if recognizer.AcceptWaveform(data[start:start + step]):
                pieces.append(json.loads(recognizer.Result()))
            elif on_partial is not None:
                on_partial(json.loads(recognizer.PartialResult()).get("partial", ""))
        if recognizer.AcceptWaveform(data[last:]):
            pieces.append(json.loads(recognizer.Result()))
        pieces.append(json.loads(recognizer.FinalResult()))
        words = [w for piece in pieces for w in piece.get("result", [])]
        text = " ".join(w["word"] for w in words)
        if not words:
            return Hypothesis("", 0.0)
        confidence = min(float(w.get("conf", 0.0)) for w in words)
        if any(w["word"] == "[unk]" for w in words):
            confidence = 0.0  # out-of-grammar speech
        return Hypothesis(text, confidence)


NOT_PHONES = {"SIL", "+NSN+", "+SPN+", "(NULL)"}  # silence and noise in the phone loop's output
_DICTIONARY: dict[str, list[str]] | None = None


def _dictionary() -> dict[str, list[str]]:
    """PocketSphinx's pronouncing dictionary: each word's first pronunciation."""
    global _DICTIONARY
    if _DICTIONARY is None:
        from pocketsphinx import get_model_path

        path = Path(get_model_path()) / "en-us" / "cmudict-en-us.dict"
        _DICTIONARY = {}
        with open(path, encoding="utf-8", errors="replace") as handle:
            for line in handle:
                word, *phones = line.split()
                _DICTIONARY.setdefault(word, phones)
    return _DICTIONARY


def _in_dictionary(word: str) -> bool:
    return word in _dictionary()


def _pronunciation(word: str) -> list[str]:
    return _dictionary().get(word, [])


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


def make_recognizer(asr: str, understanding, vosk_model: str | None = None) -> Recognizer:
    """The recogniser a command line asked for: "pocketsphinx" (built in) or "vosk" (needs a model)."""
    if asr == "pocketsphinx":
        return PocketSphinxRecognizer(understanding.grammar)
    if asr == "vosk":
        return VoskRecognizer(vosk_model_dir(vosk_model), understanding.grammar.sentences())
    raise RecognitionError(f"There is no recogniser called '{asr}'; choose pocketsphinx or vosk.")
