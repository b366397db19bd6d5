"""What one operator input did (`Turn`), the dialogue's states (`State`), and the records the manager keeps of them.

Values only, shared by the manager and the modules of its handlers.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import Any, Callable

from btuf import RunReport
from btuf.registry import SkillRegistry

from .canonical import canonical_phrase
from .language.intents import Intent, intents_to_json

__all__ = ["Turn", "State", "Question", "Said", "Failure"]


@dataclass
class Turn:
    """What one operator input did."""

    said: str
    replies: list[str] = field(default_factory=list)
    changed: bool = False  # the tree was edited (counts towards AC)
    intents: list[Intent] = field(default_factory=list)
    tree_text: str | None = None
    picture: str | None = None
    run_reports: list[RunReport] = field(default_factory=list)
    heard: str | None = None  # for spoken inputs: the recogniser's words

    @property
    def reply(self) -> str:
        return " ".join(self.replies)

    def to_json(self) -> dict[str, Any]:
        data = {"said": self.said, "reply": self.reply, "changed": self.changed, "intents": intents_to_json(self.intents),
                "picture": self.picture, "runs": [r.outcome for r in self.run_reports]}
        if self.heard is not None:
            data["heard"] = self.heard
        return data


class State(Enum):
    """What the next input is read against (see `dialogue.manager`)."""

    EDITING = "editing"
    ASKING = "asking"
    TEACHING = "teaching"


@dataclass(frozen=True)
class Question:
    """An open question: what "yes" does, and the state to go back to once it is answered or dropped."""

    text: str
    on_yes: Callable[[Turn], None]
    resume: State
    pending: tuple[Intent, ...] = ()  # what "yes" does, when the question reads back a reading


@dataclass(frozen=True)
class Said:
    """The words a change came from, for the teaching history: as said, and the recogniser's own (when spoken)."""

    phrase: str
    heard: str | None = None

    def details(self, intents: list[Intent], registry: SkillRegistry) -> dict[str, Any]:
        return {"change": "edit", "phrase": self.phrase, "heard": self.heard,
                "via": "spoken" if self.heard is not None else "typed", "canonical": canonical_phrase(intents, registry)}


@dataclass(frozen=True)
class Failure:
    """The run the robot asked for help with."""

    report: RunReport
    step: str | None  # the id of the step to teach before (None when the failure is in no step)
