"""How the clauses of a line stand together: "if the box is in the way, | push it aside" is one check.

`clause_kind` says what one clause is on its own (a command, content, a
check waiting for its action, only a position, "if not, ..." referring
back); `merge_clauses` joins those that only make sense together.
"""

from __future__ import annotations

from .frames import CHECK_HEADS, GOAL_WORDS, failing, is_goal
from .places import find_position

__all__ = ["clause_kind", "merge_clauses", "states_goal"]


def clause_kind(reader, words: list[str], saved) -> str:
    """How a clause stands in its line: "command", "content", "check" (a condition waiting for its
    action), "position" (only says where), "back" ("if not, ..." refers to the clause before) or "empty"."""
    if words and (words[0] in ("otherwise", "else") or tuple(words[:2]) in (("if", "not"), ("if", "no"), ("if", "so"),
                                                                             ("and", "if"), ("if", "it"), ("if", "that"))):
        m = reader.lexicons.read(words)
        if not m.conditions:
            return "back"
    if reader.session.command(words, saved) is not None:
        return "command"
    m = reader.lexicons.read(words)
    if not m.actions and not m.conditions:
        return "empty"
    _, said_at, _, anchors = find_position(words, m)
    free = [k for k in range(len(m.actions)) if k not in anchors]
    if words[0] in ("after", "then", "afterwards", "next") and len(m.actions) == 1 and not _said_done(words):
        return "content"  # "after, take it": the next step
    if said_at and not free and words[0] in ("after", "once", "before", "between"):
        return "position"  # "after grabbing it,", "once it has reached the cup,": where the next clause goes
    if m.actions and not free and not m.conditions and said_at:
        return "position"
    if m.conditions and not free and set(words) & (CHECK_HEADS | {"sure"}) and not is_goal(words, m):
        return "check"
    if failing(words, m) and len(free) <= 1 and not set(words) & {"again", "retry"}:
        return "check"  # "if the grasp does not work," waits for what to do then
    return "content"


def _said_done(words: list[str]) -> bool:
    """ "after grabbing it", "after the reach", "after it is lifted": a step done, not an order."""
    return len(words) > 1 and (words[1].endswith(("ing", "ed")) or words[1] in ("the", "it", "you", "its", "that", "this"))


def merge_clauses(reader, clauses: list[list[str]], saved) -> list[list[str]]:
    """Join clauses that only make sense together: "if the box is in the way, | push it aside",
    "before reaching, | check ...", "check the box is gone | and if not | move it", "Goal: | the cup is back"."""
    kinds = [clause_kind(reader, c, saved) for c in clauses]
    merged: list[list[str]] = []
    merged_kinds: list[str] = []
    carry: list[str] = []
    waiting = False  # the last merged clause is a check that still needs its action
    for words, kind in zip(clauses, kinds):
        if kind == "empty" and reader.aside(words) and not set(words) & GOAL_WORDS:
            continue  # "on reflection,", "in that case,": how it is said, not what
        if kind in ("empty", "position"):
            carry += words
            continue
        if kind == "back" and merged:
            merged[-1] = merged[-1] + carry + words
            carry = []
            waiting = merged_kinds[-1] == "check"
            continue
        if waiting and merged and kind == "command" and set(words) & {"again", "retry", "another", "more"} and \
                [i["intent"] for i in reader.session.command(words, saved)[0]] == ["execute"]:
            kind = "content"  # "if it does not grab the cup, | try again": the step again, not a run
        if waiting and merged and kind in ("content", "back"):
            merged[-1] = merged[-1] + carry + words
            carry, waiting = [], False
            continue
        if kind == "content" and merged and merged_kinds[-1] == "content" and _states(reader, words) and \
                states_goal(reader, merged[-1]):
            merged[-1] = merged[-1] + ["and"] + carry + words  # "done when it's been looked at, and then put back"
            carry = []
            continue
        merged.append(carry + words)
        merged_kinds.append(kind)
        carry = []
        waiting = kind == "check"
    if carry:
        if merged:
            merged[-1] = merged[-1] + carry
        else:
            merged.append(carry)
    return merged


_PARTICIPLES = {"put", "set", "held", "taken", "brought", "laid", "done", "got", "gotten", "seen", "lifted", "placed"}


def _states(reader, words: list[str]) -> bool:
    """A clause that only says what has been done ("put back down", "inspected"): a state, not an order."""
    m = reader.lexicons.read(words)
    if not m.actions or m.conditions:
        return False
    return all(words[f.start].endswith("ed") or words[f.start] in _PARTICIPLES for f in m.actions) and \
        not set(words) & {"you", "it"}  # "then lift it" is an order


def states_goal(reader, words: list[str]) -> bool:
    """ "we'll call it a day once the cup is back": a goal, though it holds session words."""
    return is_goal(words, reader.lexicons.read(words))
