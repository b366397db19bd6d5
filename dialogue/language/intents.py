"""What a phrase asks for: one frozen value per DESIGN.md §6 intent, and which of them edit the tree.

The interpreter (`dialogue.language.interpreter`) makes these; the dialogue
manager dispatches on their type; `dialogue.commands` turns the edits into
core edits. At the edge, `to_json()` gives exactly the §6 JSON that
`btuf parse --json` prints:

    AddAction("ReachObjectWithArm").to_json() == {"intent": "add_action", "skill": "ReachObjectWithArm", "at": None}
    Remove(StepNumber((3,))).to_json() == {"intent": "remove", "target": {"step": 3}}

`at` is a `Position` or None (append); a `Target` names a step, a goal
condition, an alternative, a skill or the last step. Which intents edit
the tree, change it at all, or are destructive is said once, at the end.

For now each intent is also a read-only dict of its §6 JSON, so code that
still reads intents as dicts (`intent["intent"]`, `json.dumps(intent)`,
`== {"intent": "undo"}`: the command line, `dialogue.transcript`, the
speech tests and benchmarks) keeps working; drop `dict` from `Intent`'s
bases once they read attributes and call `to_json()`.

It runs a little under 400 lines because every intent of DESIGN.md §6 is
here with its JSON both ways, so the wire format is read in one place.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, ClassVar, Iterable, NoReturn, Union

__all__ = [
    "Intent", "AddAction", "AddCondition", "AddChain", "Remove", "Move", "AddAlternative", "Undo", "Redo", "New", "Save",
    "Load", "Execute", "Stop", "Show", "ListSkills", "Help", "Yes", "No", "ResetScene", "History", "INTENTS",
    "AtIndex", "BeforeSkill", "AfterSkill", "Position", "StepNumber", "ConditionNumber", "AlternativeNumber", "SkillName",
    "LastStep", "Target", "is_edit", "changes_tree", "is_destructive", "is_answer", "intents_to_json",
    "ResetScene", "History", "intent_from_json", "position_from_json", "target_from_json",
]


# -- where: positions and targets -------------------------------------------------------------


@dataclass(frozen=True)
class AtIndex:
    index: int  # 1-based, as people say it

    def to_json(self) -> dict[str, Any]:
        return {"index": self.index}


@dataclass(frozen=True)
class BeforeSkill:
    skill: str

    def to_json(self) -> dict[str, Any]:
        return {"before": self.skill}


@dataclass(frozen=True)
class AfterSkill:
    skill: str

    def to_json(self) -> dict[str, Any]:
        return {"after": self.skill}


Position = Union[AtIndex, BeforeSkill, AfterSkill]  # None is "at the end"


@dataclass(frozen=True)
class StepNumber:
    path: tuple[int, ...]  # (2,) is step 2; (2, 1) is "step 2.1", inside the chain at step 2

    def to_json(self) -> dict[str, Any]:
        return {"step": self.path[0] if len(self.path) == 1 else ".".join(map(str, self.path))}


@dataclass(frozen=True)
class ConditionNumber:
    number: int

    def to_json(self) -> dict[str, Any]:
        return {"condition": self.number}


@dataclass(frozen=True)
class AlternativeNumber:
    number: int

    def to_json(self) -> dict[str, Any]:
        return {"alternative": self.number}


@dataclass(frozen=True)
class SkillName:
    """The step with this skill, or the chain whose condition it is."""

    skill: str

    def to_json(self) -> dict[str, Any]:
        return {"name": self.skill}


@dataclass(frozen=True)
class LastStep:
    def to_json(self) -> dict[str, Any]:
        return {"last": True}


Target = Union[StepNumber, ConditionNumber, AlternativeNumber, SkillName, LastStep]


def _json(value: Position | Target | None) -> dict[str, Any] | None:
    return value.to_json() if value is not None else None


# -- the intents ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Intent(dict):
    """Base of the intents: `name` is the §6 intent string; `to_json()` the §6 object."""

    name: ClassVar[str] = ""

    def __post_init__(self) -> None:
        dict.update(self, self.to_json())  # the read-only dict view (see the module docstring)

    def to_json(self) -> dict[str, Any]:
        return {"intent": self.name}

    def _read_only(self, *args: object, **kwargs: object) -> NoReturn:
        raise TypeError(f"{type(self).__name__} is a frozen intent")

    __setitem__ = __delitem__ = clear = pop = popitem = setdefault = update = __ior__ = _read_only  # type: ignore[assignment]

    def __reduce__(self) -> tuple[type, tuple[object, ...]]:  # copies rebuild from fields, not by setting items
        return type(self), tuple(getattr(self, f.name) for f in fields(self))  # type: ignore[arg-type]


@dataclass(frozen=True)
class AddAction(Intent):
    name = "add_action"
    skill: str
    at: Position | None = None

    def to_json(self) -> dict[str, Any]:
        return {"intent": self.name, "skill": self.skill, "at": _json(self.at)}


@dataclass(frozen=True)
class AddCondition(Intent):
    """A goal condition: "the task is done when ..."."""

    name = "add_condition"
    condition: str

    def to_json(self) -> dict[str, Any]:
        return {"intent": self.name, "condition": self.condition}


@dataclass(frozen=True)
class AddChain(Intent):
    """ "check if CONDITION, otherwise ACTIONS", inserted `at`, or replacing a step ("make X robust")."""

    name = "add_chain"
    condition: str
    actions: tuple[str, ...]
    at: Position | None = None
    replace: Target | None = None

    def to_json(self) -> dict[str, Any]:
        return {"intent": self.name, "condition": self.condition, "actions": list(self.actions),
                "at": _json(self.at), "replace": _json(self.replace)}


@dataclass(frozen=True)
class Remove(Intent):
    name = "remove"
    target: Target

    def to_json(self) -> dict[str, Any]:
        return {"intent": self.name, "target": self.target.to_json()}


@dataclass(frozen=True)
class Move(Intent):
    name = "move"
    target: Target
    at: Position | None = None

    def to_json(self) -> dict[str, Any]:
        return {"intent": self.name, "target": self.target.to_json(), "at": _json(self.at)}


@dataclass(frozen=True)
class _WithTreeName(Intent):
    """An intent about a saved tree, by its name as said."""

    tree_name: str

    def to_json(self) -> dict[str, Any]:
        return {"intent": self.name, "name": self.tree_name}


class AddAlternative(_WithTreeName):
    """A saved tree's behaviour added as an alternative."""

    name = "add_alternative"


