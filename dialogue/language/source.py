"""The grammar source (grammars/btuf.jsgf) read into node types, and the one walk over them.

The source is a subset of JSGF: rules of words, ``<references>``,
alternatives ``|``, groups ``( )``, optionals ``[ ]`` and repeats ``*``/``+``.
Reading it gives, per rule, a tree of the node types below. Every pass over
those trees (the parser, the exports, the check for undefined rules) is a
`Fold`: one dispatch on the node type, one method per type, so a new node
type is added in one place and every pass that forgets it fails loudly.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, ClassVar, Generic, TypeVar, Union

from ..errors import LanguageError

__all__ = [
    "GrammarError", "source_path", "read_rules", "Word", "Ref", "Seq", "Alt", "Opt", "Rep", "Node", "Fold", "EMPTY",
]

T = TypeVar("T")


class GrammarError(LanguageError):
    """The grammar source is malformed (a bug in grammars/, never the user's fault)."""


def source_path() -> Path:
    """grammars/btuf.jsgf, shipped in the `grammars` package, in a checkout or a wheel."""
    from importlib import resources

    return Path(str(resources.files("grammars").joinpath("btuf.jsgf")))


# -- the node types -----------------------------------------------------------------------


@dataclass(frozen=True)
class Word:
    text: str


@dataclass(frozen=True)
class Ref:
    """``<name>``: another rule, or a slot filled by the caller."""

    name: str


@dataclass(frozen=True)
class Seq:
    items: tuple["Node", ...]


@dataclass(frozen=True)
class Alt:
    options: tuple["Node", ...]


@dataclass(frozen=True)
class Opt:
    item: "Node"


@dataclass(frozen=True)
class Rep:
    item: "Node"
    minimum: int  # 0 for *, 1 for +


Node = Union[Word, Ref, Seq, Alt, Opt, Rep]
EMPTY = Seq(())  # matches nothing but always succeeds: what is left of an optional part left out


class Fold(Generic[T]):
    """A pass over grammar nodes: call it on a node; it calls the method for the node's type.

    A pass defines `word`, `ref`, `seq`, `alt`, `opt` and `rep`; each takes
    the node and whatever extra arguments the pass needs (the parser passes
    the position) and recurses by calling `self` on children. A pass that
    lacks one fails when its class is made, not halfway through a parse.
    """

    table: ClassVar[dict[type, Callable[..., Any]]]  # node type -> this pass's method for it

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        cls.table = {Word: cls.word, Ref: cls.ref, Seq: cls.seq, Alt: cls.alt, Opt: cls.opt, Rep: cls.rep}  # type: ignore[attr-defined]

    def __call__(self, node: Node, *args: Any) -> T:
        method = self.table.get(type(node))
        if method is None:
            raise GrammarError(f"not a grammar node: {node!r}")
        return method(self, node, *args)


# -- reading the source ---------------------------------------------------------------------

_TOKEN = re.compile(r"\s*(<[a-z_]+>|[|()\[\]*+=;]|[a-z']+)")


def read_rules(text: str) -> tuple[dict[str, Node], list[str]]:
    """The rules of a source by name (in source order), and the names of the public ones."""
    rules: dict[str, Node] = {}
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


def _strip_comments(text: str) -> str:
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    text = re.sub(r"//[^\n]*", " ", text)
    lines = [line for line in text.splitlines() if not line.strip().startswith(("#JSGF", "grammar "))]
    return "\n".join(lines)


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


def _alternatives(tokens: list[str], pos: int) -> tuple[Node, int]:
    options = []
    item, pos = _sequence(tokens, pos)
    options.append(item)
    while pos < len(tokens) and tokens[pos] == "|":
        item, pos = _sequence(tokens, pos + 1)
        options.append(item)
    return (options[0] if len(options) == 1 else Alt(tuple(options))), pos


def _sequence(tokens: list[str], pos: int) -> tuple[Node, int]:
    items: list[Node] = []
    while pos < len(tokens) and tokens[pos] not in ("|", ")", "]"):
        token = tokens[pos]
        item: Node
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
