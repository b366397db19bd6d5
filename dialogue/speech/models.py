"""The bundled PocketSphinx model and its pronouncing dictionary.

PocketSphinx's wheel ships a US English acoustic model (en-us/), the CMU
dictionary and a phone bigram for the garbage path. The recogniser, the
enrolment (`adaptation`) and the tests find them here, and ask the dictionary
which words it can say and with which phones.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["bundled_models", "dictionary_path", "phone_model_path", "in_dictionary", "pronunciation"]

_DICTIONARY: dict[str, list[str]] | None = None


def bundled_models() -> Path:
    """Where PocketSphinx's wheel keeps its US English model (en-us/), dictionary and phone model."""
    from pocketsphinx import get_model_path

    return Path(get_model_path()) / "en-us"


def dictionary_path() -> Path:
    """The CMU pronouncing dictionary that ships with PocketSphinx."""
    return bundled_models() / "cmudict-en-us.dict"


def phone_model_path() -> Path:
    """The phone bigram the garbage path decodes free phones with."""
    return bundled_models() / "en-us-phone.lm.bin"


def _dictionary() -> dict[str, list[str]]:
    """PocketSphinx's pronouncing dictionary: each word's first pronunciation, read once."""
    global _DICTIONARY
    if _DICTIONARY is None:
        _DICTIONARY = {}
        with open(dictionary_path(), encoding="utf-8", errors="replace") as handle:
            for line in handle:
                word, *phones = line.split()
                _DICTIONARY.setdefault(word, phones)
    return _DICTIONARY


def in_dictionary(word: str) -> bool:
    """Whether PocketSphinx can say `word`."""
    return word in _dictionary()


def pronunciation(word: str) -> list[str]:
    """The phones of `word`'s first pronunciation, or none when the dictionary lacks it."""
    return _dictionary().get(word, [])