@dataclass(frozen=True)
class Load(_WithTreeName):
    name = "load"
    previous: int = 0  # "load the previous X": the version saved before the current one (1)

    def to_json(self) -> dict[str, Any]:
        data = super().to_json()
        if self.previous:
            data["previous"] = self.previous
        return data


@dataclass(frozen=True)
class New(_WithTreeName):
    name = "new"
    tree_name: str | None = None  # None: "new task"


@dataclass(frozen=True)
class Save(_WithTreeName):
    name = "save"
    tree_name: str | None = None  # None: under the name it has


@dataclass(frozen=True)
class _Counted(Intent):
    steps: int = 1  # "undo three times"

    def to_json(self) -> dict[str, Any]:
        return {"intent": self.name, "steps": self.steps} if self.steps != 1 else {"intent": self.name}


class Undo(_Counted):
    name = "undo"


class Redo(_Counted):
    name = "redo"


# The rest say no more than which they are.
class Execute(Intent):
    name = "execute"


class Stop(Intent):
    name = "stop"


class Show(Intent):
    name = "show"


class Export(Intent):
    """Write the tree as BehaviorTree.CPP v4 XML, for BT.CPP and Groot2."""

    name = "export"


class ListSkills(Intent):
    name = "list_skills"


class Help(Intent):
    name = "help"


class Yes(Intent):
    name = "yes"


class No(Intent):
    name = "no"


class ResetScene(Intent):
    """The world back to the scenario's start; the tree stays as it is."""

    name = "reset_scene"


class History(Intent):
    """ "What did I change?": the last accepted changes, and the failures they fixed."""

    name = "history"


