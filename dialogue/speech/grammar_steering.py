"""The grammar as a constraint on a token decoder: which tokens may come next, and the nearest sentences.

`WordAutomaton` is the grammar source (`dialogue.language.grammar`) as a
finite automaton over words: the same rules and slots the parser reads,
with politeness left out as for PocketSphinx (`SPEECH_LEAVE_OUT`), and
repeats kept (so "add a, b and c" of any length is in it, which the Vosk
phrase list's sample is not). `TokenSpeller` spells its words in a
decoder's tokens (Whisper's byte-pair tokens: each word with its leading
space, lower case or capitalised, numbers also in digits) and says, from
any point of a sentence, which tokens may come next and when it may end.
Punctuation may follow any word; it is dropped from what is heard.

Only the automaton decides what is a sentence: what `TokenSpeller.words`
gives at an accepting end is a sentence of the grammar.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Iterable, Sequence

from ..language.grammar import NUMBER_WORDS, FreeSlot, Grammar, NumberSlot, Slot
from ..language.source import Alt, Opt, Ref, Rep, Seq, Word

__all__ = ["WordAutomaton", "TokenSpeller", "Spelling", "LEAVE_OUT"]

LEAVE_OUT = ("opener", "closer", "joiner")  # as pocketsphinx_engine.SPEECH_LEAVE_OUT: one command per utterance
MAX_DEPTH = 12  # rule references followed inline before a path is cut (the grammar's rules nest about 5 deep)


class WordAutomaton:
    """The grammar's `top` rule as a nondeterministic automaton over words (Thompson's construction)."""

    def __init__(self, grammar: Grammar, top: str = "command", leave_out: Sequence[str] = LEAVE_OUT) -> None:
        self.grammar, self.leave_out = grammar, set(leave_out)
        self._words: list[list[tuple[str, int]]] = []
        self._empty: list[list[int]] = []
        first = self._state()
        self.accept = self._build(grammar.rules[top], first, 0)
        if self.accept is None:
            raise ValueError(f"the rule <{top}> has no sentence")
        self._closures: dict[int, frozenset[int]] = {}
        self.start = self._closure({first})
        self._steps: dict[tuple[frozenset[int], str], frozenset[int]] = {}
        self._next: dict[frozenset[int], dict[str, frozenset[int]]] = {}

    @property
    def size(self) -> int:
        return len(self._words)

    def _state(self) -> int:
        self._words.append([])
        self._empty.append([])
        return len(self._words) - 1

    def _build(self, node, state: int, depth: int) -> int | None:
        """Add `node` from `state`; the state it ends in, or None when it has no sentence (cut too deep)."""
        if isinstance(node, Word):
            end = self._state()
            self._words[state].append((node.text, end))
            return end
        if isinstance(node, Ref):
            if node.name in self.leave_out:
                return state
            slot = self.grammar.slots.get(node.name)
            if slot is not None:
                return self._build(Alt(tuple(Seq(tuple(Word(w) for w in phrase.split())) for phrase in _phrases(slot))), state,
                                   depth)
            if depth >= MAX_DEPTH:
                return None
            return self._build(self.grammar.rules[node.name], state, depth + 1)
        if isinstance(node, Seq):
            for item in node.items:
                state = self._build(item, state, depth)
                if state is None:
                    return None
            return state
        if isinstance(node, Alt):
            end, any_option = self._state(), False
            for option in node.options:
                begin = self._state()  # a fresh start, so a loop around one option cannot enter another
                self._empty[state].append(begin)
                finish = self._build(option, begin, depth)
                if finish is not None:
                    self._empty[finish].append(end)
                    any_option = True
            return end if any_option else None
        if isinstance(node, (Opt, Rep)):
            begin, end = self._state(), self._state()
            self._empty[state].append(begin)
            finish = self._build(node.item, begin, depth)
            if finish is None and isinstance(node, Rep) and node.minimum > 0:
                return None
            if finish is not None:
                self._empty[finish].append(end)
                if isinstance(node, Rep):
                    self._empty[finish].append(begin)  # once more
            if isinstance(node, Opt) or node.minimum == 0:
                self._empty[state].append(end)  # not at all
            return end
        raise TypeError(f"unknown grammar node {node!r}")

    def _closure(self, states: Iterable[int]) -> frozenset[int]:
        seen, todo = set(states), list(states)
        while todo:
            for nxt in self._empty[todo.pop()]:
                if nxt not in seen:
                    seen.add(nxt)
                    todo.append(nxt)
        return frozenset(seen)

    def next_words(self, states: frozenset[int]) -> dict[str, frozenset[int]]:
        """Each word that may come next, with the states after it."""
        found = self._next.get(states)
        if found is None:
            targets: dict[str, set[int]] = {}
            for state in states:
                for word, end in self._words[state]:
                    targets.setdefault(word, set()).add(end)
            found = self._next[states] = {word: self._closure(ends) for word, ends in targets.items()}
        return found

    def accepts(self, states: frozenset[int]) -> bool:
        return self.accept in states

    def contains(self, words: Sequence[str]) -> bool:
        return self._accepts_from(self.start, words)

    def one_word_away(self, words: Sequence[str]) -> list[tuple[str, ...]]:
        """The sentences that are `words` with one word left out or put in another's place ("remove tap three" ->
        "remove step three"): what a decoder that misheard one word meant, when it was a command at all."""
        found: list[tuple[str, ...]] = []
        words = tuple(words)
        for i in range(len(words)):
            if self.contains(words[:i] + words[i + 1:]):
                found.append(words[:i] + words[i + 1:])
        states = self.start
        for i, heard in enumerate(words):
            for word, after in self.next_words(states).items():
                if word != heard and self._accepts_from(after, words[i + 1:]):
                    found.append(words[:i] + (word,) + words[i + 1:])
            states = self.next_words(states).get(heard)
            if states is None:
                break  # past a word the grammar cannot say here, only this one could have been replaced
        return found

    def _accepts_from(self, states: frozenset[int], words: Sequence[str]) -> bool:
        for word in words:
            states = self.next_words(states).get(word)
            if states is None:
                return False
        return self.accepts(states)


def _phrases(slot) -> list[str]:
    if isinstance(slot, (Slot, FreeSlot, NumberSlot)):
        return slot.sentences()
    return list(slot.sentences())


@dataclass(frozen=True)
class Spelling:
    """Where a decoder is in spelling a sentence: the words so far, the automaton's states after them,
    the tokens of the word being spelled, and whether punctuation was just written."""

    words: tuple[str, ...]
    states: frozenset[int]
    partial: tuple[int, ...] = ()
    punctuated: bool = False


class TokenSpeller:
    """The automaton's words as token sequences: what may come next from a point of a sentence.

    `encode` turns text into token ids (Whisper's tokenizer). A point is a
    tuple of `Spelling`s, since two words may share their first tokens.
    """

    def __init__(self, automaton: WordAutomaton, encode: Callable[[str], list[int]], punctuation: Sequence[str] = (",", ".", "?", "!")) -> None:
        self.automaton = automaton
        self._encode = encode
        self._spellings: dict[str, list[tuple[int, ...]]] = {}
        self.punctuation = {ids[0] for ids in (encode(mark) for mark in punctuation) if len(ids) == 1}
        self._allowed: dict[tuple[Spelling, ...], dict[int, tuple[Spelling, ...]]] = {}

    def spellings(self, word: str) -> list[tuple[int, ...]]:
        """The ways a word may be written: " word", " Word", and digits for a number word."""
        found = self._spellings.get(word)
        if found is None:
            forms = [" " + word, " " + word[:1].upper() + word[1:]]
            if word in NUMBER_WORDS:
                forms.append(" " + str(NUMBER_WORDS[word]))
            found = self._spellings[word] = list(dict.fromkeys(tuple(self._encode(form)) for form in forms))
        return found

    def start(self) -> tuple[Spelling, ...]:
        return (Spelling((), self.automaton.start),)

    def allowed(self, point: tuple[Spelling, ...]) -> dict[int, tuple[Spelling, ...]]:
        """Each token that may come next, with the point after it."""
        found = self._allowed.get(point)
        if found is not None:
            return found
        nexts: dict[int, list[Spelling]] = {}
        for spelling in point:
            if not spelling.partial and spelling.words and not spelling.punctuated:
                for mark in self.punctuation:
                    nexts.setdefault(mark, []).append(Spelling(spelling.words, spelling.states, (), True))
            done = len(spelling.partial)
            for word, after in self.automaton.next_words(spelling.states).items():
                for tokens in self.spellings(word):
                    if len(tokens) > done and tokens[:done] == spelling.partial:
                        token = tokens[done]
                        if len(tokens) == done + 1:
                            nexts.setdefault(token, []).append(Spelling(spelling.words + (word,), after))
                        else:
                            nexts.setdefault(token, []).append(Spelling(spelling.words, spelling.states, tokens[:done + 1]))
        found = self._allowed[point] = {token: tuple(dict.fromkeys(options)) for token, options in nexts.items()}
        return found

    def may_end(self, point: tuple[Spelling, ...]) -> bool:
        return any(not s.partial and s.words and self.automaton.accepts(s.states) for s in point)

    def words(self, point: tuple[Spelling, ...]) -> tuple[str, ...] | None:
        """The sentence a finished point spells (the first reading, when there are two), or None."""
        for spelling in point:
            if not spelling.partial and spelling.words and self.automaton.accepts(spelling.states):
                return spelling.words
        return None

    def follow(self, tokens: Sequence[int]) -> tuple[Spelling, ...] | None:
        """The point after `tokens` from the start, or None when they leave the grammar."""
        point = self.start()
        for token in tokens:
            point = self.allowed(point).get(token)
            if point is None:
                return None
        return point

    def tokens(self, words: Sequence[str]) -> list[int]:
        """A sentence's words in their first spelling (lower case)."""
        return [token for word in words for token in self.spellings(word)[0]]
