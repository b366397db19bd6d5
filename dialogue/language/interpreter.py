"""What a parse means: the grammar's `Match` tree turned into typed intents (DESIGN.md §6).

One method per command rule of grammars/btuf.jsgf, as in a lark
transformer, found through one table (`Interpreter.commands`) rather than
by name. The intents are the values of `dialogue.language.intents`.
"""

from __future__ import annotations

from typing import Callable

from btuf.guided import behaviours, steps_node
from btuf.model import Tree

from ..errors import LanguageError
from .intents import (
    AddAction, AddAlternative, AddChain, AddCondition, AfterSkill, AlternativeNumber, AtIndex, BeforeSkill,
    ConditionNumber, Execute, Export, Help, History, Intent, LastStep, ListSkills, Load, Move, New, No, Position, Redo,
    Remove, ResetScene, Save, Show, SkillName, StepNumber, Stop, Target, Undo, Yes,
)
from .parser import Match
from .text import COUNT_WORDS

__all__ = ["Interpreter", "NotMeaningful"]


class NotMeaningful(LanguageError):
    """The words parse, but do not make sense as said ("before step 2.1" of an action list)."""


def _number(match: Match | None) -> tuple[int, ...] | None:
    if match is None:
        return None
    number = match.find("number") or match.find("ordinal")
    return tuple(number.value) if number is not None else None


def _first_number(match: Match) -> int:
    path = _number(match)
    if path is None:  # every rule that calls this has a number in it
        raise LanguageError(f"'{match.text}' has no number in it.")
    return path[0]


