"""Vosk (Kaldi) behind the recogniser protocol, with the grammar's phrase list at run time.

The Vosk backend takes the grammar's phrase list (with ``[unk]`` when the
model has it) through ``KaldiRecognizer(model, rate, grammar)``. Only models
with a dynamic graph (``graph/HCLr.fst`` and ``graph/Gr.fst``) honour a
runtime grammar; a model with a fixed ``HCLG.fst`` would silently decode
its whole vocabulary, so it is refused. Words the model does not know are
listed when it starts, and the phrases that use them are left out.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from .audio import RATE
from .recogniser import BlockFeeder, Hypothesis, OnPartial, RecognitionError, WholeRecordings

__all__ = ["VoskRecognizer", "VoskStream", "vosk_model_dir"]


def vosk_model_dir(given: str | os.PathLike[str] | None = None) -> Path:
    """The Vosk model to use: `given`, else $BTUF_VOSK_MODEL."""
    chosen = given or os.environ.get("BTUF_VOSK_MODEL")
    if not chosen:
        raise RecognitionError(
            "Vosk needs a model: give --vosk-model DIR or set BTUF_VOSK_MODEL. English models with a "
            "dynamic graph (for example vosk-model-small-en-us-0.15) are at https://alphacephei.com/vosk/models."
        )
    return Path(chosen)


class VoskRecognizer(WholeRecordings):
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
        try:
            self.model = vosk.Model(str(model_dir))
        except Exception as exc:  # Vosk says only "Failed to create a model" for a damaged folder
            raise RecognitionError(f"Vosk could not load the model in {model_dir} ({exc}).") from None
        words = sorted({w for phrase in phrases for w in phrase.split()})
        self.unknown_words = [w for w in words if self.model.vosk_model_find_word(w) < 0]
        unknown = set(self.unknown_words)
        self.phrases = [p for p in phrases if not unknown.intersection(p.split())]
        if not self.phrases:
            raise RecognitionError(f"The Vosk model in {model_dir} knows none of the words of the grammar.")
        self.has_unk = self.model.vosk_model_find_word("[unk]") >= 0
        self.grammar = json.dumps(self.phrases + (["[unk]"] if self.has_unk else []), ensure_ascii=False)

    def stream(self, on_partial: OnPartial | None = None) -> "VoskStream":
        """Start an utterance: feed it samples as they come, `finish()` when it has ended."""
        return VoskStream(self, on_partial)


class VoskStream(BlockFeeder):
    """One utterance being decoded by Vosk while it is spoken, in blocks of 100 ms."""

    def __init__(self, recognizer: VoskRecognizer, on_partial: OnPartial | None = None) -> None:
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
