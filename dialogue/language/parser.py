"""Parsing a token list with the grammar's rules and slots: a `Match` tree, or where it stopped.

Parsing gives a generic tree of `Match` nodes, one per rule reference, each
with the words it covered; `dialogue.language.interpreter` gives them
meaning. Among several complete parses the first in the grammar's order
wins: alternatives are tried left to right, optional parts are tried present
before absent, and repeats take as many items as they can.

Every (node, position) is matched once (memoised) and keeps only the first
reading for each end (later ones would go on the same way), so the work is
bounded by the grammar's size times the words, and repeats are worked out
without recursion: a phrase of a thousand commands is parsed in linear time
and no deeper than the grammar's own nesting. When nothing parses, the `ParseFailure` says how
far any reading got: the furthest word no rule could take, and what the
grammar would have taken there (lark's `UnexpectedInput` habit).
"""

from __future__ import annotations

import gc
from dataclasses import dataclass
from typing import Iterator, Mapping, Protocol, Sequence

from .source import Alt, Fold, Node, Opt, Ref, Rep, Seq, Word

__all__ = ["Match", "ParseFailure", "SlotLike", "parse"]


class SlotLike(Protocol):
    """What the parser and the exports need of a slot (see `dialogue.language.vocabulary`)."""

    def match(self, tokens: Sequence[str], pos: int) -> Iterator[tuple[int, object]]: ...
    def words(self) -> set[str]: ...
    def sentences(self) -> list[str]: ...


@dataclass(frozen=True)
class Match:
    """One rule (or slot) and the words it covered."""

    rule: str
    start: int
    end: int
    children: tuple["Match", ...] = ()
    value: object = None  # for slots: what the phrase stands for
    words: tuple[str, ...] = ()

    def find(self, rule: str) -> "Match | None":
        """The first descendant (or self) for `rule`, depth first."""
        if self.rule == rule:
            return self
        for child in self.children:
            found = child.find(rule)
            if found is not None:
                return found
        return None

    def find_all(self, rule: str) -> list["Match"]:
        found = [self] if self.rule == rule else []
        for child in self.children:
            found.extend(child.find_all(rule))
        return found

    def child(self, *rules: str) -> "Match | None":
        """The first direct child for any of `rules`."""
        return next((c for c in self.children if c.rule in rules), None)

    @property
    def text(self) -> str:
        return " ".join(self.words)


@dataclass(frozen=True)
class ParseFailure:
    """Where parsing stopped: the furthest word no reading could take, and what could have come there."""

    position: int  # 0-based index of that word; the number of words when the phrase ended too soon
    word: str | None  # the word, or None when the phrase ended too soon
    expected: tuple[str, ...]  # words, and slots as "<action>", in the order the grammar tried them

    def describe(self, limit: int = 5) -> str:
        """ "After 'add reach object', 'banana' (word 4) did not fit; expected 'and', 'then', ..." """
        shown = ", ".join(f"'{e}'" if not e.startswith("<") else e for e in self.expected[:limit])
        more = ", ..." if len(self.expected) > limit else ""
        where = f"'{self.word}' (word {self.position + 1}) did not fit" if self.word is not None else "the phrase ended"
        return f"{where}; expected {shown}{more}." if shown else f"{where}."


# The matches a reading made, as a tree of pairs joined in O(1) and flattened once, when a rule's Match is made.
Kids = tuple  # () | (Match,) | (Kids, Kids) joined
Results = list[tuple[int, Kids]]  # (where a reading ends, the matches it made): one per end, in grammar order


class _Pending:
    """A rule's reading whose Match is made only if a complete parse uses it (most readings are dropped)."""

    __slots__ = ("rule", "start", "end", "kids", "tokens", "made")

    def __init__(self, rule: str, start: int, end: int, kids: Kids, tokens: list[str]) -> None:
        self.rule, self.start, self.end, self.kids, self.tokens = rule, start, end, kids, tokens
        self.made: Match | None = None

    def match(self) -> Match:
        if self.made is None:
            self.made = Match(self.rule, self.start, self.end, _flatten(self.kids), None,
                              tuple(self.tokens[self.start:self.end]))
        return self.made


def _join(left: Kids, right: Kids) -> Kids:
    return right if not left else left if not right else (left, right)


def _flatten(kids: Kids) -> tuple[Match, ...]:
    out: list[Match] = []
    stack = [kids]
    while stack:  # iterative: a long repeat must not recurse once per item
        item = stack.pop()
        if not item:
            continue
        if isinstance(item[0], Match):
            out.append(item[0])
        elif isinstance(item[0], _Pending):
            out.append(item[0].match())  # nested no deeper than the grammar's rules
        else:
            stack.append(item[1])
            stack.append(item[0])
    return tuple(out)


def _first_per_end(results) -> Results:
    """The first reading for each end. Readings that end at the same word go on identically, so the
    first complete parse is the same, and each node keeps at most one reading per word: linear, not exponential."""
    seen: dict[int, Kids] = {}
    for end, kids in results:
        if end not in seen:
            seen[end] = kids
    return list(seen.items())


