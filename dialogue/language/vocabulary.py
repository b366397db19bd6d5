"""The grammar's slots, and filling them from the skill registry and the tree store.

A slot is a rule the grammar source leaves open (`<action>`, `<number>`, ...):
a closed list of phrases (`Slot`), any few words (`FreeSlot`, a tree's name
when typed) or numbers (`NumberSlot`). Everything a person can name comes
from `slots_for`: the spoken names of skills (skills/library.yaml), their
negations ("the obstacle is not removed"), the names of the checks that
chains make ("the obstacle check"), and saved tree names. A skill
registered at run time is in the next grammar built.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Iterable, Iterator, Sequence

from btuf.registry import SkillRegistry

from .text import NUMBER_WORDS, ORDINAL_WORDS, number_value

__all__ = ["Slot", "FreeSlot", "NumberSlot", "slots_for", "without_article"]


@dataclass
class Slot:
    """A closed list of phrases, each with the value it stands for (a skill id, say)."""

    phrases: Sequence[tuple[str, object]]
    _by_first: dict[str, list[tuple[tuple[str, ...], object]]] = field(default_factory=dict, init=False)

    def __post_init__(self) -> None:
        for phrase, value in self.phrases:
            words = tuple(phrase.split())
            if words:
                self._by_first.setdefault(words[0], []).append((words, value))
        for options in self._by_first.values():
            options.sort(key=lambda option: -len(option[0]))  # longest first

    def match(self, tokens: Sequence[str], pos: int) -> Iterator[tuple[int, object]]:
        if pos >= len(tokens):
            return
        for words, value in self._by_first.get(tokens[pos], ()):
            end = pos + len(words)
            if tuple(tokens[pos:end]) == words:
                yield end, value

    def words(self) -> set[str]:
        return {w for phrase, _ in self.phrases for w in phrase.split()}

    def first_words(self) -> set[str]:
        """The words a phrase of this slot can begin with (the parser skips the slot for any other)."""
        return set(self._by_first)

    def sentences(self) -> list[str]:
        return [phrase for phrase, _ in self.phrases]


@dataclass
class FreeSlot:
    """Any few words (a tree's name when typed); `examples` stand in for it when spoken."""

    examples: Sequence[str] = ()
    longest: int = 8

    def match(self, tokens: Sequence[str], pos: int) -> Iterator[tuple[int, object]]:
        for end in range(pos + 1, min(len(tokens), pos + self.longest) + 1):  # shortest first
            yield end, " ".join(tokens[pos:end])

    def words(self) -> set[str]:
        return {w for phrase in self.examples for w in phrase.split()}

    def sentences(self) -> list[str]:
        return list(self.examples)


_DOTTED = re.compile(r"^\d{1,3}(\.\d{1,3})*$")


@dataclass
class NumberSlot:
    """Numbers in digits or words; "2.1" and "two point one" are the step inside step 2."""

    ordinal: bool = False

    def match(self, tokens: Sequence[str], pos: int) -> Iterator[tuple[int, object]]:
        if pos >= len(tokens):
            return
        token = tokens[pos]
        if not self.ordinal and _DOTTED.match(token) and "." in token:
            yield pos + 1, tuple(int(p) for p in token.split("."))
            return
        first = number_value(token, self.ordinal)
        if first is None:
            return
        if not self.ordinal:
            path, end = [first], pos + 1
            while end + 1 < len(tokens) and tokens[end] == "point" and number_value(tokens[end + 1]) is not None:
                path.append(number_value(tokens[end + 1]))
                end += 2
            if len(path) > 1:
                yield end, tuple(path)
        yield pos + 1, (first,)

    def words(self) -> set[str]:
        return set(ORDINAL_WORDS if self.ordinal else NUMBER_WORDS) | (set() if self.ordinal else {"point"})

    def sentences(self) -> list[str]:
        table = ORDINAL_WORDS if self.ordinal else NUMBER_WORDS
        return [w for w, n in table.items() if n <= 10]


ARTICLES = ("the ", "a ", "an ")
SPOKEN_NAMES = ("pick and place", "pick inspect place", "pick inspect place with obstacle", "my task")


def without_article(phrase: str) -> str:
    """ "the reach object" -> "reach object" (lower case, spaces tidied)."""
    phrase = " ".join(phrase.lower().split())
    for article in ARTICLES:
        if phrase.startswith(article):
            return phrase[len(article):]
    return phrase


def _negations(phrase: str) -> list[str]:
    """ "obstacle is removed" -> "obstacle is not removed"; "object reached" -> "object not reached"."""
    words = phrase.split()
    if "is" in words:
        i = words.index("is")
        return [" ".join(words[: i + 1] + ["not"] + words[i + 1:])]
    if len(words) >= 2:
        return [" ".join(words[:-1] + ["not"] + words[-1:]), " ".join(words[:-1] + ["is", "not"] + words[-1:])]
    return [f"not {phrase}"]


def _checks(phrase: str) -> list[str]:
    """ "obstacle removed" -> "obstacle removed check", "obstacle check"."""
    words = phrase.split()
    found = [f"{phrase} check"]
    if len(words) >= 2 and words[0] not in ("is",):
        found.append(f"{words[0]} check")
    return found


def slots_for(registry: SkillRegistry, tree_names: Iterable[str] = ()) -> dict[str, Slot | FreeSlot | NumberSlot]:
    """Every slot of grammars/btuf.jsgf, filled from `registry` and the saved trees' names."""
    actions, conditions, negated, checks = [], [], [], []
    for spec in registry:
        names = {without_article(n) for n in (spec.name, *spec.spoken)}
        for name in sorted(names, key=len, reverse=True):
            if spec.kind.value == "action":
                actions.append((name, spec.id))
            else:
                conditions.append((name, spec.id))
                negated.extend((n, spec.id) for n in _negations(name))
                checks.extend((c, spec.id) for c in _checks(name))
    # A short check name shared by several conditions ("object check") names none of them.
    counts: dict[str, set[str]] = {}
    for phrase, skill in checks:
        counts.setdefault(phrase, set()).add(skill)
    checks = [(p, s) for p, s in dict.fromkeys(checks) if len(counts[p]) == 1]
    # Typed names can be any words; spoken ones must be in the grammar: the saved names, plus a few
    # for the thesis's tasks so a first tree can be named by voice.
    examples = sorted({without_article(n) for n in (*tree_names, *SPOKEN_NAMES)})
    return {
        "action": Slot(list(dict.fromkeys(actions))),
        "condition": Slot(list(dict.fromkeys(conditions))),
        "negated": Slot(list(dict.fromkeys(negated))),
        "check": Slot(checks),
        "number": NumberSlot(),
        "ordinal": NumberSlot(ordinal=True),
        "tree_name": FreeSlot(examples),
    }
