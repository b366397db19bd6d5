"""Finding what a clause talks about: skills, conditions (and whether they hold), things, steps.

Everything here is built from the skill manifest's lexicon (skills/library.yaml),
so a plug-in skill that brings its own words is found the same way. A
`Mentions` is a reading of one clause: which actions it names (by verb, by
the noun of their step, or by their spoken name), which conditions and with
what truth, which steps it points at ("step 3", "the last step", "the done
when"), and where each was found, so the frames can tell "before reaching"
from "reach".
"""

from __future__ import annotations

from dataclasses import dataclass, field

from btuf.registry import SkillKind, SkillRegistry

from .words import ORDINALS, forms, number_at

__all__ = ["Lexicons", "Mentions", "Found"]

# Words that may stand between a verb and its particle: "pick it up", "push the box aside".
_GAP_WORDS = {"it", "them", "him", "her", "proper", "good", "quick", "close", "closer", "careful", "itself", "that", "this",
              "blue", "orange", "red", "small", "big", "the", "a", "an", "this", "that", "your", "its", "my", "our", "little", "bit", "one",
              "back", "up", "all", "way", "properly", "carefully", "gently", "again", "slowly"}
_LIGHT_VERBS = {"go", "goes", "going", "went", "do", "does", "doing", "make", "have", "get", "come", "return", "move", "head"}
_LOOKING = {"look", "looks", "see", "sees", "check", "checks", "find", "test", "inspect", "verify", "examine"}
_CLAUSE_WORDS = {"if", "when", "unless", "and", "then", "otherwise", "else", "before", "after", "while", "once", "but", "so"}
_SLIP_IN = {"squeeze", "slip", "pop", "stick", "fit", "sneak", "throw", "squeezing", "slipping", "popping", "sticking"}
_AFTER_TO = {"do", "be", "happen", "try", "make", "need", "have", "work", "start", "see", "go"}
NEGATIONS = {"not", "no", "never", "nt", "without"}
PRONOUNS_OF_THINGS = {"it", "them", "him", "her"}


@dataclass(frozen=True)
class Found:
    """One mention: what, where (token span), how it was said, and for conditions whether it holds."""

    what: str
    start: int
    end: int
    how: str = "verb"  # "verb", "noun", "name", "condition"
    holds: bool = True


@dataclass
class Mentions:
    words: list[str]
    actions: list[Found] = field(default_factory=list)
    conditions: list[Found] = field(default_factory=list)
    things: list[tuple[int, str]] = field(default_factory=list)

    def things_between(self, start: int, end: int) -> list[str]:
        return [t for i, t in self.things if start <= i < end]


def _phrase(text: str) -> tuple[str, ...]:
    return tuple(text.lower().split())