class _Parser(Fold[Results]):
    def __init__(self, rules: Mapping[str, Node], slots: Mapping[str, SlotLike], tokens: Sequence[str]) -> None:
        self.rules, self.slots, self.tokens = rules, slots, list(tokens)
        self.memo: dict[tuple, Results] = {}
        self.furthest, self.expected = -1, {}  # the furthest position a word or slot was tried and missed
        self.starts: dict[int, tuple[frozenset[str] | None, bool, tuple[str, ...]]] = {}

    def __call__(self, node: Node, pos: int) -> Results:  # type: ignore[override]
        key = (id(node), pos)
        memo = self.memo
        if key in memo:
            return memo[key]
        if pos < len(self.tokens):
            # A node that must take a word, and cannot begin with this one, is not tried: what it
            # would have tried is noted as missed all the same, so failures say the same.
            first, nullable, tries = self._starts(node)
            if not nullable and first is not None and self.tokens[pos] not in first:
                if pos >= self.furthest:
                    for what in tries:
                        self._missed(pos, what)
                memo[key] = []
                return memo[key]
        memo[key] = []  # guards against left recursion (the source has none)
        results = memo[key] = self.table[type(node)](self, node, pos)
        return results

    def _starts(self, node: Node) -> tuple[frozenset[str] | None, bool, tuple[str, ...]]:
        """(the words `node` can begin with, None for any; whether it can take no words; what it tries first)."""
        key = id(node)
        found = self.starts.get(key)
        if found is not None:
            return found
        self.starts[key] = (None, True, ())  # a guard; the source has no left recursion
        kind = type(node)
        if kind is Word:
            found = (frozenset((node.text,)), False, (node.text,))
        elif kind is Ref:
            slot = self.slots.get(node.name)
            if slot is None:
                found = self._starts(self.rules[node.name])
            else:
                first_words = getattr(slot, "first_words", None)  # a closed list; numbers and free words: any
                found = (frozenset(first_words()) if first_words else None, False, (f"<{node.name}>",))
        elif kind is Opt or kind is Rep:
            first, nullable, tries = self._starts(node.item)
            found = (first, kind is Opt or node.minimum == 0 or nullable, tries)
        else:
            parts = [self._starts(item) for item in (node.items if kind is Seq else node.options)]
            if kind is Seq:
                upto = next((i for i, part in enumerate(parts) if not part[1]), None)
                parts, nullable = (parts, True) if upto is None else (parts[: upto + 1], False)
            else:
                nullable = any(part[1] for part in parts)
            firsts = [part[0] for part in parts]
            first = None if any(f is None for f in firsts) else frozenset().union(*firsts)
            found = (first, nullable, tuple(what for part in parts for what in part[2]))
        self.starts[key] = found
        return found

    def _missed(self, pos: int, what: str) -> None:
        if pos > self.furthest:
            self.furthest, self.expected = pos, {}
        self.expected.setdefault(what, None)

    def word(self, node: Word, pos: int) -> Results:
        if pos < len(self.tokens) and self.tokens[pos] == node.text:
            return [(pos + 1, ())]
        if pos >= self.furthest:
            self._missed(pos, node.text)
        return []

    def ref(self, node: Ref, pos: int) -> Results:
        tokens, slot = self.tokens, self.slots.get(node.name)
        if slot is not None:
            found = _first_per_end((end, (Match(node.name, pos, end, (), value, tuple(tokens[pos:end])),))
                                   for end, value in slot.match(tokens, pos))
            if not found and pos >= self.furthest:
                self._missed(pos, f"<{node.name}>")
            return found
        return [(end, (_Pending(node.name, pos, end, kids, tokens),)) for end, kids in self(self.rules[node.name], pos)]

    def seq(self, node: Seq, pos: int) -> Results:
        partial: Results = [(pos, ())]
        for item in node.items:
            partial = _first_per_end((end, _join(kids, more)) for start, kids in partial for end, more in self(item, start))
            if not partial:
                break
        return partial

    def alt(self, node: Alt, pos: int) -> Results:
        return _first_per_end(result for option in node.options for result in self(option, pos))

    def opt(self, node: Opt, pos: int) -> Results:
        return _first_per_end(self(node.item, pos) + [(pos, ())])

    def rep(self, node: Rep, pos: int) -> Results:
        """Greedy with backtracking, like a regular expression: each item as long as it can be, then more items.

        The readings are walked depth first with an explicit stack (a phrase of a thousand commands
        goes no deeper than one), and each (position, count) is entered once: the first visit is
        on the earliest reading through it, so a later visit could only repeat ends already found.
        """
        results: Results = []
        found: set[int] = set()
        entered: set[tuple[int, int]] = set()
        stack: list[tuple[bool, int, int, Kids]] = [(False, pos, 0, ())]
        while stack:
            ends_here, at, done, path = stack.pop()
            if ends_here:
                if at not in found:
                    found.add(at)
                    results.append((at, path))
                continue
            if (at, done) in entered:
                continue
            entered.add((at, done))
            if done >= node.minimum:
                stack.append((True, at, done, path))  # after every longer reading from here
            after = min(done + 1, node.minimum)
            for end, kids in reversed(self(node.item, at)):
                if end > at:
                    stack.append((False, end, after, _join(path, kids)))
        return results


def parse(rules: Mapping[str, Node], slots: Mapping[str, SlotLike], tokens: Sequence[str], rule: str) -> Match | ParseFailure:
    """The first complete parse of `tokens` as `rule`, or where every reading stopped."""
    parser = _Parser(rules, slots, tokens)
    collecting = gc.isenabled()
    gc.disable()  # the memo is many small tuples that all live until the end: collecting them meanwhile is wasted work
    try:
        readings = parser(Ref(rule), 0)
    finally:
        if collecting:
            gc.enable()
    for end, children in readings:
        if end == len(parser.tokens):
            return children[0].match()  # a rule's reading is one (pending) Match
    # A reading that ends early stopped at the word after it; usually the parser tried (and missed)
    # that word, but when the rule could take nothing more, that word is where it stopped.
    longest = max((end for end, _ in readings), default=0)
    if longest > parser.furthest:
        return ParseFailure(longest, parser.tokens[longest], ())
    at = max(parser.furthest, 0)
    return ParseFailure(at, parser.tokens[at] if at < len(parser.tokens) else None, tuple(parser.expected))