INTENTS: tuple[type[Intent], ...] = (
    AddAction, AddCondition, AddChain, Remove, Move, AddAlternative, Undo, Redo, New, Save, Load, Execute, Stop, Show,
    Export, ListSkills, Help, Yes, No, ResetScene, History,
)


# -- from §6 JSON, for readings that are not parses of the grammar -----------------------------


def position_from_json(at: dict[str, Any] | None) -> Position | None:
    if at is None:
        return None
    if "index" in at:
        return AtIndex(int(at["index"]))
    if "before" in at:
        return BeforeSkill(str(at["before"]))
    return AfterSkill(str(at["after"]))


def target_from_json(target: dict[str, Any]) -> Target:
    if "step" in target:
        return StepNumber(tuple(int(p) for p in str(target["step"]).split(".")))
    if "condition" in target:
        return ConditionNumber(int(target["condition"]))
    if "alternative" in target:
        return AlternativeNumber(int(target["alternative"]))
    if "last" in target:
        return LastStep()
    return SkillName(str(target["name"]))


def intent_from_json(data: dict[str, Any]) -> Intent:
    """The intent a §6 object describes (the inverse of `to_json`)."""
    kind = data["intent"]
    if kind == "add_action":
        return AddAction(data["skill"], position_from_json(data.get("at")))
    if kind == "add_condition":
        return AddCondition(data["condition"])
    if kind == "add_chain":
        replace = data.get("replace")
        return AddChain(data["condition"], tuple(data["actions"]), position_from_json(data.get("at")),
                        target_from_json(replace) if replace else None)
    if kind == "remove":
        return Remove(target_from_json(data["target"]))
    if kind == "move":
        return Move(target_from_json(data["target"]), position_from_json(data.get("at")))
    if kind in ("undo", "redo"):
        return (Undo if kind == "undo" else Redo)(int(data.get("steps", 1)))
    if kind in ("save", "new"):
        return (Save if kind == "save" else New)(data.get("name"))
    if kind in ("load", "add_alternative"):
        return (Load if kind == "load" else AddAlternative)(data["name"])
    simple = {cls.name: cls for cls in INTENTS}
    return simple[kind]()

# -- the classification, in one place -----------------------------------------------------------

# Core edits (`dialogue.commands`): said together ("add A and B, then remove step 3") they are one
# change to the tree and one undo step.
_EDITS: frozenset[type[Intent]] = frozenset({AddAction, AddCondition, AddChain, Remove, Move, AddAlternative})
# Also change the tree, though not as an edit: they move in the history or replace the tree.
_OTHER_CHANGES: frozenset[type[Intent]] = frozenset({Undo, Redo, New, Load})
# Misheard, these lose work or structure, so speech applies them only when very sure.
_DESTRUCTIVE: frozenset[type[Intent]] = frozenset({Remove, Move, Load, New})
_ANSWERS: frozenset[type[Intent]] = frozenset({Yes, No})


def _kind(intent: Intent | type[Intent]) -> type:
    return intent if isinstance(intent, type) else type(intent)


def is_edit(intent: Intent | type[Intent]) -> bool:
    """A core edit of the tree; edits said together are applied as one change."""
    return _kind(intent) in _EDITS


def changes_tree(intent: Intent | type[Intent]) -> bool:
    """The tree is different afterwards: an edit, undo or redo, a new tree or a loaded one."""
    return _kind(intent) in _EDITS or _kind(intent) in _OTHER_CHANGES


def is_destructive(intent: Intent | type[Intent]) -> bool:
    """Removes, moves or replaces what was built: asked about unless heard with high confidence."""
    return _kind(intent) in _DESTRUCTIVE


def is_answer(intent: Intent | type[Intent]) -> bool:
    """ "yes" or "no", the answer to a question."""
    return _kind(intent) in _ANSWERS


def intents_to_json(intents: Iterable[Intent]) -> list[dict[str, Any]]:
    """The §6 JSON of each intent, for printing (`btuf parse`, `btuf transcribe`)."""
    return [intent.to_json() for intent in intents]
