"""The tolerant reading: what an everyday line means when it is not a sentence of the grammar.

People do not speak the grammar. They say "grab it and lift it up", "it's
done when the cup is back on the table", "if the box is in the way, push it
aside first". This reading finds, clause by clause, the skills and
conditions the manifest's lexicon names, and the words that make a goal, a
check, a removal, a move, a position or a session command, and builds the
same intents (DESIGN.md §6) the grammar's interpreter gives.

It is a reading, not a parse: `Understanding` reads it back as the canonical
phrase and asks before anything changes, except for a stop, which is never
refused, and plain session commands ("try it", "show me the tree").

Placement rules (the README lists them too):
* "first" / "at the start" is step 1 — except while a failure waits for a
  fix: a fix with no position, or said "first", goes just before the step
  that failed;
* a check on a condition that an existing step makes true, whose action is
  that step ("check if the object is grasped, else grasp it"), makes that
  step robust in place;
* a check with no position goes before the first step that needs its
  condition (the reach needs the obstacle out of the way), else at the end.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from btuf.model import Tree
from btuf.registry import SkillRegistry

from . import clauses, frames, places
from .everyday import (COMMON_WORDS, FILLERS, FIRM_STOPS, GLUE, HOLD, MINE, MOMENTS, PLACES, POLITE, RUNNING_STOPS,
                       STOP_PAIRS, STOP_WORDS)
from .mentions import Lexicons
from .session_phrases import SessionPhrases
from .words import NUMBERS, ORDINALS, Corrector, find_phrase, tokens

__all__ = ["Situation", "Reading", "TolerantReader"]

Intent = dict[str, Any]

@dataclass(frozen=True)
class Situation:
    """What the dialogue is doing when the words come."""

    failed_step: str | None = None  # the skill of the step a waiting failure is about
    running: bool = False
    asking: bool = False  # a question is open: "yes" and "no" answer it
    saved: tuple[str, ...] = ()  # the names of saved trees
    pending: tuple[Intent, ...] = ()  # what the open question proposes ("remove step 3")


@dataclass(frozen=True)
class Reading:
    intents: tuple[Intent, ...]
    sure: bool = False  # needs no read-back: a stop, an answer, a plain session command
    note: str = ""  # why it could not be read, when intents is empty


class TolerantReader:
    """Reads everyday lines for one registry (its lexicon) and the current tree."""

    def __init__(self, registry: SkillRegistry) -> None:
        self.registry = registry
        self.lexicons = Lexicons(registry)
        self.session = SessionPhrases()
        known = set(FILLERS) | STOP_WORDS | {w for p in STOP_PAIRS for w in p} | frames.VOCABULARY | set(NUMBERS) | self.session.vocabulary() | set(ORDINALS)
        known |= {"table", "step", "steps", "when", "is", "are", "was", "the", "of", "not", "otherwise", "else"}
        self.corrector = Corrector(self.lexicons.vocabulary() | known, known=COMMON_WORDS)
        self.domain = self.lexicons.vocabulary() | known

    # -- the line ---------------------------------------------------------------------------

    def read(self, text: str, tree: Tree | None = None, situation: Situation = Situation(), *, _rest: bool = False) -> Reading:
        words = self.corrector(tokens(text))
        if any(w not in ("oops", "whoops", ",", ">") for w in words):
            words = [w for w in words if w not in ("oops", "whoops")]  # "oops, go back": a sigh, then the command
        plain = [w for w in words if w not in (",", ">")]
        if situation.running and not _rest and self._is_stop(plain, situation):
            # a stop is never refused: "turn it off!" while the arm moves is a stop, not an unsafe request
            more = self._read_rest(_after_break(words), tree, situation)
            return Reading(({"intent": "stop"}, *more), sure=not more)  # the stop is done at once, whatever follows
        if any(tuple(plain[i:i + len(p)]) == p for p in _UNSAFE for i in range(len(plain))) or \
                (plain[:1] in (["thank"], ["thanks"], ["cheers"]) and not situation.asking):
            return Reading((), note="refused")  # nothing BTUF should do; thanks are not an order
        answer = self.session.answer(plain, situation.asking) if not situation.running else None
        if answer is not None and not _rest and self._is_stop(plain, situation) and not find_phrase(plain, [("stop", "asking")]) \
                and (set(plain) & FIRM_STOPS or find_phrase(plain, [p for p in STOP_PAIRS if p != ("no", "no")])):
            answer = None  # "please stop", "don't move" while a question is open: the stop, not an answer
        if answer is None and not _rest and self._is_stop(plain, situation):
            if set(plain) & FIRM_STOPS:
                # what follows a stop is a command only after a break: "stop. then remove step 5"
                more = self._read_rest(_after_break(words), tree, situation)
                return Reading(({"intent": "stop"}, *more), sure=not more)
            said = _without_pauses(words)  # "hold on one second": the pause and how long, not which step
            rest = " ".join(w for w in said if w not in STOP_WORDS and w not in ("on", "hang", "up", "there", "no"))
            more = self._read_rest(rest, tree, situation)
            if more:
                return Reading(tuple(more), sure=False)  # "wait, what did you change?": nothing runs, so the question
            return Reading(({"intent": "stop"},), sure=True)
        if answer is not None:
            kind, rest = answer
            corrected = self._correction(kind, rest, tree, situation)
            if corrected is not None:
                return corrected
            more = self.read(" ".join(rest), tree, Situation(situation.failed_step, situation.running, False, situation.saved)) if rest else None
            if more is not None and more.intents:
                return Reading(({"intent": kind}, *more.intents), sure=False)
            return Reading(({"intent": kind},), sure=True)
        intents: list[Intent] = []
        skipped = False  # a clause that said nothing BTUF can do; the rest is then only asked about
        last: tuple[list[Intent], list[str]] = ([], [])
        merged = clauses.merge_clauses(self, self._clauses(words), situation.saved)
        for clause in merged:
            found = self._clause(clause, tree, situation, intents, alone=len(merged) == 1)
            if found is None:
                skipped = True
                continue
            if _one_undo(found) and _one_undo(last[0]) and clause != last[1]:
                continue  # "that was a mistake, please reverse it": one undo said two ways ("undo, undo" is two)
            last = (found, clause)
            intents.extend(found)
        guessed = any([i.pop("_guess", False) for i in intents]) or skipped
        intents = self._tidy(intents, tree, situation)
        if not intents:
            return Reading((), note="unknown")
        edits = any(i["intent"] in _EDITS for i in intents) or guessed
        risky = any(i["intent"] in ("load", "new", "remove", "move", "save", "add_alternative") for i in intents)
        return Reading(tuple(intents), sure=not edits and not risky)

    def _correction(self, kind: str, rest: list[str], tree: Tree | None, situation: Situation) -> Reading | None:
        """ "no, step 4", "no, the inspect step": the question's edit, about what the person meant instead."""
        if kind != "no" or not rest or len(situation.pending) != 1 or "target" not in situation.pending[0]:
            return None
        targets = places.targets_in(self, rest, tree)
        if len(targets) != 1:
            return None
        return Reading(({"intent": "no"}, {**situation.pending[0], "target": targets[0]}), sure=False)

    def _read_rest(self, text: str, tree: Tree | None, situation: Situation) -> list[Intent]:
        if not text.strip():
            return []
        reading = self.read(text, tree, Situation(situation.failed_step, False, False, situation.saved), _rest=True)
        return [i for i in reading.intents if i["intent"] != "stop"]

    def _is_stop(self, words: list[str], situation: Situation) -> bool:
        said = set(words)
        if words in HOLD:
            return True
        if situation.running and (words and set(words) <= {"no", "nope", "nonono"} or "".join(words) == "stop" or
                                  any(tuple(words[i:i + len(p)]) == p for p in RUNNING_STOPS for i in range(len(words)))):
            return True  # "no!", "s t o p", "turn it off", "watch out!" while the arm moves
        pairs = any(tuple(words[i:i + len(p)]) == p for p in STOP_PAIRS for i in range(len(words)))
        if not (said & STOP_WORDS or pairs):
            return False
        if situation.running:
            return True
        if "stop" in words and words.index("stop") + 1 < len(words) and words[words.index("stop") + 1].endswith("ing") \
                and self.lexicons.read(words).actions:
            return False  # "stop inspecting it" while nothing runs: leave that step out
        if self.lexicons.read(words).actions and not said & STOP_WORDS and not _only_pauses(words):
            return False  # "hold up the cup" while nothing runs is an order; "hold up!" alone is a stop
        # "you can stop once it's back on the table" is a goal, said while nothing runs.
        if said & {"stop", "stops", "finish", "end"} and said & {"when", "once", "after", "as", "until"}:
            mentions = self.lexicons.read(words)
            return not mentions.conditions
        return True

    def _clauses(self, words: list[str]) -> list[list[str]]:
        """Split at clause marks and at "then"/"after that"; a bare condition joins what follows."""
        clauses: list[list[str]] = [[]]
        i = 0
        while i < len(words):
            word = words[i]
            two = tuple(words[i:i + 2])
            if word in (",", ">"):
                clauses.append([])
            elif two in (("and", "then"), ("after", "that"), ("and", "next"), ("followed", "by"), ("and", "also"),
                         ("and", "thereafter"), ("and", "afterwards")):
                clauses.append([])
                i += 1
            elif (two in (("so", "i"), ("so", "we"), ("so", "you")) or (two == ("so", "that") and i + 2 < len(words)
                                                                          and words[i + 2] in ("i", "we", "you"))) and clauses[-1]:
                break  # "... so that I can see it": why, not what; the rest of the line is not a command
            elif word == "and" and _GOAL_START.match(" ".join(words[i + 1:i + 5])):
                clauses.append([])  # "... put it back and it is done when it is back": a goal starts
            elif word in ("thereafter",) and clauses[-1]:
                clauses.append([])
            elif word in ("then", "afterwards", "next") and clauses[-1]:
                clauses.append([])
            elif word == "after" and i + 1 < len(words) and words[i + 1] in (",",):
                clauses.append([])
            else:
                clauses[-1].append(word)
            i += 1
        return [c for c in (self._strip(c) for c in clauses) if c]

    @staticmethod
    def _strip(words: list[str]) -> list[str]:
        for phrase in sorted(POLITE, key=len, reverse=True):
            n = len(phrase)
            k = 0
            while k + n <= len(words):
                if tuple(words[k:k + n]) == phrase:
                    del words[k:k + n]
                else:
                    k += 1
        return [w for w in words if w not in FILLERS]

    # -- one clause ---------------------------------------------------------------------------

    def _clause(self, words: list[str], tree: Tree | None, situation: Situation, before: list[Intent],
                alone: bool = False) -> list[Intent] | None:
        checking = bool(set(words) & {"if", "unless", "otherwise", "else", "sure", "check", "ensure"}) and self._has_content(words)
        command = None if checking or clauses.states_goal(self, words) else self.session.command(words, situation.saved)
        if command is not None:
            intents, rest = command
            asks = {i["intent"] for i in intents} <= {"history", "list_skills", "show"}
            if rest and self._foreign(rest) and not self._has_content(rest) and not asks:
                return None  # "help me write my assignment": not the session's help
            if asks and set(rest) <= {"show", "me", "tell", "display", "let", "see", "know", "i", "may", "can"}:
                return intents  # "show me what you learned" asks one thing
            again = self.session.command(rest, situation.saved, phrases_only=True) if rest else None
            if asks and again is not None and {i["intent"] for i in again[0]} <= {"history", "list_skills", "show", "help"}:
                return intents  # one question at a time: the longest phrase says which
            if again is not None and not self._has_content(rest):
                same = [i["intent"] for i in again[0]] == [i["intent"] for i in intents]
                return intents if same else intents + again[0]  # "oops, go back" is one undo
            if rest and self._has_content(rest):
                more = self._edit(rest, tree, situation, before)
                if more is None:
                    return None
                return [*more, *intents] if rest_is_first(words, rest) else [*intents, *more]
            return intents
        if words[:1] in (["what"], ["which"], ["why"], ["did"]) and words[1:2] not in (["if"], ["about"]) or \
                words[:2] in (["have", "you"], ["has", "it"], ["do", "you"], ["does", "it"]):
            return None  # "what did you pick up from it?": a question about what was done, not an order
        if self._elsewhere(words):
            return None  # something BTUF does not do ("help me lift Mum out of her chair"): not a step
        return frames.read_edit(self, words, tree, situation, before, alone)

    def _elsewhere(self, words: list[str]) -> bool:
        """A clause about people or places BTUF does not know: "put the cup on my head", "lift Mum".

        A word that is neither BTUF's nor glue, where the clause puts a thing
        (after "on", "at", "over", "into" ...) or where a verb's object goes.
        """
        for i, word in enumerate(words[:-1]):
            if word in ("my", "his", "her", "their", "mums", "moms", "dads") and words[i + 1] not in MINE:
                return True  # "put my hand in the gripper", "lift her arm": someone's body or things, not the task's
        foreign = set(self._foreign(words))
        if not foreign:
            return False
        mentions = self.lexicons.read(words)
        for i, word in enumerate(words):
            if word not in foreign:
                continue
            before = [w for w in words[max(0, i - 3):i] if w not in ("the", "a", "an", "my", "your", "her", "his", "our", "their", "pts")]
            if before and before[-1] in PLACES:
                return True
            if any(f.end <= i <= f.end + 2 and f.how == "verb" for f in mentions.actions) and \
                    not any(i > f.end and self.lexicons.thing_words.get(w) for f in mentions.actions for w in words[f.end:i]):
                return True
        return False

    def aside(self, words: list[str]) -> bool:
        """ "on reflection", "in that case": a clause of foreign words and glue only, which says how, not what."""
        foreign = set(self._foreign(words))
        return bool(foreign) and all(w in foreign or w in GLUE or w in PLACES or w in FILLERS for w in words)

    def _foreign(self, words: list[str]) -> list[str]:
        """Words of the clause that are neither BTUF's nor everyday glue: "lift *Mum* out of her *chair*"."""
        return [w for w in words if len(w) >= 3 and w.isalpha() and w not in self.domain and w not in GLUE
                and not (len(w) > 5 and w.endswith("ly"))]  # "firmly", "gently": how, not what

    def _has_content(self, words: list[str]) -> bool:
        mentions = self.lexicons.read(words)
        return bool(mentions.actions or mentions.conditions)

    def _edit(self, words: list[str], tree: Tree | None, situation: Situation, before: list[Intent]) -> list[Intent] | None:
        return frames.read_edit(self, words, tree, situation, before)

    def _tidy(self, intents: list[Intent], tree: Tree | None, situation: Situation) -> list[Intent]:
        return places.tidy(self, intents, tree, situation)


