"""Names people give, made safe: session names that stay names, text safe to print.

A session name becomes a folder inside the sessions folder, so it must never
be a path (`../../x`, `/etc`) or nothing at all (``). Names and labels come from people and from
files other people wrote, so before they reach a terminal their control
characters and escape sequences are taken out: a tree called "\\x1b[2J" must
not clear the operator's screen.
"""

from __future__ import annotations

import os
import re
import unicodedata
from pathlib import Path

from .errors import InvalidName
from .model import MAX_NAME_LENGTH

__all__ = ["MAX_SESSION_NAME", "session_name", "session_folder", "printable"]

MAX_SESSION_NAME = MAX_NAME_LENGTH

# CSI (ESC [ ... final), OSC (ESC ] ... BEL or ESC \\), and two-byte ESC sequences.
_ANSI = re.compile(r"\x1b\[[0-?]*[ -/]*[@-~]|\x1b\][^\x07\x1b]*(?:\x07|\x1b\\)?|\x1b[@-Z\\-_]|\x9b[0-?]*[ -/]*[@-~]")
# Bidirectional overrides and isolates can make a name display as something else.
_BIDI = dict.fromkeys(map(ord, "\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069\u200e\u200f"))


def session_name(text: str) -> str:
    """`text` if it can name a session folder; otherwise `InvalidName` says why.

    A session name is a name, not a path: not empty, no / or \\, not . or ..
    nor containing .., no control characters, at most 100 characters.
    """
    if not isinstance(text, str) or not text.strip():
        raise InvalidName("A session needs a name.", str(text))
    if len(text) > MAX_SESSION_NAME:
        raise InvalidName(
            f"That session name is {len(text)} characters long; a session name is at most {MAX_SESSION_NAME}.",
            printable(text[:MAX_SESSION_NAME]),
        )
    separators = {"/", "\\", os.sep, os.altsep or "/"}
    if any(sep in text for sep in separators) or ".." in text or text.strip() == ".":
        raise InvalidName(
            f"'{printable(text)}' is a path; a session name is a plain name without /, \\ or '..', "
            "for example 'monday'.",
            printable(text),
        )
    if printable(text) != text or "\x00" in text:
        raise InvalidName("A session name cannot hold control characters.", printable(text))
    return text


def session_folder(sessions: str | os.PathLike[str], text: str) -> Path:
    """The folder of session `text` inside `sessions`, refusing anything that is not a name."""
    root = Path(sessions)
    folder = root / session_name(text)
    # Belt and braces: whatever the platform's path rules, it stays one level inside.
    if folder.parent != root:
        raise InvalidName(f"'{printable(text)}' is not a plain session name.", printable(text))
    return folder


def printable(text: object) -> str:
    """`text` without escape sequences, control or bidi-override characters, ready to print.

    Newlines and tabs become spaces (a name is one line); lone surrogates
    become U+FFFD so printing never fails on them.
    """
    text = str(text)
    text = _ANSI.sub("", text)
    text = text.translate(_BIDI)
    out = []
    for ch in text:
        if ch in "\t\n\r":
            out.append(" ")
        elif unicodedata.category(ch) == "Cc":
            continue
        elif "\ud800" <= ch <= "\udfff":
            out.append("\ufffd")
        else:
            out.append(ch)
    return "".join(out)
