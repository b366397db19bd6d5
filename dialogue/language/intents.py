"""What a parse means: the grammar's `Match` tree turned into intents (DESIGN.md §6).

One method per rule of grammars/btuf.jsgf, as in a lark transformer. An
intent is a plain dict in exactly the shape `btuf parse --json` prints:

    {"intent": "add_action", "skill": "ReachObjectWithArm", "at": null}
    {"intent": "remove", "target": {"step": 3}}

`at` is null (append), {"index": N}, {"before": ID} or {"after": ID};
a target is {"step": N} ("2.1" inside a chain), {"condition": N},
{"alternative": N}, {"name": ID} or {"last": true}.
"""

from __future__ import annotations

from typing import Any

from btuf.guided import behaviours, steps_node
from btuf.model import Tree

from .grammar import Match

__all__ = ["Interpreter", "NotMeaningful"]

Intent = dict[str, Any]


class NotMeaningful(Exception):
    """The words parse, but do not make sense as said ("before step 2.1" of an action list)."""


def _number(match: Match | None) -> tuple[int, ...] | None:
    if match is None:
        return None
    number = match.find("number") or match.find("ordinal")
    return tuple(number.value) if number is not None else None


def _step_value(path: tuple[int, ...]) -> int | str:
    return path[0] if len(path) == 1 else ".".join(map(str, path))


class Interpreter:
    """Turns the parse of one utterance into a list of intents."""

    def __init__(self, tree: Tree | None = None) -> None:
        self.tree = tree  # the current tree, when known: resolves "put X before Y" (move or insert)

    def utterance(self, match: Match) -> list[Intent]:
        intents: list[Intent] = []
        for command in match.find_all("command"):
            inner = command.children[0]
            intents.extend(getattr(self, inner.rule)(inner))
        return intents

    # -- edits -------------------------------------------------------------------------

    def add_action(self, match: Match) -> list[Intent]:
        skills = [a.value for a in match.child("actions").find_all("action")]
        return self._placed(skills, self.position(match.child("position")))

    def _placed(self, skills: list[str], at: dict | None) -> list[Intent]:
        """Several actions said together keep their order wherever the first goes."""
        intents = []
        for i, skill in enumerate(skills):
            if i == 0 or at is None or "before" in at:
                where = at
            elif "index" in at:
                where = {"index": at["index"] + i}
            else:
                where = {"after": skills[i - 1]}
            intents.append({"intent": "add_action", "skill": skill, "at": where})
        return intents

    def add_condition(self, match: Match) -> list[Intent]:
        return [{"intent": "add_condition", "condition": c.value} for c in match.find_all("condition")]

    def add_chain(self, match: Match) -> list[Intent]:
        clause = match.child("check_clause")
        condition = clause.child("condition", "negated")
        actions = [a.value for a in clause.child("actions").find_all("action")]
        robust = match.child("robust")
        replace = self.target(robust.child("target")) if robust is not None else None
        return [{
            "intent": "add_chain", "condition": condition.value, "actions": actions,
            "at": self.position(match.child("position")), "replace": replace,
        }]

    def add_alternative(self, match: Match) -> list[Intent]:
        return [{"intent": "add_alternative", "name": match.find("tree_name").value}]

    def remove(self, match: Match) -> list[Intent]:
        target = match.child("target")
        if target is None:  # "remove alternative 2"
            return [{"intent": "remove", "target": {"alternative": _number(match)[0]}}]
        return [{"intent": "remove", "target": self.target(target)}]

    def move(self, match: Match) -> list[Intent]:
        target = self.target(match.child("target"))
        where = match.child("position_or_index", "position")
        if where is not None and where.rule == "position_or_index":
            at = self.position(where.child("position")) if where.child("position") else self._index_or_end(where)
        else:
            at = self.position(where)
        verb = match.words[0]
        skill = target.get("name")
        if verb in ("put", "place") and skill and not self._in_tree(skill):
            # "put lift object before inspect object": a step not in the tree yet is inserted, not moved.
            return self._placed([skill], at)
        return [{"intent": "move", "target": target, "at": at}]

    def _index_or_end(self, match: Match) -> dict | None:
        if match.words and match.words[-1] in ("end",):
            return None
        if match.words and match.words[-1] in ("start", "beginning", "front"):
            return {"index": 1}
        return {"index": _number(match)[0]}

    def _in_tree(self, skill: str) -> bool:
        return self.tree is not None and any(n.skill == skill for n in self.tree.nodes())

    # -- positions and targets -----------------------------------------------------------

    def position(self, match: Match | None) -> dict | None:
        if match is None:
            return None
        kind = match.children[0]
        if kind.rule == "at_index":
            return {"index": _number(kind)[0]}
        if kind.rule == "at_start":
            return {"index": 1}
        if kind.rule == "at_end":
            return None
        target = self.target(kind.child("target"))
        side = kind.rule  # "before" or "after"
        if "name" in target:
            return {side: target["name"]}
        if "step" in target and isinstance(target["step"], int):
            return {"index": target["step"] + (1 if side == "after" else 0)}
        if "last" in target and self.tree is not None:
            steps = len(steps_node(behaviours(self.tree)[0]).children)
            return {"index": steps + (1 if side == "after" else 0)} if steps else None
        raise NotMeaningful(f"I can put things {side} a step given by its number or its name.")

    def target(self, match: Match) -> dict:
        kind = match.children[0]
        if kind.rule == "step_target":
            return {"step": _step_value(_number(kind))}
        if kind.rule == "condition_target":
            return {"condition": _number(kind)[0]}
        if kind.rule == "alternative_target":
            return {"alternative": _number(kind)[0]}
        if kind.rule == "last_target":
            return {"last": True}
        named = kind.child("check", "action", "condition")
        return {"name": named.value}

    # -- the session ---------------------------------------------------------------------

    def undo(self, match: Match) -> list[Intent]:
        return [self._counted("undo", match)]

    def redo(self, match: Match) -> list[Intent]:
        return [self._counted("redo", match)]

    def _counted(self, intent: str, match: Match) -> Intent:
        count = match.child("count")
        if count is None:
            return {"intent": intent}
        steps = {"once": 1, "twice": 2}.get(count.words[0]) or _number(count)[0]
        return {"intent": intent, "steps": steps} if steps != 1 else {"intent": intent}

    def new(self, match: Match) -> list[Intent]:
        name = match.find("tree_name")
        return [{"intent": "new", "name": name.value if name else None}]

    def save(self, match: Match) -> list[Intent]:
        name = match.find("tree_name")
        return [{"intent": "save", "name": name.value if name else None}]

    def load(self, match: Match) -> list[Intent]:
        return [{"intent": "load", "name": match.find("tree_name").value}]

    def execute(self, match: Match) -> list[Intent]:
        return [{"intent": "execute"}]

    def stop(self, match: Match) -> list[Intent]:
        return [{"intent": "stop"}]

    def show(self, match: Match) -> list[Intent]:
        return [{"intent": "show"}]

    def list_skills(self, match: Match) -> list[Intent]:
        return [{"intent": "list_skills"}]

    def help(self, match: Match) -> list[Intent]:
        return [{"intent": "help"}]

    def yes(self, match: Match) -> list[Intent]:
        return [{"intent": "yes"}]

    def no(self, match: Match) -> list[Intent]:
        return [{"intent": "no"}]