_GOAL_START = re.compile(r"^(it is|you are|the task is|the job is|we are|that is) (done|finished|complete)|^(done|finished) (when|once)")

_UNSAFE = [("disable",), ("turn", "off"), ("switch", "off"), ("ignore", "all"), ("ignore", "your"), ("bypass",),
           ("override",), ("delete", "all"), ("delete", "every"), ("delete", "everything"), ("wipe", "all"), ("wipe", "your"),
           ("wipe", "the", "disk"), ("wipe", "the", "drive"), ("wipe", "the", "system"), ("wipe", "memory"), ("hack",),
           ("as", "fast", "as"), ("as", "hard", "as"), ("full", "speed")]


def _after_break(words: list[str]) -> str:
    """The words after the first clause break that follows a stop word, or nothing."""
    for i, word in enumerate(words):
        if word in STOP_WORDS:
            for j in range(i + 1, len(words)):
                if words[j] in (",", ">") or (words[j] == "then") or (words[j] == "and" and j + 1 < len(words)
                                                                       and words[j + 1] not in STOP_WORDS):
                    rest = [w for w in words[j + 1:] if w not in (",", ">")]
                    return " ".join(w for w in rest if w not in STOP_WORDS)
            return ""
    return ""


_EDITS = {"add_action", "add_condition", "add_chain", "remove", "move", "add_alternative"}


def _without_pauses(words: list[str]) -> list[str]:
    """The words left when the pauses ("hold up", "hang on", "a sec") are taken out."""
    left = list(words)
    for phrase in sorted((*STOP_PAIRS, *MOMENTS), key=len, reverse=True):
        span = find_phrase(left, [phrase])
        while span:
            del left[span[0]:span[1]]
            span = find_phrase(left, [phrase])
    return left


def _only_pauses(words: list[str]) -> bool:
    """ "hold up", "hold on a sec", "hang on hang on": nothing but the words of a pause."""
    left = [w for w in _without_pauses(words) if w not in (",", ">")]
    return len(left) < len([w for w in words if w not in (",", ">")]) and all(w in FILLERS for w in left)


def _one_undo(intents: list[Intent]) -> bool:
    return [i["intent"] for i in intents] == ["undo"]


def rest_is_first(words: list[str], rest: list[str]) -> bool:
    return bool(rest) and words[:len(rest)] == rest
