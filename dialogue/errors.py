"""One root error type for the dialogue, with a language and a speech category.

`DialogueError` is a `BTUFError`, so the command line turns every one of them
into one line for the user. Language errors are about words (a grammar that
cannot be read, a phrase too long to take); speech errors are about sound (a
WAV that cannot be read, no microphone, a recogniser that cannot start).
"""

from __future__ import annotations

from btuf import BTUFError

__all__ = ["DialogueError", "LanguageError", "SpeechError"]


class DialogueError(BTUFError):
    """Root of every error the dialogue raises on purpose."""


class LanguageError(DialogueError):
    """Words that cannot be taken: a broken grammar source, an input over its limits."""


class SpeechError(DialogueError):
    """Sound that cannot be heard: audio files, microphones, recognisers, voices."""
