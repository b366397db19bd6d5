"""Speech recognition behind one small protocol, constrained by the grammar source.

`Recognizer.stream()` decodes one utterance while it is spoken (`feed`
samples as they come, `finish` when it has ended); `Recognizer.recognise(audio)`
does the same for a whole recording. Either gives a `Hypothesis`: the words
heard, a confidence, and alternatives. The PocketSphinx backend decodes with the JSGF
that `dialogue.language.grammar` writes, so what it hears is always a sentence of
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
(see `PocketSphinxRecognizer._hypothesis`); tests/benchmarks/bench_speech.py
measures what the thresholds in `dialogue.speech.listening` do with it.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import numpy as np
from rapidfuzz.distance import Levenshtein

from ..errors import SpeechError

from .audio import RATE, Audio
from .cleaning import SpeechCleaner
from ..language.grammar import Grammar

__all__ = ["Hypothesis", "Stream", "Recognizer", "RecognitionError", "PocketSphinxRecognizer", "VoskRecognizer", "vosk_model_dir",
           "make_recognizer", "speaker_model_for", "bundled_models", "dictionary_path", "in_dictionary", "pronunciation"]


class RecognitionError(SpeechError):
    """A recogniser that cannot start or decode, said in words."""


@dataclass(frozen=True)
class Hypothesis:
    text: str
    confidence: float
    alternatives: tuple[str, ...] = field(default_factory=tuple)
    # How well the words heard match the sounds heard with no grammar at all (0 to 1), where the
    # recogniser can tell: speech that is not a command fits the grammar's words badly.
    fit: float | None = None
    # How much better the sounds are explained by free phones than by the words heard: the acoustic
    # log likelihood per second the phone loop gains (near 0 when the words are what was said).
    gap: float | None = None
    # Heard with a model adapted to the speaker (`dialogue.speech.adaptation`), whose scores are the
    # speaker's own, so `dialogue.speech.listening` also reads the gap.
    adapted: bool = False


class Stream(Protocol):
    """One utterance, decoded as it is spoken."""

    def feed(self, samples: np.ndarray) -> None: ...

    def finish(self) -> Hypothesis: ...


class Recognizer(Protocol):
    def stream(self, on_partial=None) -> Stream: ...

    def recognise(self, audio: Audio) -> Hypothesis: ...


# Where the cepstral mean starts. PocketSphinx's own start (40,3,-1,0,...) is far from speech at a
# usual level (about -22 dBFS), so a new session's first commands were heard as nothing. This is
# where the mean settled after the tuning voices' commands and room talk, clean and in noise
# (tests/benchmarks/tune_speech_rejection.py prints it); the benchmark's voices are not among them.
# It goes on following the speaker from here.
CMN_START = "64.36,-5.78,-4.85,7.34,-3.98,-1.82,3.67,-9.07,-7.36,-4.61,-1.96,-0.03,-9.81"

# Politeness around commands is fine to type but makes the search space of speech much bigger:
# leaving it out of the speech grammar made decoding ten times faster in a first measurement.
SPEECH_LEAVE_OUT = ("opener", "closer", "joiner")


class _Blocks:
    """Audio handed to a decoder in blocks of BLOCK samples, whatever size it came in, so what is
    heard never depends on how it was cut. A stream says what one block does (`_block`)."""

    BLOCK = 1600  # 100 ms

    _pending = b""

    def _push(self, data: bytes) -> None:
        self._pending += data
        step = self.BLOCK * 2
        while len(self._pending) >= step:
            block, self._pending = self._pending[:step], self._pending[step:]
            self._block(block)

    def _flush(self) -> None:
        if self._pending:
            block, self._pending = self._pending, b""
            self._block(block)

    def _block(self, block: bytes) -> None:
        raise NotImplementedError


class _WholeRecordings:
    """`recognise(audio)` for a recogniser with streams: the whole recording fed as one piece."""

    def recognise(self, audio: Audio, on_partial=None) -> Hypothesis:
        """One whole utterance, decoded exactly as a stream of the same samples would be."""
        stream = self.stream(on_partial)
        stream.feed(audio.samples)
        return stream.finish()


class PocketSphinxRecognizer(_WholeRecordings):
    """PocketSphinx with its bundled US English model, constrained by the grammar's JSGF.

    `model` is a speaker's adapted model folder (`dialogue.speech.adaptation`), used by both decoders.
    """

    def __init__(self, grammar: Grammar, model: str | os.PathLike[str] | None = None) -> None:
        try:
            from pocketsphinx import Decoder
        except ImportError:
            raise RecognitionError("PocketSphinx is not installed (pip install pocketsphinx).") from None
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
            self.decoder = Decoder(jsgf=handle.name, loglevel="FATAL", bestpath=False, cmninit=CMN_START, **acoustic)
            # The garbage path: the same audio decoded as free phones (PocketSphinx's phone bigram), to
            # see whether the grammar's words are what was said or only the nearest sentence to it.
            # The weights were chosen on voices and sentences the benchmark does not use.
            phones = bundled_models() / "en-us-phone.lm.bin"
            self.phone_loop = Decoder(allphone=str(phones), loglevel="FATAL", bestpath=False, lw=2.0, beam=1e-20, pbeam=1e-20,
                                      **acoustic)
        except RuntimeError as exc:
            what = f"the model in {model}" if model is not None else "the grammar"
            raise RecognitionError(f"PocketSphinx could not start with {what}: {exc}") from None
        finally:
            Path(handle.name).unlink(missing_ok=True)
        self.adapted = model is not None
        self.utterances = 0  # streams started, for telling a session that is still settling

    # How far the cepstral mean's energy term may move in one utterance before it is decoded again.
    # A new voice, microphone or room moves it by 3 to 10 at first (the first "run it" of a session
    # was heard as nothing), and by under 1 once it has settled.
    CMN_SETTLED = 1.5
    # Only a session's first utterances are decoded again. Later, in noise, the mean moves with the
    # noise, not the voice: on the tuning set in babble at 5 dB, 7 of 124 commands took a second
    # pass and none more was heard right.
    SETTLING_UTTERANCES = 3

    def stream(self, on_partial=None) -> "PocketSphinxStream":
        """Start an utterance: feed it samples as they come, `finish()` when it has ended."""
        return PocketSphinxStream(self, on_partial)

    def _hypothesis(self, hyp) -> Hypothesis:
        if hyp is None or not hyp.hypstr:
            return Hypothesis("", 0.0)
        # The best path's score as a probability. It is not calibrated: it falls with length, so long
        # commands tend to be asked about, which is the safe side (normalised per word, it let 20% of
        # out-of-grammar sentences through as edits). The lattice posterior `hyp.prob` was worse (about
        # 0.01 for everything). tests/benchmarks/bench_speech.py measures what the thresholds do with it.
        confidence, fit = min(1.0, max(0.0, float(hyp.best_score))), self._fit(hyp.hypstr)
        return Hypothesis(hyp.hypstr, confidence, fit=fit, gap=self._gap(), adapted=self.adapted)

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


class PocketSphinxStream(_Blocks):
    """One utterance being decoded while it is spoken: cleaned, then fed to both decoders in blocks.

    The cleaner (`dialogue.speech.cleaning`) learns the room and the voice from the
    first second and cleans the rest as it comes, so when the utterance ends
    only its last block and the decoders' final step are left to do.

    PocketSphinx follows the speaker's cepstral mean from utterance to
    utterance. While it is still settling (the first utterances of a
    session, with a new voice, microphone or room), an utterance heard as
    nothing is decoded a second time with the mean it has just learned.
    """

    def __init__(self, recognizer: PocketSphinxRecognizer, on_partial=None) -> None:
        self.recognizer = recognizer
        self.on_partial = on_partial
        self.cleaner = SpeechCleaner()
        self.energy = recognizer._mean_energy()
        self.settling = recognizer.utterances < recognizer.SETTLING_UTTERANCES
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
        # Only an utterance heard as nothing: decoding again whatever was heard unsurely made 14 of
        # the tuning set's 124 commands in babble at 10 dB take two passes, for no more heard right.
        heard_nothing = hyp is None or not hyp.hypstr
        if self.settling and heard_nothing and abs(recognizer._mean_energy() - self.energy) > recognizer.CMN_SETTLED:
            recognizer._start()
            self.on_partial = None  # the second pass is not heard as it goes
            self._push(b"".join(self._cleaned))
            self._flush()
            hyp = recognizer._end()
        return recognizer._hypothesis(hyp)


def vosk_model_dir(given: str | os.PathLike[str] | None = None) -> Path:
    """The Vosk model to use: `given`, else $BTUF_VOSK_MODEL."""
    chosen = given or os.environ.get("BTUF_VOSK_MODEL")
    if not chosen:
        raise RecognitionError(
            "Vosk needs a model: give --vosk-model DIR or set BTUF_VOSK_MODEL. English models with a "
            "dynamic graph (for example vosk-model-small-en-us-0.15) are at https://alphacephei.com/vosk/models."
        )
    return Path(chosen)


class VoskRecognizer(_WholeRecordings):
    """Vosk (Kaldi) with a runtime phrase list. `phrases` are the sentences it should expect."""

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

    def stream(self, on_partial=None) -> "VoskStream":
        """Start an utterance: feed it samples as they come, `finish()` when it has ended."""
        return VoskStream(self, on_partial)


class VoskStream(_Blocks):
    """One utterance being decoded by Vosk while it is spoken, in blocks of 100 ms."""

    def __init__(self, recognizer: VoskRecognizer, on_partial=None) -> None:
        self.kaldi = recognizer._vosk.KaldiRecognizer(recognizer.model, RATE, recognizer.grammar)
        self.kaldi.SetWords(True)
        self.on_partial = on_partial
        self._pieces: list[dict] = []

    def feed(self, samples: np.ndarray) -> None:
        self._push(samples.astype("<i2").tobytes())

    def _block(self, block: bytes) -> None:
        if self.kaldi.AcceptWaveform(block):
            self._pieces.append(json.loads(self.kaldi.Result()))
        elif self.on_partial is not None:
            self.on_partial(json.loads(self.kaldi.PartialResult()).get("partial", ""))

    def finish(self) -> Hypothesis:
        self._flush()
        self._pieces.append(json.loads(self.kaldi.FinalResult()))
        words = [w for piece in self._pieces for w in piece.get("result", [])]
        if not words:
            return Hypothesis("", 0.0)
        confidence = min(float(w.get("conf", 0.0)) for w in words)
        if any(w["word"] == "[unk]" for w in words):
            confidence = 0.0  # out-of-grammar speech
        return Hypothesis(" ".join(w["word"] for w in words), confidence)


NOT_PHONES = {"SIL", "+NSN+", "+SPN+", "(NULL)"}  # silence and noise in the phone loop's output
_DICTIONARY: dict[str, list[str]] | None = None


def _dictionary() -> dict[str, list[str]]:
    """PocketSphinx's pronouncing dictionary: each word's first pronunciation."""
    global _DICTIONARY
    if _DICTIONARY is None:
        path = dictionary_path()
        _DICTIONARY = {}
        with open(path, encoding="utf-8", errors="replace") as handle:
            for line in handle:
                word, *phones = line.split()
                _DICTIONARY.setdefault(word, phones)
    return _DICTIONARY


def bundled_models() -> Path:
    """Where PocketSphinx's wheel keeps its US English model (en-us/), dictionary and phone model."""
    from pocketsphinx import get_model_path

    return Path(get_model_path()) / "en-us"


