"""What the grammar gives the recognisers: a JSGF grammar, a phrase list, and its words.

PocketSphinx takes the JSGF (`to_jsgf`, slots written out); Vosk takes a
phrase list (`sentences`, also what misheard or mistyped lines are snapped
to); both need the words (`words`, checked against a pronouncing
dictionary). Each is a `Fold` over the node types of `dialogue.language.source`.
"""

from __future__ import annotations

import random
from typing import Mapping

from .parser import SlotLike
from .source import EMPTY, Alt, Fold, GrammarError, Node, Opt, Ref, Rep, Seq, Word

__all__ = ["to_jsgf", "sentences", "words", "references"]

# Left out of the phrase list: politeness and joining words add nothing a recogniser needs to hear.
_NOT_SAMPLED = ("opener", "closer", "joiner")


class _Used(Fold[set[str]]):
    """The words a node uses, or the names it refers to."""

    def __init__(self, kind: type) -> None:
        self.kind = kind

    def word(self, node: Word) -> set[str]:
        return {node.text} if self.kind is Word else set()

    def ref(self, node: Ref) -> set[str]:
        return {node.name} if self.kind is Ref else set()

    def seq(self, node: Seq) -> set[str]:
        return set().union(*(self(item) for item in node.items))

    def alt(self, node: Alt) -> set[str]:
        return set().union(*(self(option) for option in node.options))

    def opt(self, node: Opt) -> set[str]:
        return self(node.item)

    def rep(self, node: Rep) -> set[str]:
        return self(node.item)


def references(rules: Mapping[str, Node]) -> set[str]:
    """Every rule or slot name the rules refer to."""
    used = _Used(Ref)
    return set().union(*(used(expansion) for expansion in rules.values()))


def words(rules: Mapping[str, Node], slots: Mapping[str, SlotLike]) -> set[str]:
    """Every word the grammar can use (slots included)."""
    used = _Used(Word)
    found = set().union(*(used(expansion) for expansion in rules.values()))
    for slot in slots.values():
        found |= slot.words()
    return found


# -- JSGF -------------------------------------------------------------------------------------


class _Pruned(Fold["Node | None"]):
    """A node without references to `leave_out`; None when nothing is left that must match."""

    def __init__(self, leave_out: set[str]) -> None:
        self.leave_out = leave_out

    def word(self, node: Word) -> Node | None:
        return node

    def ref(self, node: Ref) -> Node | None:
        return None if node.name in self.leave_out else node

    def opt(self, node: Opt) -> Node | None:
        inner = self(node.item)
        return Opt(inner) if inner is not None else EMPTY

    def rep(self, node: Rep) -> Node | None:
        inner = self(node.item)
        if inner is None or inner is EMPTY:
            return EMPTY if node.minimum == 0 else None
        return Rep(inner, node.minimum)

    def seq(self, node: Seq) -> Node | None:
        items = []
        for item in node.items:
            pruned = self(item)
            if pruned is None:
                return None
            if pruned is not EMPTY:
                items.append(pruned)
        return Seq(tuple(items)) if len(items) > 1 else (items[0] if items else EMPTY)

    def alt(self, node: Alt) -> Node | None:
        options = [o for o in (self(o) for o in node.options) if o is not None and o is not EMPTY]
        return Alt(tuple(options)) if len(options) > 1 else (options[0] if options else None)


class _Jsgf(Fold[str]):
    def word(self, node: Word) -> str:
        return node.text

    def ref(self, node: Ref) -> str:
        return f"<{node.name}>"

    def seq(self, node: Seq) -> str:
        return " ".join(self(i) if not isinstance(i, Alt) else f"({self(i)})" for i in node.items)

    def alt(self, node: Alt) -> str:
        return " | ".join(self(o) for o in node.options)

    def opt(self, node: Opt) -> str:
        return f"[{self(node.item)}]"

    def rep(self, node: Rep) -> str:
        inner = self(node.item)
        wrapped = inner if isinstance(node.item, (Word, Ref)) else f"({inner})"
        return wrapped + ("*" if node.minimum == 0 else "+")


def to_jsgf(rules: Mapping[str, Node], slots: Mapping[str, SlotLike], top: str, name: str = "btuf",
            leave_out: tuple[str, ...] = ()) -> str:
    """The grammar as JSGF with every slot written out, for PocketSphinx.

    `leave_out` names rules to drop wherever they are optional (the
    politeness around commands, say), for a leaner speech grammar.
    """
    lines = ["#JSGF V1.0;", "", f"grammar {name};", ""]
    prune, write = _Pruned(set(leave_out)), _Jsgf()
    for rule, expansion in rules.items():
        if rule in leave_out:
            continue
        pruned = prune(expansion)
        if pruned is None:
            raise GrammarError(f"leaving out {', '.join(leave_out)} leaves nothing of <{rule}>")
        prefix = "public " if rule == top else ""
        lines.append(f"{prefix}<{rule}> = {write(pruned)};")
    for slot_name, slot in slots.items():
        phrases = sorted(set(slot.sentences()))
        lines.append(f"<{slot_name}> = {' | '.join(phrases) if phrases else '<VOID>'};")
    return "\n".join(lines) + "\n"


# -- the phrase list ----------------------------------------------------------------------------


class _Sample(Fold[list[str]]):
    """One random sentence's words; every slot phrase takes its turn, so each one is said somewhere."""

    def __init__(self, rules: Mapping[str, Node], slots: Mapping[str, SlotLike], rng: random.Random) -> None:
        self.rules, self.slots, self.rng = rules, slots, rng
        self.turns: dict[str, int] = {}

    def word(self, node: Word, depth: int) -> list[str]:
        return [node.text]

    def ref(self, node: Ref, depth: int) -> list[str]:
        slot = self.slots.get(node.name)
        if slot is not None:
            phrases = slot.sentences()
            if not phrases:
                return []
            turn = self.turns.get(node.name, 0)
            self.turns[node.name] = turn + 1
            return phrases[turn % len(phrases)].split()
        if node.name in _NOT_SAMPLED or depth > 20:
            return []
        return self(self.rules[node.name], depth + 1)

    def seq(self, node: Seq, depth: int) -> list[str]:
        return [w for item in node.items for w in self(item, depth)]

    def alt(self, node: Alt, depth: int) -> list[str]:
        return self(self.rng.choice(node.options), depth)

    def opt(self, node: Opt, depth: int) -> list[str]:
        return self(node.item, depth) if self.rng.random() < 0.25 else []

    def rep(self, node: Rep, depth: int) -> list[str]:
        count = 1 + (self.rng.random() < 0.3)
        if node.minimum == 0 and self.rng.random() < 0.6:
            count = 0
        return [w for _ in range(count) for w in self(node.item, depth)]


def sentences(rules: Mapping[str, Node], slots: Mapping[str, SlotLike], per_command: int = 300, seed: int = 0) -> list[str]:
    """Sentences of the language, for Vosk's phrase list and for snapping lines to the grammar.

    The language is unbounded, so this is a fixed sample that covers it:
    for each kind of command, `per_command` random sentences in which
    optional words appear now and then, repeats mostly once, and every
    slot phrase takes its turn (so each skill name is in the list).
    Openers and closers are left out. The same seed gives the same list.
    """
    sample = _Sample(rules, slots, random.Random(seed))
    command = rules["command"]
    out: list[str] = []
    for option in command.options if isinstance(command, Alt) else (command,):
        out.extend(" ".join(sample(option, 0)) for _ in range(per_command))
    return list(dict.fromkeys(s for s in out if s))
