"""The grammar source (grammars/btuf.jsgf) as a parser, a JSGF grammar and a phrase list.

The source is a subset of JSGF: rules of words, ``<references>``,
alternatives ``|``, groups ``( )``, optionals ``[ ]`` and repeats ``*``/``+``.
Slots (`<action>`, `<condition>`, ...) are not defined in the source; the
caller fills them from the skill registry and the tree store, so a newly
registered skill can be said at once.

Parsing gives a generic tree of `Match` nodes, one per rule reference, each
with the words it covered; `dialogue.language.intents` gives them meaning. Among
several complete parses the first in the grammar's order wins: alternatives
are tried left to right, optional parts are tried present before absent, and
repeats take as many items as they can.
"""

from __future__ import annotations

import random
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator, Mapping, Sequence

__all__ = ["Grammar", "GrammarError", "Match", "Slot", "FreeSlot", "NumberSlot", "source_path", "normalise"]


def source_path() -> Path:
    from importlib import resources  # the grammar ships in the `grammars` package, in a checkout or a wheel
    return Path(str(resources.files("grammars").joinpath("btuf.jsgf")))


class GrammarError(Exception):
    """The grammar source is malformed (a bug in grammars/, never the user's fault)."""


# -- the grammar's parts --------------------------------------------------------------------


@dataclass(frozen=True)
class Word:
    text: str


@dataclass(frozen=True)
class Ref:
    name: str


@dataclass(frozen=True)
class Seq:
    items: tuple


@dataclass(frozen=True)
class Alt:
    options: tuple


@dataclass(frozen=True)
class Opt:
    item: object


@dataclass(frozen=True)
class Rep:
    item: object
    minimum: int  # 0 for *, 1 for +


# -- slots ------------------------------------------------------------------------------------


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


NUMBER_WORDS = {
    "one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7, "eight": 8, "nine": 9,
    "ten": 10, "eleven": 11, "twelve": 12, "thirteen": 13, "fourteen": 14, "fifteen": 15, "sixteen": 16,
    "seventeen": 17, "eighteen": 18, "nineteen": 19, "twenty": 20,
}
ORDINAL_WORDS = {
    "first": 1, "second": 2, "third": 3, "fourth": 4, "fifth": 5, "sixth": 6, "seventh": 7, "eighth": 8,
    "ninth": 9, "tenth": 10, "eleventh": 11, "twelfth": 12,
}
_DIGITS = re.compile(r"^\d{1,3}(\.\d{1,3})*$")
_ORDINAL_DIGITS = re.compile(r"^(\d{1,3})(st|nd|rd|th)$")


@dataclass
class NumberSlot:
    """Numbers in digits or words; "2.1" and "two point one" are the step inside step 2."""

    ordinal: bool = False

    def _one(self, token: str) -> int | None:
        if self.ordinal:
            found = _ORDINAL_DIGITS.match(token)
            return int(found.group(1)) if found else ORDINAL_WORDS.get(token)
        if token.isdigit() and len(token) <= 3:
            return int(token)
        return NUMBER_WORDS.get(token)

    def match(self, tokens: Sequence[str], pos: int) -> Iterator[tuple[int, object]]:
        if pos >= len(tokens):
            return
        token = tokens[pos]
        if not self.ordinal and _DIGITS.match(token) and "." in token:
            yield pos + 1, tuple(int(p) for p in token.split("."))
            return
        first = self._one(token)
        if first is None:
            return
        if not self.ordinal:
            path, end = [first], pos + 1
            while end + 1 < len(tokens) and tokens[end] == "point" and self._one(tokens[end + 1]) is not None:
                path.append(self._one(tokens[end + 1]))
                end += 2
            if len(path) > 1:
                yield end, tuple(path)
        yield pos + 1, (first,)

    def words(self) -> set[str]:
        return set(ORDINAL_WORDS if self.ordinal else NUMBER_WORDS) | (set() if self.ordinal else {"point"})

    def sentences(self) -> list[str]:
        table = ORDINAL_WORDS if self.ordinal else NUMBER_WORDS
        return [w for w, n in table.items() if n <= 10]


# -- the parse tree ----------------------------------------------------------------------------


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


# -- reading the source -----------------------------------------------------------------------

_TOKEN = re.compile(r"\s*(<[a-z_]+>|[|()\[\]*+=;]|[a-z']+)")


