"""Choosing a recogniser by name (`make_recognizer`, `default_engine`), and the names imported from here before the split.

The protocol is in `recogniser`, the engines in `whisper_engine`,
`pocketsphinx_engine` and `vosk_engine`, the bundled model and dictionary in
`models`, and speaker profiles in `profiles`. The command line still imports
`speaker_model_for` from here, so it is kept under that name; new code
imports `profiles.profile_model_for`.

The default ("auto") is Whisper when it is installed, since it measured best
on the engines benchmark (docs/tuning_whisper.md); PocketSphinx when Whisper
cannot load, and always for an enrolled speaker, whose adapted model is
PocketSphinx's.
"""

from __future__ import annotations

import importlib.util
from typing import TYPE_CHECKING, Callable

from .pocketsphinx_engine import PocketSphinxRecognizer
from .profiles import profile_model_for
from .recogniser import Recognizer, RecognitionError
from .thresholds import Thresholds
from .vosk_engine import VoskRecognizer, vosk_model_dir

if TYPE_CHECKING:
    from ..language.understanding import Understanding

__all__ = ["make_recognizer", "speaker_model_for", "default_engine", "ENGINES"]

ENGINES = ("auto", "whisper", "pocketsphinx", "vosk")

speaker_model_for = profile_model_for  # the command line's name for it (btuf_cli)


def default_engine(speaker: str | None = None) -> str:
    """The engine "auto" stands for: whisper when its packages are installed (and no enrolled speaker), else pocketsphinx."""
    if speaker is None and all(importlib.util.find_spec(name) for name in ("ctranslate2", "faster_whisper")):
        return "whisper"
    return "pocketsphinx"


def make_recognizer(asr: str, understanding: Understanding, vosk_model: str | None = None, speaker: str | None = None,
                    thresholds: Thresholds = Thresholds(), whisper_model: str | None = None,
                    note: Callable[[str], None] | None = None) -> Recognizer:
    """The recogniser a command line asked for: "auto", "whisper", "pocketsphinx" (built in) or "vosk" (needs a model).

    `speaker` names an enrolled speaker (`btuf enrol`), whose adapted model PocketSphinx uses, so it
    means PocketSphinx. "auto" falls back to PocketSphinx when Whisper cannot load, and says why to
    `note`; "whisper" asked for by name raises the reason instead.
    """
    chosen = default_engine(speaker) if asr == "auto" else asr
    if chosen == "whisper":
        if speaker is not None:
            raise RecognitionError("An enrolled speaker is heard with PocketSphinx; give --asr pocketsphinx (or leave --asr out).")
        from .whisper_engine import WhisperRecognizer

        try:
            return WhisperRecognizer(understanding.grammar, whisper_model, thresholds=thresholds)
        except RecognitionError as error:
            if asr != "auto":
                raise
            if note is not None:
                note(f"{error.message} Listening with PocketSphinx instead.")
            chosen = "pocketsphinx"
    model = profile_model_for(chosen, speaker)
    if chosen == "pocketsphinx":
        return PocketSphinxRecognizer(understanding.grammar, model, thresholds)
    if chosen == "vosk":
        return VoskRecognizer(vosk_model_dir(vosk_model), understanding.grammar.sentences())
    raise RecognitionError(f"There is no recogniser called '{asr}'; choose whisper, pocketsphinx or vosk.")
