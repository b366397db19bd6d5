"""The dialogue manager: operator inputs in, replies and effects out.

A state machine with no audio and no robot of its own, so it is tested with
plain text (tests/dialogue, tests/transcripts). Its states:

* **editing** — the normal state: phrases edit the tree, one undo step per
  input (however many edits a compound phrase holds), and after every change
  the tree is shown (text, and a picture in the session folder);
* **asking** — a question is open ("Did you mean 'add reach object'?", "You
  have unsaved changes. Load 'x' anyway?"); "yes" does it, "no" drops it, and
  anything else drops it and is handled as usual;
* **teaching** — a run failed and the robot asked for help: the next edit
  that does not say where it goes is placed just before the step that failed
  (thesis phase 2 in one phrase), and "try again" re-runs from the world as
  it is.

A question asked while teaching returns to teaching when it is answered or
dropped. Each intent type has one handler, found in one table
(`DialogueManager.handlers`); the edits of one phrase go to
`dialogue.commands` together.

Runs are given a `World` by whoever built the manager (the PyBullet arm in
`btuf chat`, nothing at all in some tests); how a run is watched and what
is said after it is `dialogue.runs`. Every accepted change goes through the
core journal before it is acknowledged.

About 400 lines, over the usual 350: the states, their transitions and the
handler of every intent are one machine, and read best in one file.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any, Callable

from btuf import (
    AmbiguousTarget, BTUFError, History, Journal, OutputError, RunReport, Runner, TreeStore, new_tree, render, text_tree,
)
from btuf.guided import behaviours, plural, steps_node
from btuf.store import slug
from btuf.model import Tree
from btuf.registry import SkillRegistry

from .commands import Phrase, apply_edits
from .errors import LanguageError
from .language.intents import (
    Execute, Help, Intent, ListSkills, Load, New, No, Redo, Save, Show, Stop, Undo, Yes, intents_to_json, is_answer, is_edit,
)
from .language.understanding import Understanding, Understood
from .runs import narrated_runner, outcome_reply, step_to_teach_before

__all__ = ["DialogueManager", "Turn", "State"]

HELP = (
    "Tell me the steps of the task and I build it as a behaviour tree. For example: "
    "'add free arm, reach object and grasp object', 'insert inspect object at position 4', "
    "'the task is done when the object is placed on the table', "
    "'check if obstacle removed, otherwise remove obstacle', 'remove step 3', 'undo', "
    "'run it', 'stop', 'save as pick and place', 'load pick and place', 'show the tree', "
    "'what can you do'."
)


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
    """What the next input is read against (see the module docstring)."""

    EDITING = "editing"
    ASKING = "asking"
    TEACHING = "teaching"


@dataclass(frozen=True)
class _Question:
    text: str
    on_yes: Callable[[Turn], None]
    resume: State  # the state to go back to once it is answered or dropped


@dataclass(frozen=True)
class _Failure:
    report: RunReport
    step: str | None  # the id of the step to teach before (None when the failure is in no step)


class DialogueManager:
    """One caregiver's session: `handle` an input, get a `Turn` back."""

    def __init__(self, registry: SkillRegistry, session_dir: str | Path, *, store: TreeStore | None = None,
                 world_factory: Callable[[], Any] | None = None, start: Tree | None = None,
                 narrate: Callable[[str], None] | None = None, should_stop: Callable[[], bool] | None = None,
                 pictures: bool = True, session: Any = None) -> None:
        self.registry = registry
        self.session_dir = Path(session_dir)
        self.store = store or TreeStore()
        self.world_factory = world_factory
        self.narrate = narrate or (lambda line: None)
        self.should_stop = should_stop or (lambda: False)
        # `session` (dialogue.session.Session): the journal, the files and the lock of a session opened
        # safely; without it, the folder is used as it is (tests).
        self.session = session
        if session is not None:
            journal = session.journal
            self.pictures = pictures and not journal.read_only
        else:
            self.pictures = pictures
            self.session_dir.mkdir(parents=True, exist_ok=True)
            journal = Journal.open(self.session_dir / "journal.jsonl")
        self.restored = len([r for r in journal.records if r.get("op") != "start"])
        self.history = History.recover(journal, start or new_tree("new task"))
        if start is not None and self.restored == 0 and self.history.current != start and not journal.read_only:
            self.history.commit(start, "start")
        self.understanding = Understanding(registry, self.store.names())
        self._world = None
        self.state = State.EDITING
        self._question: _Question | None = None  # set exactly while ASKING
        self._failure: _Failure | None = None  # set while TEACHING (and kept while a question is asked then)
        self.saved_as: str | None = None
        self.replace_saved = False  # saving over another saved tree replaces it without asking (--force)
        self.unsaved = False
        self.turns = 0
        self.ac = 0
        self.run_reports: list[RunReport] = []
        self._picture_count = 0
        self.running: Runner | None = None
        self.handlers: dict[type[Intent], Callable[[Any, Turn], None]] = {
            Undo: self._undo, Redo: self._redo, New: self._new, Save: self._save, Load: self._load, Show: self._show_tree,
            ListSkills: self._list_skills, Help: self._help, Yes: self._yes, No: self._no, Stop: self._stop,
            Execute: self._execute,
        }

    # -- the public surface ---------------------------------------------------------------

    @property
    def tree(self) -> Tree:
        return self.history.current

    @property
    def teaching(self) -> RunReport | None:
        """The failed run the robot asked for help with, while it waits for that help."""
        return self._failure.report if self._failure is not None else None

    def handle(self, said: str) -> Turn:
        """One operator input: understand it, act on it, and say what happened."""
        self.turns += 1
        turn = Turn(said)
        try:
            self._handle(said, turn)
        except AmbiguousTarget as error:  # "'reach object' is at step 2 and step 5. Which one do you mean?"
            example = {"remove": "remove", "move": "move"}.get(turn.intents[0].name if turn.intents else "", "before")
            turn.replies.append(f"{error.message} Say it with the number, for example '{example} {error.candidates[-1]}'.")
        except BTUFError as error:  # an edit that cannot be done, said in words; nothing changed
            turn.replies.append(error.message)
        if turn.changed:
            self.ac += 1
        return turn

    def handle_heard(self, heard) -> Turn:
        """One spoken input (a `listening.Heard`): act, confirm or ask again, as its decision says."""
        if heard.decision == "apply":
            turn = self.handle(heard.text)
            turn.heard = heard.heard
            return turn
        self.turns += 1
        turn = Turn(heard.heard or "(nothing heard)")
        turn.heard = heard.heard
        self._close_question()  # a new question, or none: what was asked before is dropped
        if heard.decision == "confirm":
            text = heard.text
            self._ask(f"Did you say '{text}'?", lambda t: self._act_on_text(text, t), turn)
        else:
            turn.replies.append("Sorry, I did not catch that. Could you say it again?")
        return turn

    def close(self) -> None:
        if self._world is not None and hasattr(self._world, "close"):
            self._world.close()
        self._world = None
        if self.session is not None:
            self.session.close()  # the journal, then the lock

    # -- the states ------------------------------------------------------------------------

    def _ask(self, text: str, on_yes: Callable[[Turn], None], turn: Turn) -> None:
        resume = self._question.resume if self._question is not None else self.state
        self._question, self.state = _Question(text, on_yes, resume), State.ASKING
        turn.replies.append(text)

    def _close_question(self) -> _Question | None:
        """The open question, which the input being handled answers or drops."""
        question, self._question = self._question, None
        if question is not None:
            self.state = question.resume
        return question

    def _teach(self, report: RunReport) -> None:
        self._failure, self.state = _Failure(report, step_to_teach_before(self.tree, report)), State.TEACHING

    def _stop_teaching(self) -> None:
        self._failure, self.state = None, State.EDITING

    # -- understanding ---------------------------------------------------------------------

    def _handle(self, said: str, turn: Turn) -> None:
        parsed = self.understanding.parse(said, self.tree)
        question = self._close_question()
        if parsed.understood and question is not None and len(parsed.intents) == 1 and is_answer(parsed.intents[0]):
            turn.intents = parsed.intents
            if isinstance(parsed.intents[0], Yes):
                question.on_yes(turn)
            else:
                turn.replies.append("OK, I left it as it was.")
            return
        if not parsed.understood:
            self._not_understood(parsed, turn)
            return
        turn.intents = parsed.intents
        self._act(parsed.intents, turn, said)

    def _not_understood(self, parsed: Understood, turn: Turn) -> None:
        if parsed.question:
            suggestion = parsed.text
            self._ask(parsed.question, lambda t: self._act_on_text(suggestion, t), turn)
        elif parsed.problem:
            turn.replies.append(parsed.problem)
        else:
            tries = " or ".join(f"'{s}'" for s in parsed.suggestions[:3])
            turn.replies.append(f"Sorry, I did not understand that. You could say {tries}. Say 'help' for more.")

    def _act_on_text(self, text: str, turn: Turn) -> None:
        parsed = self.understanding.parse(text, self.tree)
        turn.intents = parsed.intents
        self._act(parsed.intents, turn, text)

    def _act(self, intents: list[Intent], turn: Turn, said: str) -> None:
        """Edits said together are one change; other intents act one by one, in order."""
        pending: list[Intent] = []
        for intent in [*intents, None]:
            if intent is not None and is_edit(intent):
                pending.append(intent)
                continue
            if pending:
                self._edit(pending, turn, said)
                pending = []
            if intent is not None:
                handler = self.handlers.get(type(intent))
                if handler is None:  # an intent the language has and the dialogue does not do yet
                    raise LanguageError(f"I understood '{intent.name}', but I cannot do it here.")
                handler(intent, turn)

    # -- editing ---------------------------------------------------------------------------

    def _edit(self, intents: list[Intent], turn: Turn, said: str) -> None:
        teach_before = self._failure.step if self.state is State.TEACHING and self._failure is not None else None
        result = apply_edits(self.tree, intents, Phrase(self.store, self.registry, teach_before))
        self.history.commit(result.tree, said)
        self.unsaved = True
        turn.changed = True
        turn.replies.extend(result.messages)
        if teach_before is not None:
            self._stop_teaching()
            turn.replies.append("Say 'try again' to run it again.")
        self._show(turn)

    # -- the session -------------------------------------------------------------------------

    def _undo(self, intent: Undo, turn: Turn) -> None:
        self._moved_in_history(f"Undone: {self.history.undo(intent.steps)}.", turn)

    def _redo(self, intent: Redo, turn: Turn) -> None:
        self._moved_in_history(f"Redone: {self.history.redo(intent.steps)}.", turn)

    def _moved_in_history(self, reply: str, turn: Turn) -> None:
        turn.changed = True
        self.unsaved = True
        turn.replies.append(reply)
        self._show(turn)

    def _unsaved_guard(self, what: str, then: Callable[[Turn], None], turn: Turn) -> None:
        if self.unsaved and self.tree.tbtn > new_tree().tbtn:
            self._ask(f"The tree has changes that are not saved. {what} anyway?", then, turn)
        else:
            then(turn)

    def _new(self, intent: New, turn: Turn) -> None:
        name = intent.tree_name or "new task"

        def start(t: Turn) -> None:
            self.history.commit(new_tree(name), f"new tree '{name}'")
            self.saved_as, self.unsaved = None, False
            self._stop_teaching()
            t.replies.append(f"Started a new tree, '{name}'.")
            self._show(t)

        self._unsaved_guard(f"Start '{name}'", start, turn)

    def _save(self, intent: Save, turn: Turn) -> None:
        name = intent.tree_name or self.saved_as or self.tree.name

        def save(t: Turn) -> None:
            path = self.store.save(self.tree, name, replace=True)
            self.saved_as, self.unsaved = name, False
            self.understanding = Understanding(self.registry, self.store.names())  # the new name can be said
            t.replies.append(f"Saved as '{name}' ({path}).")

        # The tree this session saved or loaded is updated without asking (its versions are kept).
        ours = self.saved_as is not None and slug(self.saved_as) == slug(name)
        taken = None if self.replace_saved or ours else self.store.taken(name)
        if taken is None:
            save(turn)
            return
        steps = f"{plural(taken.steps, 'step')}, " if taken.steps is not None else ""
        self._ask(f"'{taken.existing}' is already saved ({steps}{taken.path}); replace it?", save, turn)

    def _load(self, intent: Load, turn: Turn) -> None:
        name = self.store.find(intent.tree_name)
        previous = intent.previous  # "load the previous pick and place": the version saved before it

        def load(t: Turn) -> None:
            if previous:
                tree = self.store.load_previous(name, previous, self.registry)
                label = f"the version of '{name}' saved before the last"
            else:
                tree, label = self.store.load(name, self.registry), f"'{name}'"
            self.history.commit(tree, f"loaded {label}")
            self.saved_as, self.unsaved = name, False
            self._stop_teaching()
            t.replies.append(f"Loaded {label}.")
            self._show(t)

        self._unsaved_guard(f"Load '{name}'", load, turn)

    def _show_tree(self, intent: Show, turn: Turn) -> None:
        self._show(turn, say=True)

    def _list_skills(self, intent: ListSkills, turn: Turn) -> None:
        actions = ", ".join(s.name for s in self.registry.actions())
        conditions = ", ".join(s.name for s in self.registry.conditions())
        turn.replies.append(f"I can do these actions: {actions}. I can check these conditions: {conditions}.")

    def _help(self, intent: Help, turn: Turn) -> None:
        turn.replies.append(HELP)

    def _yes(self, intent: Yes, turn: Turn) -> None:
        turn.replies.append("There is nothing to confirm.")

    def _no(self, intent: No, turn: Turn) -> None:
        turn.replies.append("There is nothing to cancel.")

    def _stop(self, intent: Stop, turn: Turn) -> None:
        turn.replies.append("Nothing is running.")

    # -- running -----------------------------------------------------------------------------

    def _execute(self, intent: Execute, turn: Turn) -> None:
        if self.world_factory is None:
            turn.replies.append("There is no robot to run the task on in this session.")
            return
        if self._world is None:
            self._world = self.world_factory()
        self.running = narrated_runner(self.tree, self.registry, self._world, self.narrate, self.should_stop)
        try:
            report = self.running.run()
        finally:
            self.running = None
        self.run_reports.append(report)
        turn.run_reports.append(report)
        if report.outcome == "success":
            self._stop_teaching()
        elif report.outcome != "stopped":
            self._teach(report)  # the robot asks for help
        turn.replies.append(outcome_reply(report))
        self._show(turn, statuses=report.statuses, run=True)

    def stop_during_run(self, said: str) -> Turn:
        """A stop that arrived while a run was going (the run has already halted)."""
        self.turns += 1
        return Turn(said, ["Stopping."], intents=[Stop()])

    def stop(self) -> None:
        """Halt a run from another thread (the chat's input reader)."""
        runner = self.running
        if runner is not None:
            runner.stop()

    # -- showing -----------------------------------------------------------------------------

    def _show(self, turn: Turn, statuses: dict[str, str] | None = None, say: bool = False, run: bool = False) -> None:
        turn.tree_text = text_tree(self.tree, self.registry, statuses)
        if self.pictures:
            self._picture_count += 1
            kind = "run" if run else "tree"
            name = f"pictures/{self._picture_count:03d}-{kind}.png"
            try:
                where = self.session.picture(name) if self.session is not None else self.session_dir / name
                picture = render(self.tree, where, self.registry, statuses)
            except OutputError as error:  # a full disk: the change is on disk already, so say so and go on
                kept = " (the change was kept in the journal)" if turn.changed else ""
                turn.replies.append(f"I could not draw the tree: {error.message.rstrip('.')}{kept}.")
            else:
                turn.picture = str(picture.image or picture.dot)
                if picture.note:
                    turn.replies.append(picture.note)
        if say:
            steps = len(steps_node(behaviours(self.tree)[0]).children) if behaviours(self.tree) else 0
            turn.replies.append(f"This is '{self.saved_as or self.tree.name}': {plural(steps, 'step')}, {self.tree.tbtn} nodes.")

    def summary(self) -> dict[str, Any]:
        outcome = self.run_reports[-1].outcome if self.run_reports else None
        successes = [i for i, r in enumerate(self.run_reports, 1) if r.outcome == "success"]
        return {"ac": self.ac, "turns": self.turns, "tbtn": self.tree.tbtn, "runs": len(self.run_reports),
                "rc": successes[0] if successes else None, "outcome": outcome}