def _strip_comments(text: str) -> str:
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    text = re.sub(r"//[^\n]*", " ", text)
    lines = [line for line in text.splitlines() if not line.strip().startswith(("#JSGF", "grammar "))]
    return "\n".join(lines)


def _read_rules(text: str) -> tuple[dict[str, object], list[str]]:
    rules: dict[str, object] = {}
    public: list[str] = []
    for statement in _strip_comments(text).split(";"):
        statement = statement.strip()
        if not statement:
            continue
        is_public = statement.startswith("public ")
        statement = statement.removeprefix("public ").strip()
        head, sep, body = statement.partition("=")
        name = head.strip()
        if not sep or not re.fullmatch(r"<[a-z_]+>", name):
            raise GrammarError(f"cannot read the rule starting {statement[:40]!r}")
        tokens = _tokens(body)
        expansion, rest = _alternatives(tokens, 0)
        if rest != len(tokens):
            raise GrammarError(f"rule {name}: unexpected {tokens[rest]!r}")
        rules[name[1:-1]] = expansion
        if is_public:
            public.append(name[1:-1])
    return rules, public


def _tokens(body: str) -> list[str]:
    tokens, pos = [], 0
    body = body.strip()
    while pos < len(body):
        found = _TOKEN.match(body, pos)
        if not found:
            raise GrammarError(f"cannot read {body[pos:pos + 20]!r}")
        tokens.append(found.group(1))
        pos = found.end()
        while pos < len(body) and body[pos].isspace():
            pos += 1
    return tokens


def _alternatives(tokens: list[str], pos: int) -> tuple[object, int]:
    options = []
    item, pos = _sequence(tokens, pos)
    options.append(item)
    while pos < len(tokens) and tokens[pos] == "|":
        item, pos = _sequence(tokens, pos + 1)
        options.append(item)
    return (options[0] if len(options) == 1 else Alt(tuple(options))), pos


def _sequence(tokens: list[str], pos: int) -> tuple[object, int]:
    items = []
    while pos < len(tokens) and tokens[pos] not in ("|", ")", "]"):
        token = tokens[pos]
        if token == "(":
            item, pos = _alternatives(tokens, pos + 1)
            pos = _expect(tokens, pos, ")")
        elif token == "[":
            inner, pos = _alternatives(tokens, pos + 1)
            pos = _expect(tokens, pos, "]")
            item = Opt(inner)
        elif token.startswith("<"):
            item, pos = Ref(token[1:-1]), pos + 1
        elif token in ("*", "+", "=", ";"):
            raise GrammarError(f"unexpected {token!r}")
        else:
            item, pos = Word(token), pos + 1
        while pos < len(tokens) and tokens[pos] in ("*", "+"):
            item, pos = Rep(item, 0 if tokens[pos] == "*" else 1), pos + 1
        items.append(item)
    if not items:
        raise GrammarError("an empty alternative")
    return (items[0] if len(items) == 1 else Seq(tuple(items))), pos


def _expect(tokens: list[str], pos: int, closing: str) -> int:
    if pos >= len(tokens) or tokens[pos] != closing:
        raise GrammarError(f"missing {closing!r}")
    return pos + 1


def normalise(text: str) -> list[str]:
    """Lower case words; punctuation dropped, but "2.1" and "it's" kept whole."""
    text = text.lower().replace("’", "'")
    text = re.sub(r"(?<!\d)\.|\.(?!\d)", " ", text)
    text = re.sub(r"[^a-z0-9.' ]+", " ", text)
    text = re.sub(r"\b(it|that|what|let)'s\b", lambda m: {"it": "it is", "that": "that is", "what": "what is", "let": "let us"}[m.group(1)], text)
    text = text.replace("'", "")
    return text.split()


# -- the grammar --------------------------------------------------------------------------------


