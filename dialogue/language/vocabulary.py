"""The grammar's slots, filled from the skill registry and the tree store.

Everything a person can name comes from here: the spoken names of skills
(skills/library.yaml), their negations ("the obstacle is not removed"), the
names of the checks that chains make ("the obstacle check"), and saved tree
names. A skill registered at run time is in the next grammar built.
"""

from __future__ import annotations

from typing import Iterable

from btuf.registry import SkillRegistry

from .grammar import FreeSlot, NumberSlot, Slot

__all__ = ["slots_for", "without_article"]

ARTICLES = ("the ", "a ", "an ")
SPOKEN_NAMES = ("pick and place", "pick inspect place", "pick inspect place with obstacle", "my task")


def without_article(phrase: str) -> str:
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


def slots_for(registry: SkillRegistry, tree_names: Iterable[str] = ()) -> dict[str, object]:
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
