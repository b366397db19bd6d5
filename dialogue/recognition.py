"""Speech recognition behind one small protocol, constrained by the grammar source.

`Recognizer.recognise(audio)` gives a `Hypothesis`: the words heard, a
confidence, and alternatives. The PocketSphinx backend decodes with the JSGF
that `dialogue.grammar` writes, so what it hears is always a sentence of
the grammar (or nothing); words its dictionary lacks are reported when it
starts, never silently dropped.

Still to come (issue 5): the Vosk backend, calibrated confidences, and
confirmations for uncertain commands.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from btuf import BTUFError

from .audio import Audio
from .grammar import Grammar

__all__ = ["Hypothesis", "Recognizer", "RecognitionError", "PocketSphinxRecognizer"]


class RecognitionError(BTUFError):
    """A recogniser that cannot start or decode, said in words."""


@dataclass(frozen=True)
class Hypothesis:
    text: str
    confidence: float
    alternatives: tuple[str, ...] = field(default_factory=tuple)


class Recognizer(Protocol):
    def recognise(self, audio: Audio) -> Hypothesis: ...


class PocketSphinxRecognizer:
    """PocketSphinx with its bundled US English model, constrained by the grammar's JSGF."""

    def __init__(self, grammar: Grammar) -> None:
        try:
            from pocketsphinx import Decoder
        except ImportError:
            raise RecognitionError("PocketSphinx is not installed (pip install pocketsphinx).") from None
        self.unknown_words = sorted(w for w in grammar.words() if not _in_dictionary(w))
        jsgf = grammar.to_jsgf()
        for word in self.unknown_words:  # the decoder refuses a grammar with words it cannot say
            jsgf = _without_word(jsgf, word)
        with tempfile.NamedTemporaryFile("w", suffix=".gram", delete=False) as handle:
            handle.write(jsgf)
        try:
            self.decoder = Decoder(jsgf=handle.name, loglevel="FATAL")
        except RuntimeError as exc:
            raise RecognitionError(f"PocketSphinx could not load the grammar: {exc}") from None
        finally:
            Path(handle.name).unlink(missing_ok=True)

    def recognise(self, audio: Audio) -> Hypothesis:
        self.decoder.start_utt()
        self.decoder.process_raw(audio.to_bytes(), full_utt=True)
        self.decoder.end_utt()
        hyp = self.decoder.hyp()
        if hyp is None or not hyp.hypstr:
            return Hypothesis("", 0.0)
        return Hypothesis(hyp.hypstr, float(hyp.prob))


_DICTIONARY: set[str] | None = None


def _in_dictionary(word: str) -> bool:
    global _DICTIONARY
    if _DICTIONARY is None:
        from pocketsphinx import get_model_path

        path = Path(get_model_path()) / "en-us" / "cmudict-en-us.dict"
        with open(path, encoding="utf-8", errors="replace") as handle:
            _DICTIONARY = {line.split(" ", 1)[0] for line in handle if line.strip()}
    return word in _DICTIONARY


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