def dictionary_path() -> Path:
    return bundled_models() / "cmudict-en-us.dict"


def in_dictionary(word: str) -> bool:
    return word in _dictionary()


def pronunciation(word: str) -> list[str]:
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


def speaker_model_for(asr: str, speaker: str | None) -> Path | None:
    """The adapted model folder of the enrolled `speaker` (`btuf enrol`), checked to be usable by `asr`; None for none.

    Callers that build their recogniser late (a microphone that opens later, a transcript's first
    audio line) call this first, so a wrong name is said at once.
    """
    if speaker is None:
        return None
    if asr != "pocketsphinx":
        raise RecognitionError("Speaker profiles adapt PocketSphinx's model; Vosk cannot use them.")
    from .adaptation import speaker_model

    return speaker_model(speaker)


def make_recognizer(asr: str, understanding, vosk_model: str | None = None, speaker: str | None = None) -> Recognizer:
    """The recogniser a command line asked for: "pocketsphinx" (built in) or "vosk" (needs a model).

    `speaker` names an enrolled speaker (`btuf enrol`), whose adapted model PocketSphinx uses.
    """
    model = speaker_model_for(asr, speaker)
    if asr == "pocketsphinx":
        return PocketSphinxRecognizer(understanding.grammar, model)
    if asr == "vosk":
        return VoskRecognizer(vosk_model_dir(vosk_model), understanding.grammar.sentences())
    raise RecognitionError(f"There is no recogniser called '{asr}'; choose pocketsphinx or vosk.")
