"""Two readings, one meaning: the grammar first, the tolerant reading after, and what to ask.

`Reader.read` is what the dialogue calls for every line:

1. A stop is a stop, in any wording, whenever something runs; while nothing
   runs, "wait, what did you change?" is the question, not a stop.
2. While a question is open, "yes please", "no, the inspect step" answer it.
3. A sentence of the grammar is understood as said, but a load of a name
   that is not saved, or a step that is not there, is a message, not an act.
4. Anything else is read tolerantly (`tolerant`). Plain session commands
   ("try it", "show me the steps") are done; a reading that changes the tree,
   loads, saves or starts anew is read back in canonical words and asked about.
5. Words that mean two things ("reset", "start over") are asked about.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Iterable

from btuf.model import Tree
from btuf.registry import SkillRegistry
from btuf.store import slug

from .intents import Intent, intent_from_json, is_edit
from .readback import read_back
from .tolerant import Reading, Situation, TolerantReader
from .understanding import Understanding, Understood, closest
from .words import tokens

__all__ = ["Reader", "Situation"]

# Lines that mean two different things; BTUF asks which.
AMBIGUOUS = {
    ("reset",): "Do you want a reset step added to the task, or the scene put back as it was at the start? "
                "Say 'add a reset step' or 'reset the scene'.",
    ("start", "over"): "Do you want to start a new task, or put the scene back as it was at the start? "
                       "Say 'new task' or 'reset the scene'.",
    ("start", "again"): "Do you want to run the task again, start a new task, or put the scene back? "
                        "Say 'try again', 'new task' or 'reset the scene'.",
}
NAME_CUTOFF = 80  # a saved name at least this close to what was said is asked about, never loaded unasked
_QUIET = {"please", "ok", "okay", "right", "now", "lets", "let", "us", "dear", "um", "so", "well", "can", "you", "could",
          "we", "just", "the", "i", "want", "to", "would", "like"}


class Reader:
    """Reads lines for one registry and the saved tree names."""

    def __init__(self, registry: SkillRegistry, tree_names: Iterable[str] = (), store=None) -> None:
        self.registry = registry
        self.names = tuple(tree_names)
        self.store = store  # for a dry run of edits that name saved trees; None: such edits are not tried
        self.understanding = Understanding(registry, self.names)
        self.tolerant = TolerantReader(registry)

    def read(self, text: str, tree: Tree | None = None, situation: Situation = Situation()) -> Understood:
        situation = replace(situation, saved=self.names)
        words = [w for w in tokens(text) if w not in (",", ">")]
        said = tuple(w for w in words if w not in _QUIET)
        if said in AMBIGUOUS:
            return Understood(False, text=text, question=AMBIGUOUS[said], suggestions=[])
        tolerant = self.tolerant.read(text, tree, situation)
        first = tolerant.intents[0]["intent"] if tolerant.intents else None
        if first == "stop" or (situation.asking and first in ("yes", "no")):
            return self._from_reading(tolerant, text, tree)
        parsed = self.understanding.parse(text, tree)
        if parsed.understood:
            problem = self._problem(parsed, tree)
            if problem and self._loads_saved(tolerant):
                return self._from_reading(tolerant, text, tree)  # "open the previously saved task called X": X, asked
            if problem:
                return problem
            corrected = bool(parsed.corrections) and list(tolerant.intents) != [i.to_json() for i in parsed.intents]
            refused = self._refused(parsed, tree) and self._takes(tolerant, tree)
            if tolerant.intents and (corrected or refused):
                return self._from_reading(tolerant, text, tree)
            if tolerant.intents and self._differs(parsed, tolerant, situation):
                return self._first_means_before_the_failure(parsed, situation)
            return self._situated(parsed, situation)
        if parsed.question and tolerant.intents:
            suggested = self._situated(self.understanding.parse(parsed.text, tree), situation)
            if suggested.understood and [i.to_json() for i in suggested.intents] == list(tolerant.intents):
                return replace(parsed, pending=list(suggested.intents))  # "add reech objct": "Did you mean 'add reach object'?"
        if tolerant.intents:
            return self._from_reading(tolerant, text, tree)
        return parsed

    # -- checks on a grammar reading -------------------------------------------------------

    def _problem(self, parsed: Understood, tree: Tree | None) -> Understood | None:
        """A reading that cannot mean what it says: a saved name that is not saved (close ones are asked about)."""
        saved = {slug(n): n for n in self.names}
        for k, intent in enumerate(parsed.intents):
            if intent.name not in ("load", "add_alternative") or slug(intent.tree_name) in saved:
                continue
            if not self.names:
                return Understood(False, text=parsed.text, problem="There are no saved trees yet.", suggestions=[])
            close = [c.text for c in closest(intent.tree_name, list(self.names), NAME_CUTOFF, limit=1)]
            if not close:  # "pickandplace": the same letters, run together
                close = [n for n in self.names if slug(n).replace("-", "") == slug(intent.tree_name).replace("-", "")][:1]
            said = f"There is no saved tree called '{intent.tree_name}'."
            if close:
                meant = [*parsed.intents[:k], intent_from_json({**intent.to_json(), "name": close[0]}), *parsed.intents[k + 1:]]
                return Understood(False, text=parsed.text, pending=meant, suggestions=[],
                                  question=f"{said} Did you mean '{close[0]}'?")
            listed = ", ".join(f"'{n}'" for n in self.names)
            return Understood(False, text=parsed.text, problem=f"{said} Saved trees: {listed}.", suggestions=[])
        return None

    def _loads_saved(self, reading: Reading) -> bool:
        saved = {slug(n) for n in self.names}
        loads = [i for i in reading.intents if i["intent"] == "load"]
        return bool(loads) and all(slug(i["name"]) in saved for i in loads)

    def _takes(self, reading: Reading, tree: Tree | None) -> bool:
        """The tolerant reading's edits can be made (else the grammar's refusal says more)."""
        edits = [intent_from_json(i) for i in reading.intents if i["intent"] in ("add_action", "add_condition", "add_chain", "remove", "move")]
        return tree is None or not edits or can_apply(tree, edits, self.registry, self.store)

    @staticmethod
    def _first_means_before_the_failure(parsed: Understood, situation: Situation) -> Understood:
        """A grammar sentence said "first" while a failure waits: the same edit, placed before the failed step."""
        intents = [intent_from_json({**i.to_json(), "at": {"before": situation.failed_step}})
                   if i.name in ("add_action", "add_chain") and i.get("at") == {"index": 1} else i for i in parsed.intents]
        return replace(parsed, intents=intents)

    @staticmethod
    def _situated(parsed: Understood, situation: Situation) -> Understood:
        """While a failure waits for a fix, a step or check said with no place goes just before the failed step."""
        if not situation.failed_step:
            return parsed
        intents = []
        for intent in parsed.intents:
            if intent.name in ("add_action", "add_chain") and intent.get("at") is None and not intent.get("replace"):
                intent = intent_from_json({**intent.to_json(), "at": {"before": situation.failed_step}})
            intents.append(intent)
        return replace(parsed, intents=intents)

    def _refused(self, parsed: Understood, tree: Tree | None) -> bool:
        """A grammar reading whose edits the tree cannot take ("get rid of the box" is not a step)."""
        edits = [i for i in parsed.intents if is_edit(i) and i.name != "add_alternative"]
        if not edits or tree is None:
            return False
        return not can_apply(tree, edits, self.registry, self.store)

    @staticmethod
    def _differs(parsed: Understood, tolerant: Reading, situation: Situation) -> bool:
        """While a failure waits for a fix, "first" means before the failed step: the tolerant reading knows."""
        if not situation.failed_step:
            return False
        return any(i.get("at") == {"index": 1} for i in parsed.intents) and any(
            i.get("at") == {"before": situation.failed_step} for i in tolerant.intents)

    # -- a tolerant reading ------------------------------------------------------------------

    def _from_reading(self, reading: Reading, text: str, tree: Tree | None) -> Understood:
        intents: list[Intent] = [intent_from_json(i) for i in reading.intents]
        if reading.sure:
            return Understood(True, intents, text, 0.9)
        shown = [i for i in reading.intents if i["intent"] != "no"]  # "no, step 4": the question's edit, corrected
        return Understood(False, text=text, confidence=0.6, pending=intents,
                          question=f"{read_back(shown, self.registry, tree)} Shall I?", suggestions=[])


def can_apply(tree: Tree, intents: list[Intent], registry: SkillRegistry, store=None) -> bool:
    """Whether the tree takes these edits (a dry run; nothing is kept)."""
    from btuf import BTUFError

    from ..commands import Phrase, apply_edits

    try:
        apply_edits(tree, intents, Phrase(store, registry))
    except BTUFError:
        return False
    return True