class Interpreter:
    """Turns the parse of one utterance into a list of intents."""

    def __init__(self, tree: Tree | None = None) -> None:
        self.tree = tree  # the current tree, when known: resolves "put X before Y" (move or insert)
        self.commands: dict[str, Callable[[Match], list[Intent]]] = {
            "add_action": self.add_action, "add_condition": self.add_condition, "add_chain": self.add_chain,
            "add_alternative": self.add_alternative, "remove": self.remove, "move": self.move,
            "undo": self.undo, "redo": self.redo, "new": self.new, "save": self.save, "load": self.load,
            "execute": lambda _: [Execute()], "stop": lambda _: [Stop()], "show": lambda _: [Show()],
            "export": lambda _: [Export()],
            "list_skills": lambda _: [ListSkills()], "help": lambda _: [Help()], "yes": lambda _: [Yes()],
            "no": lambda _: [No()], "reset_scene": lambda _: [ResetScene()], "history": lambda _: [History()],
        }

    def utterance(self, match: Match) -> list[Intent]:
        intents: list[Intent] = []
        for command in match.find_all("command"):
            inner = command.children[0]
            meaning = self.commands.get(inner.rule)
            if meaning is None:  # the grammar has a command the interpreter does not know
                raise LanguageError(f"I have no meaning for the command '{inner.rule}'.")
            intents.extend(meaning(inner))
        return intents

    # -- edits -------------------------------------------------------------------------

    def add_action(self, match: Match) -> list[Intent]:
        skills = [a.value for a in match.child("actions").find_all("action")]
        return self._placed(skills, self.position(match.child("position")))

    def _placed(self, skills: list[str], at: Position | None) -> list[Intent]:
        """Several actions said together keep their order wherever the first goes."""
        intents: list[Intent] = []
        for i, skill in enumerate(skills):
            where: Position | None
            if i == 0 or at is None or isinstance(at, BeforeSkill):
                where = at
            elif isinstance(at, AtIndex):
                where = AtIndex(at.index + i)
            else:
                where = AfterSkill(skills[i - 1])
            intents.append(AddAction(skill, where))
        return intents

    def add_condition(self, match: Match) -> list[Intent]:
        return [AddCondition(c.value) for c in match.find_all("condition")]

    def add_chain(self, match: Match) -> list[Intent]:
        clause = match.child("check_clause")
        condition = clause.child("condition", "negated")
        actions = tuple(a.value for a in clause.child("actions").find_all("action"))
        robust = match.child("robust")
        replace = self.target(robust.child("target")) if robust is not None else None
        return [AddChain(condition.value, actions, self.position(match.child("position")), replace)]

    def add_alternative(self, match: Match) -> list[Intent]:
        return [AddAlternative(match.find("tree_name").value)]

    def remove(self, match: Match) -> list[Intent]:
        target = match.child("target")
        if target is None:  # "remove alternative 2"
            return [Remove(AlternativeNumber(_first_number(match)))]
        return [Remove(self.target(target))]

    def move(self, match: Match) -> list[Intent]:
        target = self.target(match.child("target"))
        where = match.child("position_or_index", "position")
        if where is not None and where.rule == "position_or_index":
            at = self.position(where.child("position")) if where.child("position") else self._index_or_end(where)
        else:
            at = self.position(where)
        at = self._moved_next_to_step(where, at)
        verb = match.words[0]
        if verb in ("put", "place") and isinstance(target, SkillName) and not self._in_tree(target.skill):
            # "put lift object before inspect object": a step not in the tree yet is inserted, not moved.
            return self._placed([target.skill], at)
        return [Move(target, at)]

    def _moved_next_to_step(self, where: Match | None, at: Position | None) -> Position | None:
        """ "move step 2 after step 3": after the step that is step 3 now, whose number changes once step 2 leaves."""
        position = where.child("position") if where is not None and where.rule == "position_or_index" else where
        if position is None or self.tree is None or not isinstance(at, AtIndex):
            return at
        kind = position.children[0]
        if kind.rule not in ("before", "after") or kind.child("target").children[0].rule != "step_target":
            return at
        number = _number(kind.child("target").children[0])
        if len(number) != 1:
            return at
        try:
            steps = steps_node(behaviours(self.tree)[0]).children
        except Exception:  # no guided structure: the number stands
            return at
        if not 1 <= number[0] <= len(steps) or steps[number[0] - 1].skill is None:
            return at
        skill = steps[number[0] - 1].skill
        return AfterSkill(skill) if kind.rule == "after" else BeforeSkill(skill)

    def _index_or_end(self, match: Match) -> Position | None:
        if match.words and match.words[-1] in ("end",):
            return None
        if match.words and match.words[-1] in ("start", "beginning", "front"):
            return AtIndex(1)
        return AtIndex(_first_number(match))

    def _in_tree(self, skill: str) -> bool:
        return self.tree is not None and any(n.skill == skill for n in self.tree.nodes())

    # -- positions and targets -----------------------------------------------------------

    def position(self, match: Match | None) -> Position | None:
        if match is None:
            return None
        kind = match.children[0]
        if kind.rule == "at_index":
            number = _number(kind)
            if number is None or len(number) != 1 or number[0] < 1:  # "position 4.5", "position 0"
                raise NotMeaningful("Positions are whole numbers of at least 1, for example 'at position 2'.")
            return AtIndex(number[0])
        if kind.rule == "at_start":
            return AtIndex(1)
        if kind.rule == "at_end":
            return None
        target = self.target(kind.child("target"))
        after = kind.rule == "after"  # else "before"
        if isinstance(target, SkillName):
            return AfterSkill(target.skill) if after else BeforeSkill(target.skill)
        if isinstance(target, StepNumber) and len(target.path) == 1:
            return AtIndex(target.path[0] + (1 if after else 0))
        if isinstance(target, LastStep) and self.tree is not None:
            steps = len(steps_node(behaviours(self.tree)[0]).children)
            return AtIndex(steps + (1 if after else 0)) if steps else None
        raise NotMeaningful(f"I can put things {kind.rule} a step given by its number or its name.")

    def target(self, match: Match) -> Target:
        kind = match.children[0]
        if kind.rule == "step_target":
            return StepNumber(_number(kind))
        if kind.rule == "condition_target":
            return ConditionNumber(_first_number(kind))
        if kind.rule == "alternative_target":
            return AlternativeNumber(_first_number(kind))
        if kind.rule == "last_target":
            return LastStep()
        named = kind.child("check", "action", "condition")
        return SkillName(named.value)

    # -- the session ---------------------------------------------------------------------

    def undo(self, match: Match) -> list[Intent]:
        return [Undo(self._count(match))]

    def redo(self, match: Match) -> list[Intent]:
        return [Redo(self._count(match))]

    @staticmethod
    def _count(match: Match) -> int:
        count = match.child("count")
        if count is None:
            return 1
        return COUNT_WORDS.get(count.words[0]) or _first_number(count)

    def new(self, match: Match) -> list[Intent]:
        name = match.find("tree_name")
        return [New(name.value if name else None)]

    def save(self, match: Match) -> list[Intent]:
        name = match.find("tree_name")
        return [Save(name.value if name else None)]

    def load(self, match: Match) -> list[Intent]:
        name = match.find("tree_name")
        return [Load(name.value, previous=1 if "previous" in match.words[: name.start - match.start] else 0)]