class Grammar:
    """The rules of the source plus the slots; parses token lists and exports itself."""

    def __init__(self, source: str, slots: Mapping[str, object]) -> None:
        self.rules, public = _read_rules(source)
        if not public:
            raise GrammarError("no public rule")
        self.top = public[0]
        self.slots = dict(slots)
        missing = {r for r in self._references() if r not in self.rules and r not in self.slots}
        if missing:
            raise GrammarError(f"rules used but neither defined nor slots: {', '.join(sorted(missing))}")

    @classmethod
    def from_file(cls, slots: Mapping[str, object], path: Path | None = None) -> "Grammar":
        return cls((path or source_path()).read_text(encoding="utf-8"), slots)

    def _references(self) -> set[str]:
        found: set[str] = set()

        def walk(node) -> None:
            if isinstance(node, Ref):
                found.add(node.name)
            elif isinstance(node, (Seq, Alt)):
                for child in node.items if isinstance(node, Seq) else node.options:
                    walk(child)
            elif isinstance(node, (Opt, Rep)):
                walk(node.item)

        for expansion in self.rules.values():
            walk(expansion)
        return found

    # -- parsing ---------------------------------------------------------------------------

    def parse(self, tokens: Sequence[str], rule: str | None = None) -> Match | None:
        """The first complete parse of `tokens`, or None."""
        tokens = list(tokens)
        memo: dict[tuple[int, int], list[tuple[int, tuple[Match, ...]]]] = {}
        for end, children in self._match(Ref(rule or self.top), tokens, 0, memo):
            if end == len(tokens):
                return children[0]
        return None

    def _match(self, node, tokens, pos, memo) -> list[tuple[int, tuple[Match, ...]]]:
        key = (id(node), pos)
        if key in memo:
            return memo[key]
        memo[key] = []  # guards against left recursion (the source has none)
        results: list[tuple[int, tuple[Match, ...]]] = []
        if isinstance(node, Word):
            if pos < len(tokens) and tokens[pos] == node.text:
                results.append((pos + 1, ()))
        elif isinstance(node, Ref):
            slot = self.slots.get(node.name)
            if slot is not None:
                for end, value in slot.match(tokens, pos):
                    results.append((end, (Match(node.name, pos, end, (), value, tuple(tokens[pos:end])),)))
            else:
                for end, children in self._match(self.rules[node.name], tokens, pos, memo):
                    results.append((end, (Match(node.name, pos, end, children, None, tuple(tokens[pos:end])),)))
        elif isinstance(node, Seq):
            partial = [(pos, ())]
            for item in node.items:
                partial = [(end, kids + more) for start, kids in partial for end, more in self._match(item, tokens, start, memo)]
                if not partial:
                    break
            results = partial
        elif isinstance(node, Alt):
            for option in node.options:
                results.extend(self._match(option, tokens, pos, memo))
        elif isinstance(node, Opt):
            results = self._match(node.item, tokens, pos, memo) + [(pos, ())]
        elif isinstance(node, Rep):
            results = self._repeat(node, tokens, pos, memo)
        memo[key] = results
        return results

    def _repeat(self, node: Rep, tokens, pos, memo, done: int = 0):
        """Greedy with backtracking, like a regular expression: each item as long as it can be, then more items."""
        key = (id(node), pos, min(done, node.minimum))
        if key in memo:
            return memo[key]
        memo[key] = []
        results = []
        for end, kids in self._match(node.item, tokens, pos, memo):
            if end > pos:
                results.extend((last, kids + more) for last, more in self._repeat(node, tokens, end, memo, done + 1))
        if done >= node.minimum:
            results.append((pos, ()))
        memo[key] = results
        return results

    # -- vocabulary and exports ------------------------------------------------------------

    def words(self) -> set[str]:
        """Every word the grammar can use (slots included)."""
        found: set[str] = set()

        def walk(node) -> None:
            if isinstance(node, Word):
                found.add(node.text)
            elif isinstance(node, Seq):
                for child in node.items:
                    walk(child)
            elif isinstance(node, Alt):
                for child in node.options:
                    walk(child)
            elif isinstance(node, (Opt, Rep)):
                walk(node.item)

        for expansion in self.rules.values():
            walk(expansion)
        for slot in self.slots.values():
            found |= slot.words()
        return found

    def to_jsgf(self, name: str = "btuf", leave_out: tuple[str, ...] = ()) -> str:
        """The grammar as JSGF with every slot written out, for PocketSphinx.

        `leave_out` names rules to drop wherever they are optional (the
        politeness around commands, say), for a leaner speech grammar.
        """
        lines = ["#JSGF V1.0;", "", f"grammar {name};", ""]
        for rule, expansion in self.rules.items():
            if rule in leave_out:
                continue
            pruned = _prune(expansion, set(leave_out))
            if pruned is None:
                raise GrammarError(f"leaving out {', '.join(leave_out)} leaves nothing of <{rule}>")
            prefix = "public " if rule == self.top else ""
            lines.append(f"{prefix}<{rule}> = {_jsgf(pruned)};")
        for slot_name, slot in self.slots.items():
            sentences = sorted(set(slot.sentences()))
            lines.append(f"<{slot_name}> = {' | '.join(sentences) if sentences else '<VOID>'};")
        return "\n".join(lines) + "\n"

    def sentences(self, per_command: int = 300, seed: int = 0) -> list[str]:
        """Sentences of the language, for Vosk's phrase list and for snapping lines to the grammar.

        The language is unbounded, so this is a fixed sample that covers it:
        for each kind of command, `per_command` random sentences in which
        optional words appear now and then, repeats mostly once, and every
        slot phrase takes its turn (so each skill name is in the list).
        Openers and closers are left out. The same seed gives the same list.
        """
        rng = random.Random(seed)
        turns: dict[str, int] = {}

        def generate(node, depth: int) -> list[str]:
            if isinstance(node, Word):
                return [node.text]
            if isinstance(node, Ref):
                slot = self.slots.get(node.name)
                if slot is not None:
                    phrases = slot.sentences()
                    if not phrases:
                        return []
                    turn = turns.get(node.name, 0)
                    turns[node.name] = turn + 1
                    return phrases[turn % len(phrases)].split()
                if node.name in ("opener", "closer", "joiner") or depth > 20:
                    return []
                return generate(self.rules[node.name], depth + 1)
            if isinstance(node, Seq):
                return [w for item in node.items for w in generate(item, depth)]
            if isinstance(node, Alt):
                return generate(rng.choice(node.options), depth)
            if isinstance(node, Opt):
                return generate(node.item, depth) if rng.random() < 0.25 else []
            if isinstance(node, Rep):
                count = 1 + (rng.random() < 0.3)
                if node.minimum == 0 and rng.random() < 0.6:
                    count = 0
                return [w for _ in range(count) for w in generate(node.item, depth)]
            return []

        command = self.rules["command"]
        out: list[str] = []
        for option in command.options if isinstance(command, Alt) else (command,):
            out.extend(" ".join(generate(option, 0)) for _ in range(per_command))
        return list(dict.fromkeys(s for s in out if s))


