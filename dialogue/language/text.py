"""Words as the parser sees them: `normalise` and the number words.

Typed and recognised lines both pass through `normalise` before parsing, and
the grammar's number slots read digits and the words below. Kept apart from
the grammar so the interpreter and the slots share one table of numbers.
"""

from __future__ import annotations

import re

__all__ = ["normalise", "number_value", "NUMBER_WORDS", "ORDINAL_WORDS", "COUNT_WORDS"]

NUMBER_WORDS: dict[str, int] = {
    "one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7, "eight": 8, "nine": 9,
    "ten": 10, "eleven": 11, "twelve": 12, "thirteen": 13, "fourteen": 14, "fifteen": 15, "sixteen": 16,
    "seventeen": 17, "eighteen": 18, "nineteen": 19, "twenty": 20,
}
ORDINAL_WORDS: dict[str, int] = {
    "first": 1, "second": 2, "third": 3, "fourth": 4, "fifth": 5, "sixth": 6, "seventh": 7, "eighth": 8,
    "ninth": 9, "tenth": 10, "eleventh": 11, "twelfth": 12,
}
COUNT_WORDS: dict[str, int] = {"once": 1, "twice": 2}  # "undo twice"

_ORDINAL_DIGITS = re.compile(r"^(\d{1,3})(st|nd|rd|th)$")
_CONTRACTIONS = {"it": "it is", "that": "that is", "what": "what is", "let": "let us"}


def number_value(token: str, ordinal: bool = False) -> int | None:
    """The number one token stands for ("3", "three"; "3rd", "third" when `ordinal`), or None."""
    if ordinal:
        found = _ORDINAL_DIGITS.match(token)
        return int(found.group(1)) if found else ORDINAL_WORDS.get(token)
    if token.isdigit() and len(token) <= 3:
        return int(token)
    return NUMBER_WORDS.get(token)


def normalise(text: str) -> list[str]:
    """Lower case words; punctuation dropped, but "2.1" and "it's" kept whole."""
    text = text.lower().replace("’", "'")
    text = re.sub(r"(?<!\d)\.|\.(?!\d)", " ", text)
    text = re.sub(r"[^a-z0-9.' ]+", " ", text)
    text = re.sub(r"\b(it|that|what|let)'s\b", lambda m: _CONTRACTIONS[m.group(1)], text)
    text = text.replace("'", "")
    return text.split()