class Lexicons:
    """The manifest's words, compiled for matching."""

    def __init__(self, registry: SkillRegistry) -> None:
        self.registry = registry
        self.thing_words: dict[str, str] = {}
        self.thing_phrases: list[tuple[tuple[str, ...], str]] = []
        for thing, words in registry.things.items():
            for word in words:
                if " " in word:
                    self.thing_phrases.append((tuple(word.split()), thing))
                    continue
                self.thing_words[word] = thing
                self.thing_words.setdefault(word + "s", thing)
        self.thing_phrases.sort(key=lambda p: -len(p[0]))
        self.verbs: list[tuple[tuple[str, ...], set[str], str]] = []  # (rest of phrase, first-word forms, skill)
        self.nouns: list[tuple[tuple[str, ...], str]] = []
        self.names: list[tuple[tuple[str, ...], str]] = []
        self.acts_on: dict[str, str] = {}
        self.conditions: list[tuple[str, str, tuple[tuple[str, ...], ...], tuple[tuple[str, ...], ...]]] = []
        self.alone: list[tuple[tuple[str, ...], str, bool]] = []
        for spec in registry:
            lexicon = spec.lexicon
            for name in {spec.name, *spec.spoken}:
                words = tuple(w for w in _phrase(name) if w not in ("the", "a", "an"))
                self.names.append((words, spec.id))
            if spec.kind is SkillKind.ACTION:
                self.acts_on[spec.id] = lexicon.acts_on
                for verb in lexicon.verbs:
                    words = _phrase(verb)
                    self.verbs.append((words[1:], forms(words[0]), spec.id))
                for noun in lexicon.nouns:
                    self.nouns.append((_phrase(noun), spec.id))
            else:
                self.conditions.append((spec.id, lexicon.about, tuple(map(_phrase, lexicon.holds)),
                                        tuple(map(_phrase, lexicon.fails))))
                self.alone += [(_phrase(p), spec.id, True) for p in lexicon.holds_alone]
                self.alone += [(_phrase(p), spec.id, False) for p in lexicon.fails_alone]
        # Longer phrases first, so "put back down" wins over "put".
        self.verbs.sort(key=lambda v: -len(v[0]))
        self.nouns.sort(key=lambda n: -len(n[0]))
        self.names.sort(key=lambda n: -len(n[0]))
        self.alone.sort(key=lambda a: -len(a[0]))

    def vocabulary(self) -> set[str]:
        words: set[str] = set(self.thing_words) | {w for phrase, _ in self.thing_phrases for w in phrase}
        for rest, first, _ in self.verbs:
            words.update(rest)
            words.update(first)
        for phrases in (self.nouns, self.names):
            for phrase, _ in phrases:
                words.update(phrase)
        for _, _, holds, fails in self.conditions:
            for phrase in (*holds, *fails):
                words.update(phrase)
        for phrase, _, _ in self.alone:
            words.update(phrase)
        return words

    # -- matching -----------------------------------------------------------------------

    def _follows(self, words: list[str], start: int, rest: tuple[str, ...], gaps: int = 3) -> int | None:
        """The end of `rest` said from `start`, allowing a few small words between ("pick it up")."""
        at = start
        for k, word in enumerate(rest):
            skipped = 0
            while at < len(words) and words[at] != word:
                if k == 0 and skipped < gaps and (words[at] in _GAP_WORDS or words[at] in self.thing_words):
                    at += 1
                    skipped += 1
                    continue
                return None
            if at >= len(words):
                return None
            at += 1
        return at

    def read(self, words: list[str]) -> Mentions:
        """Every mention in one clause (a list of tokens with no clause marks)."""
        found = Mentions(words)
        phrased: dict[int, str] = {}  # "the blue thing": the thing named at its first word
        for i in range(len(words)):
            for phrase, thing in self.thing_phrases:
                if tuple(words[i:i + len(phrase)]) == phrase:
                    phrased.setdefault(i, thing)
                    for k in range(i + 1, i + len(phrase)):
                        phrased.setdefault(k, "")
        for i, word in enumerate(words):
            thing = phrased.get(i) if i in phrased else self.thing_words.get(word)
            if thing is None and word in PRONOUNS_OF_THINGS:
                thing = "it"  # whatever fits: "push it aside" is the box, "grab it" the cup
            if thing:
                found.things.append((i, thing))
        action_words: set[int] = set()
        condition_words: set[int] = set()
        self._names(words, found, action_words, condition_words)
        self._conditions(words, found, condition_words)
        self._verbs(words, found, action_words)
        self._further(words, found)
        # "check it out": the verb's particle, not the state "it is out"
        found.conditions[:] = [c for c in found.conditions if not any(
            a.how == "verb" and a.start < c.start and a.end >= c.end and a.end - a.start > 2 for a in found.actions)]
        found.actions.sort(key=lambda f: f.start)
        found.conditions.sort(key=lambda f: f.start)
        # "go to the rest position", "do the lifting": a light verb before the noun of another step
        found.actions[:] = [f for k, f in enumerate(found.actions)
                            if not (f.how == "verb" and words[f.start] in _LIGHT_VERBS and k + 1 < len(found.actions)
                                    and found.actions[k + 1].how == "noun"
                                    and found.actions[k + 1].start - f.end <= 2 and found.actions[k + 1].what != f.what)]
        return found

    def _names(self, words: list[str], found: Mentions, action_words: set[int], condition_words: set[int]) -> None:
        for i in range(len(words)):
            for phrase, skill in self.names:
                span = range(i, i + len(phrase))
                if tuple(words[i:i + len(phrase)]) == phrase and not (action_words | condition_words).intersection(span):
                    spec = self.registry.spec(skill)
                    if spec.kind is SkillKind.ACTION:
                        found.actions.append(Found(skill, i, i + len(phrase), "name"))
                    else:
                        negated = i > 0 and words[i - 1] in NEGATIONS
                        found.conditions.append(Found(skill, i, i + len(phrase), "name", not negated))
                    # a condition's name ("object placed") is not also an order to place it
                    action_words.update(span)
                    if spec.kind is not SkillKind.ACTION:
                        condition_words.update(span)
                    break

    def _further(self, words: list[str], found: Mentions) -> None:
        """ "put it down further away": the place skill that puts it further away."""
        if not set(words) & {"further", "farther", "elsewhere", "along"} and not ("more" in words and "far" in words) \
                and "somewhere" not in words:
            return
        further = "PlaceObjectFurtherAwayOnTable"
        if further not in self.registry:
            return
        found.actions[:] = [Found(further, f.start, f.end, f.how) if f.what == "PlaceObjectOnTable" else f
                            for f in found.actions]

    def _conditions(self, words: list[str], found: Mentions, taken: set[int]) -> None:
        for i in range(len(words)):
            for phrase, skill, holds in self.alone:
                if tuple(words[i:i + len(phrase)]) == phrase and not taken.intersection(range(i, i + len(phrase))):
                    negated = any(w in NEGATIONS for w in words[max(0, i - 2):i])
                    found.conditions.append(Found(skill, i, i + len(phrase), "condition", holds != negated))
                    taken.update(range(i, i + len(phrase)))
        for index, thing in found.things:
            if index in taken:
                continue
            best: tuple[int, int, str, bool] | None = None
            for skill, about, holds, fails in self.conditions:
                if about != thing and thing != "it":
                    continue
                for truth, phrases in ((True, holds), (False, fails)):
                    for phrase in phrases:
                        for j in range(index + 1, min(len(words), index + 7)):
                            if tuple(words[j:j + len(phrase)]) == phrase and not taken.intersection(range(j, j + len(phrase))):
                                if best is None or (j, -len(phrase)) < (best[0], -best[1]):
                                    best = (j, len(phrase), skill, truth)
                                break
            if best is None:
                continue
            j, length, skill, truth = best
            before = words[max(0, index - 2):index]
            if any(self._verb_at(words, k) for k in range(max(0, index - 2), index)) and not set(before) & {"is", "if", "when", "once", "check", "sure", "that"}:
                continue  # "put it down" is an order, not the state "it is down"
            between = words[index + 1:j]
            if any(w in (",", ">") or self.thing_words.get(w) for w in between):
                continue
            if any(self._verb_at(words, k) for k in range(index + 1, j)) and not set(between) & {"is", "was", "has", "been", "are", "be", "gets", "got"}:
                continue  # "the box, push it" is an order, not a state
            negated = any(w in NEGATIONS for w in between)
            found.conditions.append(Found(skill, index, j + length, "condition", truth != negated))
            taken.update(range(index, j + length))
            self._and_also(words, found, taken, j + length, thing)

    def _and_also(self, words: list[str], found: Mentions, taken: set[int], at: int, thing: str) -> None:
        """ "the object was inspected and is on the table": a second state of the same thing."""
        if words[at:at + 1] != ["and"]:
            return
        k = at + 1
        while k < len(words) and words[k] in ("is", "was", "has", "been", "are", "also", "it", "then", "now", "gets", "got"):
            k += 1
        if k == at + 1:
            return  # "and put it back" is an order
        for skill, about, holds, fails in self.conditions:
            if about != thing and thing != "it":
                continue
            for truth, phrases in ((True, holds), (False, fails)):
                for phrase in sorted(phrases, key=len, reverse=True):
                    if tuple(words[k:k + len(phrase)]) == phrase and not taken.intersection(range(k, k + len(phrase))):
                        found.conditions.append(Found(skill, k, k + len(phrase), "condition", truth))
                        taken.update(range(k, k + len(phrase)))
                        return

    def _verb_at(self, words: list[str], i: int) -> bool:
        return any(words[i] in first for _, first, _ in self.verbs)

    def _verbs(self, words: list[str], found: Mentions, taken: set[int]) -> None:
        i = 0
        while i < len(words):
            if words[i] in _SLIP_IN and words[i + 1:i + 2] == ["in"]:
                i += 1  # "squeeze in a reset": put in, not squeeze the cup
                continue
            if i in taken or (words[i] in ("going", "got", "have", "has", "had") and words[i + 1:i + 2] == ["to"] and
                              i + 2 < len(words) and (words[i + 2] in _AFTER_TO or self._verb_at(words, i + 2))):
                i += 1  # "what it is going to do", "it has to grab": what is to come, not a going somewhere
                continue
            matches: list[tuple[int, int, str, str]] = []  # (end, specificity, skill, how)
            for rest, first, skill in self.verbs:
                if words[i] in first:
                    end = self._follows(words, i + 1, rest) if rest else i + 1
                    if end is not None:
                        matches.append((end, len(rest) + 1, skill, "verb"))
            for phrase, skill in self.nouns:
                if tuple(words[i:i + len(phrase)]) == phrase:
                    matches.append((i + len(phrase), len(phrase), skill, "noun"))
            if not matches:
                i += 1
                continue
            chosen = self._choose(words, i, matches, found)
            if chosen is None:
                i += 1
                continue
            end, _, skill, how = chosen
            found.actions.append(Found(skill, i, end, how))
            taken.update(range(i, end))
            i = end

    def _choose(self, words, i, matches, found: Mentions):
        """The most specific phrase whose thing fits what the clause says it acts on."""
        def thing_after(end: int) -> str | None:
            for index, thing in found.things:
                if i < index < end:
                    if thing in ("table", "arm"):
                        continue  # "set it on the table", "close the gripper on it": part of the phrase, not its object
                    return thing  # "pick the cup up": the object between the verb and its particle
                if thing == "table" and words[index - 1:index] in (["on"], ["the"]) and words[max(0, index - 2):index - 1] in (["on"], ["onto"], ["off"], ["from"], ["under"]):
                    continue  # "put it on the table": where, not what
                if end <= index <= end + 2:
                    if any(self._verb_at(words, k) or words[k] in _CLAUSE_WORDS for k in range(end, index)):
                        return None  # the thing belongs to the next verb, or to the next clause ("reaching if the box ...")
                    return thing
            return None

        best = None
        refused: set[str] = set()  # skills whose verb here acts on the wrong thing: their noun is not meant either
        for match in sorted(matches, key=lambda m: (m[3] != "verb", -m[1], -m[0])):
            end, specificity, skill, how = match
            wanted = self.acts_on.get(skill, "")
            said = thing_after(end) if how == "verb" else None
            if how == "noun" and skill in refused:
                continue
            if wanted and said and said not in (wanted, "it"):
                refused.add(skill)
            if wanted and said and said not in (wanted, "it"):
                continue
            if wanted == "obstacle" and specificity == 1 and said not in ("obstacle", "it"):
                continue  # a bare "remove" or "move" says nothing of the box
            if words[i] in ("check", "look") and specificity == 1 and said is None and how == "verb":
                continue  # "add a check": the frame word, not "check the cup"
            if specificity == 1 and words[i] in _LOOKING and words[end:end + 1] in (["if"], ["whether"], ["that"]):
                continue  # "look if the box is gone", "see whether ...": the check's own words
            score = (specificity, 1 if wanted and said == wanted else 0, end)
            if best is None or score > best[0]:
                best = (score, match)
        return best[1] if best else None


def step_number(words: list[str], i: int) -> int | None:
    """ "step 3", "step three", "the third step", "the 2nd one" at words[i:]."""
    if words[i] in ("step", "steps", "number", "position", "action") and i + 1 < len(words):
        return number_at(words, i + 1)
    if words[i] in ORDINALS and i + 1 < len(words) and words[i + 1] in ("step", "one", "action", "position", "place"):
        return ORDINALS[words[i]]
    return None