def _prune(node, leave_out: set[str]):
    """`node` without references to `leave_out`; None when nothing is left that must match."""
    if isinstance(node, Ref):
        return None if node.name in leave_out else node
    if isinstance(node, Word):
        return node
    if isinstance(node, Opt):
        inner = _prune(node.item, leave_out)
        return Opt(inner) if inner is not None else _EMPTY
    if isinstance(node, Rep):
        inner = _prune(node.item, leave_out)
        if inner is None or inner is _EMPTY:
            return _EMPTY if node.minimum == 0 else None
        return Rep(inner, node.minimum)
    if isinstance(node, Seq):
        items = []
        for item in node.items:
            pruned = _prune(item, leave_out)
            if pruned is None:
                return None
            if pruned is not _EMPTY:
                items.append(pruned)
        return Seq(tuple(items)) if len(items) > 1 else (items[0] if items else _EMPTY)
    if isinstance(node, Alt):
        options = [o for o in (_prune(o, leave_out) for o in node.options) if o is not None and o is not _EMPTY]
        return Alt(tuple(options)) if len(options) > 1 else (options[0] if options else None)
    return node


_EMPTY = Seq(())  # what is left of an optional part that was left out


def _jsgf(node) -> str:
    if isinstance(node, Word):
        return node.text
    if isinstance(node, Ref):
        return f"<{node.name}>"
    if isinstance(node, Seq):
        return " ".join(_jsgf(i) if not isinstance(i, Alt) else f"({_jsgf(i)})" for i in node.items)
    if isinstance(node, Alt):
        return " | ".join(_jsgf(o) for o in node.options)
    if isinstance(node, Opt):
        return f"[{_jsgf(node.item)}]"
    if isinstance(node, Rep):
        inner = _jsgf(node.item)
        wrapped = inner if isinstance(node.item, (Word, Ref)) else f"({inner})"
        return wrapped + ("*" if node.minimum == 0 else "+")
    raise GrammarError(f"cannot write {node!r}")

