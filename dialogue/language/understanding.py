"""From a typed (or recognised) line to intents, tolerantly.

1. Normalise: lower case, punctuation and filler sounds dropped.
2. Parse with the grammar. A parse is understood with confidence 1.
3. Otherwise correct words the grammar does not know with rapidfuzz
   ("objct" -> "object") and parse again. A single slip (one edit in a word
   of five letters or more, with no other word as close) is understood;
   anything less certain is a question ("Did you mean 'add reach object'?"),
   never a guess.
4. Otherwise snap the whole line to the grammar's sentences: a close one is
   asked about; else the reply suggests a few phrases and nothing changes.

`snap` is the one snapper of text to the grammar's sentences; speech
(`dialogue.speech.listening`) calls it too, with its own cut-off.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Iterable, Sequence

from rapidfuzz import fuzz, process
from rapidfuzz.distance import OSA

from btuf.model import Tree
from btuf.registry import SkillRegistry

from .grammar import Grammar
from .intents import Intent, intents_to_json
from .interpreter import Interpreter, NotMeaningful
from .parser import Match, ParseFailure
from .text import normalise
from .vocabulary import slots_for

__all__ = ["Understanding", "Understood", "Snapped", "SnapIndex", "snap", "closest", "SNAP_SCORER"]

FILLERS = {"um", "uh", "uhm", "erm", "er", "hmm", "ah", "oh", "eh", "mm"}
WORD_CUTOFF = 65  # a word less similar than this to any grammar word is left alone
ASK_SENTENCE = 85  # a whole-line match at least this close is asked about
SUGGEST_SENTENCE = 55
MAX_CHARACTERS = 500  # a phrase a person says in one breath is far shorter; past it, nothing is done
MAX_COMMANDS = 25
_NEGATIVE = re.compile(r"(?<![\w.])[-\u2212]\s*\d")  # "position -1": normalising would drop the sign
_PUNCTUATION = "\"'“”‘’()[]"
# Comparing a whole line with the grammar's sentences, typed or heard: word order does not count, so
# words said in another order still find their sentence; what is found is asked about, or weighed by
# its closeness, before anything acts on it.
SNAP_SCORER = fuzz.token_sort_ratio


def _word_similarity(a: str, b: str, *, score_cutoff: float | None = None, **_: object) -> float:
    """Typing errors as edits, where swapping two neighbours ("lfit" for "lift") is one edit (OSA)."""
    return OSA.normalized_similarity(a, b) * 100


@dataclass(frozen=True)
class Snapped:
    """A sentence of the grammar close to a line, and how close (0 to 100, rapidfuzz's scale)."""

    text: str
    score: float

    @property
    def confidence(self) -> float:
        return self.score / 100


class SnapIndex(Sequence[str]):
    """Sentences made ready for snapping once. SNAP_SCORER sorts the words of both sides and compares the
    results with `fuzz.ratio`; here the sentences' sorted words are kept, and only the line's are sorted
    per call. Exactly the scorer's results (sentences, scores, order), about ten times faster."""

    def __init__(self, sentences: Iterable[str]) -> None:
        self._sentences = tuple(sentences)
        if not all(map(str.isascii, self._sentences)):  # the grammar's are; rapidfuzz splits others its own way
            raise ValueError("a SnapIndex holds ASCII sentences; snap to others with `closest` on a list")
        self._keys = [_sorted_words(sentence) for sentence in self._sentences]
        self._longest = max(map(len, self._keys), default=0)

    def __getitem__(self, index):  # type: ignore[override]
        return self._sentences[index]

    def __len__(self) -> int:
        return len(self._sentences)

    def closest(self, text: str, cutoff: float, limit: int = 3) -> list[Snapped]:
        """The sentences at least `cutoff` close to `text`, closest first (ties in the sentences' order)."""
        if not text.isascii():  # past ASCII rapidfuzz's white space is not Python's: let rapidfuzz split it
            return closest(text, self._sentences, cutoff, limit)
        key = _sorted_words(text)
        if cutoff > 0 and 200 * self._longest < (cutoff - 1e-6) * (len(key) + self._longest):
            # ratio <= 200 * shorter / (both lengths): a line this much longer than every sentence reaches
            # none of them, so a long line costs nothing, whatever it holds
            return []
        found = process.extract(key, self._keys, scorer=fuzz.ratio, processor=None, limit=limit, score_cutoff=cutoff)
        return [Snapped(self._sentences[i], score) for _key, score, i in found]


def _sorted_words(text: str) -> str:
    """What token_sort_ratio compares, for ASCII text: the words sorted, joined by one space."""
    return " ".join(sorted(text.split()))


def closest(text: str, sentences: Sequence[str], cutoff: float, limit: int = 3) -> list[Snapped]:
    """The sentences at least `cutoff` (0 to 100) close to `text`, closest first; faster on a `SnapIndex`."""
    if isinstance(sentences, SnapIndex):
        return sentences.closest(text, cutoff, limit)
    return [Snapped(sentence, score)
            for sentence, score, _ in process.extract(text, sentences, scorer=SNAP_SCORER, limit=limit, score_cutoff=cutoff)]


def snap(text: str, sentences: Sequence[str], cutoff: float) -> Snapped | None:
    """The sentence closest to `text`, if it is at least `cutoff` (0 to 100) close."""
    found = closest(text, sentences, cutoff, limit=1)
    return found[0] if found else None


@dataclass
class Understood:
    """What a line was taken to mean: intents when understood; else a question, a problem or suggestions."""

    understood: bool
    intents: list[Intent] = field(default_factory=list)
    text: str = ""  # the words that were parsed (after corrections)
    confidence: float = 0.0
    corrections: list[tuple[str, str, float]] = field(default_factory=list)
    suggestions: list[str] = field(default_factory=list)
    question: str | None = None  # "Did you mean ...?" when unsure
    problem: str | None = None  # it parsed, but cannot mean anything ("before step 2.1")
    failure: ParseFailure | None = None  # where the words as given stopped parsing
    pending: list[Intent] = field(default_factory=list)  # what the question proposes; done on "yes"

    def to_json(self) -> dict[str, Any]:
        """The `btuf parse --json` object (DESIGN.md §6)."""
        data: dict[str, Any] = {"understood": self.understood,
                                "intents": intents_to_json(self.intents) if self.understood else []}
        if not self.understood:
            data["suggestions"] = self.suggestions
            if self.question:
                data["question"] = self.question
            if self.problem:
                data["problem"] = self.problem
            if self.pending:
                data["reading"] = intents_to_json(self.pending)  # what BTUF would do, once confirmed
        data["confidence"] = round(self.confidence, 3)
        if self.corrections:
            data["text"] = self.text
        return data


class Understanding:
    """The parser for one skill registry and set of saved tree names."""

    def __init__(self, registry: SkillRegistry, tree_names: Iterable[str] = ()) -> None:
        self.registry = registry
        self.grammar = Grammar.from_file(slots_for(registry, tree_names))
        self.vocabulary = sorted(self.grammar.words())
        self._known = set(self.vocabulary)

    @cached_property
    def sentences(self) -> list[str]:
        """Example sentences of the language, for suggestions and for snapping speech."""
        return self.grammar.sentences()

    @cached_property
    def snap_index(self) -> SnapIndex:
        """The sentences indexed once for snapping (typed and heard alike)."""
        return SnapIndex(self.sentences)

    def parse(self, text: str, tree: Tree | None = None) -> Understood:
        """What `text` means, said to a session whose tree is `tree` (names are resolved against it)."""
        if len(text) > MAX_CHARACTERS:
            return Understood(False, problem=f"That is {len(text):,} characters; I take at most {MAX_CHARACTERS} at a time. "
                                             "Say it in shorter parts.", suggestions=self.examples()[:3])
        if _NEGATIVE.search(text):
            return Understood(False, problem="Positions and step numbers are whole numbers of at least 1.",
                              suggestions=self.examples()[:3])
        tokens = [t for t in normalise(text) if t not in FILLERS]
        if not tokens:
            return Understood(False, suggestions=self.examples())
        if len(tokens) == 1 and not _stands_alone(text, tokens[0]):  # "...do", '":`/\\undo': junk, not a command
            return Understood(False, text=tokens[0], suggestions=self.examples()[:3])
        result = self._parse_tokens(tokens, tree, 1.0, [], explain=True)
        if isinstance(result, Understood):
            return result
        failure = result  # where the words as given stopped: kept on every answer below
        corrected, corrections, sure = self._correct(tokens)
        if corrections:
            confidence = 1.0
            for _word, _correction, score in corrections:
                confidence *= score
            result = self._parse_tokens(corrected, tree, confidence, corrections)
            if isinstance(result, Understood):
                if sure:
                    return result
                said = " ".join(corrected)
                return Understood(False, text=said, confidence=confidence, corrections=corrections,
                                  suggestions=[said], question=f"Did you mean '{said}'?", failure=failure)
        return self._snap(" ".join(corrected if corrections else tokens), tree, failure)

    def _parse_tokens(self, tokens: list[str], tree: Tree | None, confidence: float,
                      corrections: list[tuple[str, str, float]], explain: bool = False) -> Understood | ParseFailure | None:
        """Understood, or None when `tokens` do not parse; with `explain`, a `ParseFailure` saying where."""
        match = self.grammar.match(tokens) if explain else self.grammar.parse(tokens)
        if not isinstance(match, Match):
            return match
        commands = len(match.find_all("command"))
        if commands > MAX_COMMANDS:
            return Understood(False, text=" ".join(tokens), suggestions=self.examples()[:3],
                              problem=f"That is {commands} commands at once; I take at most {MAX_COMMANDS}. "
                                      "Say them in shorter parts.")
        try:
            intents = Interpreter(tree).utterance(match)
        except NotMeaningful as problem:
            return Understood(False, text=" ".join(tokens), problem=problem.message, suggestions=self.examples()[:3])
        return Understood(True, intents, " ".join(tokens), confidence, corrections)

    def _correct(self, tokens: list[str]) -> tuple[list[str], list[tuple[str, str, float]], bool]:
        """Unknown words replaced by the closest grammar words; and whether that is a sure thing."""
        corrected, corrections, sure = [], [], True
        for token in tokens:
            if token in self._known or token.isdigit():
                corrected.append(token)
                continue
            best = process.extract(token, self.vocabulary, scorer=_word_similarity, score_cutoff=WORD_CUTOFF, limit=2)
            if not best:
                corrected.append(token)
                continue
            word = best[0][0]
            corrected.append(word)
            corrections.append((token, word, best[0][1] / 100))
            runner_up = OSA.distance(token, best[1][0]) if len(best) > 1 else 99
            sure = sure and OSA.distance(token, word) == 1 and len(word) >= 5 and runner_up >= 2
        return corrected, corrections, sure and len(corrections) == 1

    def _snap(self, said: str, tree: Tree | None, failure: ParseFailure) -> Understood:
        """The closest sentences of the grammar to a line that does not parse."""
        matches = self.snap_index.closest(said, SUGGEST_SENTENCE, limit=3)
        suggestions = [m.text for m in matches]
        if matches and matches[0].score >= ASK_SENTENCE:
            best = matches[0]
            parsed = self._parse_tokens(best.text.split(), tree, best.confidence, [])
            if isinstance(parsed, Understood) and parsed.understood:
                return Understood(False, text=best.text, confidence=best.confidence, suggestions=suggestions,
                                  question=f"Did you mean '{best.text}'?", failure=failure)
        return Understood(False, text=said, suggestions=suggestions or self.examples()[:3], failure=failure)

    def examples(self) -> list[str]:
        """A few phrases to suggest when nothing close was said."""
        return ["add reach object", "check if obstacle removed, otherwise remove obstacle", "remove step 3",
                "the task is done when the object is placed on the table", "run it", "what can you do", "reset the scene"]


def _stands_alone(text: str, word: str) -> bool:
    """One word, with at most quotes around it and a full stop, comma or mark after it ("Undo!")."""
    core = text.strip().strip(_PUNCTUATION).strip()
    core = core.rstrip(".!?,;:").rstrip(_PUNCTUATION).strip()
    return core.lower().replace("’", "'").replace("'", "") == word
