"""The grammar: the rules of grammars/btuf.jsgf plus the slots that fill them, as one object.

`Grammar` is what the rest of the dialogue holds: it parses token lists
(`dialogue.language.parser`) and exports itself (`dialogue.language.exports`)
for the recognisers. Reading the source is `dialogue.language.source`; the
slots are `dialogue.language.vocabulary`; `normalise` is
`dialogue.language.text`. Those names are re-exported here because the
command line, the speech side and the tests import them from this module.
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

from . import exports
from .parser import Match, ParseFailure, SlotLike, parse
from .source import GrammarError, Node, read_rules, source_path
from .text import NUMBER_WORDS, ORDINAL_WORDS, normalise
from .vocabulary import FreeSlot, NumberSlot, Slot

__all__ = [
    "Grammar", "GrammarError", "Match", "ParseFailure", "Slot", "FreeSlot", "NumberSlot", "source_path", "normalise",
    "NUMBER_WORDS", "ORDINAL_WORDS",
]


class Grammar:
    """The rules of the source plus the slots; parses token lists and exports itself."""

    def __init__(self, source: str, slots: Mapping[str, SlotLike]) -> None:
        self.rules: dict[str, Node]
        self.rules, public = read_rules(source)
        if not public:
            raise GrammarError("no public rule")
        self.top = public[0]
        self.slots = dict(slots)
        missing = {r for r in exports.references(self.rules) if r not in self.rules and r not in self.slots}
        if missing:
            raise GrammarError(f"rules used but neither defined nor slots: {', '.join(sorted(missing))}")

    @classmethod
    def from_file(cls, slots: Mapping[str, SlotLike], path: Path | None = None) -> "Grammar":
        return cls((path or source_path()).read_text(encoding="utf-8"), slots)

    def parse(self, tokens: Sequence[str], rule: str | None = None) -> Match | None:
        """The first complete parse of `tokens`, or None."""
        found = parse(self.rules, self.slots, tokens, rule or self.top)
        return found if isinstance(found, Match) else None

    def match(self, tokens: Sequence[str], rule: str | None = None) -> Match | ParseFailure:
        """The first complete parse of `tokens`, or a `ParseFailure` saying where it stopped."""
        found = parse(self.rules, self.slots, tokens, rule or self.top)
        if isinstance(found, Match) or not any(isinstance(s, FreeSlot) for s in self.slots.values()):
            return found
        # A free slot takes any words, so a failed reading through it gets to the end of the phrase
        # ("add reach object banana" read as adding a tree called "reach object banana"). Where a
        # failure is, is told with names as spoken, which stops at the word that does not fit.
        spoken = {name: Slot([(e, e) for e in s.examples]) if isinstance(s, FreeSlot) else s
                  for name, s in self.slots.items()}
        closer = parse(self.rules, spoken, tokens, rule or self.top)
        return closer if isinstance(closer, ParseFailure) else found

    def words(self) -> set[str]:
        """Every word the grammar can use (slots included)."""
        return exports.words(self.rules, self.slots)

    def to_jsgf(self, name: str = "btuf", leave_out: tuple[str, ...] = ()) -> str:
        """The grammar as JSGF with every slot written out, for PocketSphinx (see `exports.to_jsgf`)."""
        return exports.to_jsgf(self.rules, self.slots, self.top, name, leave_out)

    def sentences(self, per_command: int = 300, seed: int = 0) -> list[str]:
        """A fixed sample of the language, for Vosk's phrase list and for snapping (see `exports.sentences`)."""
        return exports.sentences(self.rules, self.slots, per_command, seed)
