"""Choosing a recogniser by name (`make_recognizer`), and the names imported from here before the split.

The protocol is in `recogniser`, the engines in `pocketsphinx_engine` and
`vosk_engine`, the bundled model and dictionary in `models`, and speaker
profiles in `profiles`. The command line still imports `speaker_model_for`
from here, so it is kept under that name; new code imports
`profiles.profile_model_for`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .pocketsphinx_engine import PocketSphinxRecognizer
from .profiles import profile_model_for
from .recogniser import Recognizer, RecognitionError
from .thresholds import Thresholds
from .vosk_engine import VoskRecognizer, vosk_model_dir

if TYPE_CHECKING:
    from ..language.understanding import Understanding

__all__ = ["make_recognizer", "speaker_model_for"]

speaker_model_for = profile_model_for  # the command line's name for it (btuf_cli)


def make_recognizer(asr: str, understanding: Understanding, vosk_model: str | None = None, speaker: str | None = None,
                    thresholds: Thresholds = Thresholds()) -> Recognizer:
    """The recogniser a command line asked for: "pocketsphinx" (built in) or "vosk" (needs a model).

    `speaker` names an enrolled speaker (`btuf enrol`), whose adapted model PocketSphinx uses.
    """
    model = profile_model_for(asr, speaker)
    if asr == "pocketsphinx":
        return PocketSphinxRecognizer(understanding.grammar, model, thresholds)
    if asr == "vosk":
        return VoskRecognizer(vosk_model_dir(vosk_model), understanding.grammar.sentences())
    raise RecognitionError(f"There is no recogniser called '{asr}'; choose pocketsphinx or vosk.")
