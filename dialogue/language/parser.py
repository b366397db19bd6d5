"""Parsing a token list with the grammar's rules and slots: a `Match` tree, or where it stopped.

Parsing gives a generic tree of `Match` nodes, one per rule reference, each
with the words it covered; `dialogue.language.interpreter` gives them
meaning. Among several complete parses the first in the grammar's order
wins: alternatives are tried left to right, optional parts are tried present
before absent, and repeats take as many items as they can.

Every (node, position) is matched once (memoised), so the parser stays fast
on long compound phrases. When nothing parses, the `ParseFailure` says how
far any reading got: the furthest word no rule could take, and what the
grammar would have taken there (lark's `UnexpectedInput` habit).
"""

from __future__ import annotations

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


Results = list[tuple[int, tuple[Match, ...]]]  # (where a reading ends, the matches it made), in grammar order


class _Parser(Fold[Results]):
    def __init__(self, rules: Mapping[str, Node], slots: Mapping[str, SlotLike], tokens: Sequence[str]) -> None:
        self.rules, self.slots, self.tokens = rules, slots, list(tokens)
        self.memo: dict[tuple, Results] = {}
        self.furthest, self.expected = -1, {}  # the furthest position a word or slot was tried and missed

    def __call__(self, node: Node, pos: int) -> Results:  # type: ignore[override]
        key = (id(node), pos)
        memo = self.memo
        if key in memo:
            return memo[key]
        memo[key] = []  # guards against left recursion (the source has none)
        results = memo[key] = self.table[type(node)](self, node, pos)
        return results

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
            found = [(end, (Match(node.name, pos, end, (), value, tuple(tokens[pos:end])),))
                     for end, value in slot.match(tokens, pos)]
            if not found and pos >= self.furthest:
                self._missed(pos, f"<{node.name}>")
            return found
        return [(end, (Match(node.name, pos, end, children, None, tuple(tokens[pos:end])),))
                for end, children in self(self.rules[node.name], pos)]

    def seq(self, node: Seq, pos: int) -> Results:
        partial: Results = [(pos, ())]
        for item in node.items:
            partial = [(end, kids + more) for start, kids in partial for end, more in self(item, start)]
            if not partial:
                break
        return partial

    def alt(self, node: Alt, pos: int) -> Results:
        return [result for option in node.options for result in self(option, pos)]

    def opt(self, node: Opt, pos: int) -> Results:
        return self(node.item, pos) + [(pos, ())]

    def rep(self, node: Rep, pos: int, done: int = 0) -> Results:
        """Greedy with backtracking, like a regular expression: each item as long as it can be, then more items."""
        key = (id(node), pos, min(done, node.minimum))
        if key in self.memo:
            return self.memo[key]
        self.memo[key] = []
        results: Results = []
        for end, kids in self(node.item, pos):
            if end > pos:
                results.extend((last, kids + more) for last, more in self.rep(node, end, done + 1))
        if done >= node.minimum:
            results.append((pos, ()))
        self.memo[key] = results
        return results


def parse(rules: Mapping[str, Node], slots: Mapping[str, SlotLike], tokens: Sequence[str], rule: str) -> Match | ParseFailure:
    """The first complete parse of `tokens` as `rule`, or where every reading stopped."""
    parser = _Parser(rules, slots, tokens)
    readings = parser(Ref(rule), 0)
    for end, children in readings:
        if end == len(parser.tokens):
            return children[0]
    # A reading that ends early stopped at the word after it; usually the parser tried (and missed)
    # that word, but when the rule could take nothing more, that word is where it stopped.
    longest = max((end for end, _ in readings), default=0)
    if longest > parser.furthest:
        return ParseFailure(longest, parser.tokens[longest], ())
    at = max(parser.furthest, 0)
    return ParseFailure(at, parser.tokens[at] if at < len(parser.tokens) else None, tuple(parser.expected))
