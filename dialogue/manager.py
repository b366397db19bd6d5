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
  it is. A run that succeeds only because earlier runs had changed the
  world teaches too: it is checked from the scenario's start in a second,
  headless world (`runs.FreshCheck`, beside the visible run), and the step
  that fails from the start is the one to teach before.

A question asked while teaching returns to teaching when it is answered or
dropped. Each intent type has one handler, found in one table
(`DialogueManager.handlers`); the edits of one phrase go to
`dialogue.commands` together.

Runs are given a `World` by whoever built the manager (the PyBullet arm in
`btuf chat`, nothing at all in some tests); how a run is watched and what
is said after it is `dialogue.runs`. Every accepted change goes through the
core journal before it is acknowledged, with the words it came from (as
typed or heard, and in the canonical phrase), and every run is journaled
after it, so `btuf history` can tell which fix followed which failure.

About 540 lines, over the usual 350: the states, their transitions and the
handler of every intent are one machine, and read best in one file. The
bookkeeping of outcomes from the start (`_from_start`, `_checking`) is the
part that could move out next, beside `runs.FreshCheck`.
"""

from __future__ import annotations

from concurrent.futures import Future
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any, Callable

from btuf import (
    AmbiguousTarget, BTUFError, History, Journal, OutputError, RunReport, Runner, TeachingHistory, TreeStore, new_tree, render,
    text_tree,
)
from btuf.guided import behaviours, plural, steps_node
from btuf.store import slug
from btuf.model import Tree
from btuf.registry import SkillRegistry

from .canonical import canonical_phrase
from .commands import Phrase, apply_edits
from .errors import LanguageError
from .language.intents import (
    Execute, Export, Help, Intent, ListSkills, Load, New, No, Redo, ResetScene, Save, Show, Stop, Undo, Yes, intents_to_json,
    is_answer, is_edit,
)
from .language.intents import History as AskHistory
from .language.reading import Reader, Situation
from .language.understanding import Understanding, Understood
from .observer import SessionObserver
from .runs import FreshCheck, narrated_runner, outcome_reply, step_to_teach_before, with_fresh

__all__ = ["DialogueManager", "Turn", "State"]

HELP = (
    "Tell me the steps of the task and I build it as a behaviour tree. For example: "
    "'add free arm, reach object and grasp object', 'insert inspect object at position 4', "
    "'the task is done when the object is placed on the table', "
    "'check if obstacle removed, otherwise remove obstacle', 'remove step 3', 'undo', "
    "'run it', 'stop', 'reset the scene', 'save as pick and place', 'load pick and place', 'show the tree', "
    "'what did I change', 'what can you do'."
)


KNOWN_TREES = 32  # trees whose outcome from the start is remembered: more than a session goes back and forth between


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
    pending: tuple[Intent, ...] = ()  # what "yes" does, when the question reads back a reading


@dataclass(frozen=True)
class _Said:
    """The words a change came from, for the teaching history: as said, and the recogniser's own (when spoken)."""

    phrase: str
    heard: str | None = None

    def details(self, intents: list[Intent], registry: SkillRegistry) -> dict[str, Any]:
        return {"change": "edit", "phrase": self.phrase, "heard": self.heard,
                "via": "spoken" if self.heard is not None else "typed", "canonical": canonical_phrase(intents, registry)}


@dataclass(frozen=True)
class _Failure:
    report: RunReport
    step: str | None  # the id of the step to teach before (None when the failure is in no step)


class DialogueManager:
    """One caregiver's session: `handle` an input, get a `Turn` back."""

    def __init__(self, registry: SkillRegistry, session_dir: str | Path, *, store: TreeStore | None = None,
                 world_factory: Callable[[], Any] | None = None, start: Tree | None = None,
                 narrate: Callable[[str], None] | None = None, should_stop: Callable[[], bool] | None = None,
                 pictures: bool = True, observer: SessionObserver | None = None,
                 fresh_world_factory: Callable[[], Any] | None = None, session: Any = None) -> None:
        """`fresh_world_factory` opens a headless world at the scenario's start (same scenario and seed as
        `world_factory`'s): with it, a success from a changed world is checked from the start. `session`
        (btuf.session.Session) is the journal, files and lock of a session opened safely; without it,
        the folder is used as it is (tests)."""
        self.registry = registry
        self.session_dir = Path(session_dir)
        self.store = store or TreeStore()
        self.world_factory = world_factory
        self.narrate = narrate or (lambda line: None)
        self.should_stop = should_stop or (lambda: False)
        self.observer = observer or SessionObserver()  # the live view, when there is one
        self.session = session
        if session is not None:
            journal = session.journal
            self.pictures = pictures and not journal.read_only
        else:
            self.pictures = pictures
            self.session_dir.mkdir(parents=True, exist_ok=True)
            journal = Journal.open(self.session_dir / "journal.jsonl")
        self.journal = journal
        self.restored = len([r for r in journal.records if r.get("op") not in ("start", "run")])
        self.history = History.recover(journal, start or new_tree("new task"))
        if start is not None and self.restored == 0 and self.history.current != start and not journal.read_only:
            self.history.commit(start, "start", {"change": "start"})
        self.understanding = Understanding(registry, self.store.names())
        self.reader = Reader(registry, self.store.names(), self.store)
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
        self._fresh = FreshCheck(fresh_world_factory, registry) if fresh_world_factory is not None else None
        if self._fresh is not None and not journal.read_only:
            self._fresh.warm()  # its worker starts now, so it is ready before the first success can need it
        self._scene_changed = False  # a run has moved the world since it was built or reset
        self._from_start: dict[Tree, RunReport] = {}  # trees whose run from the scenario's start is known, and how it went
        self._checking: tuple[Tree, Future] | None = None  # a check from the start going on in the background
        self.handlers: dict[type[Intent], Callable[[Any, Turn], None]] = {
            Undo: self._undo, Redo: self._redo, New: self._new, Save: self._save, Load: self._load, Show: self._show_tree,
            ListSkills: self._list_skills, Help: self._help, Yes: self._yes, No: self._no, Stop: self._stop,
            Execute: self._execute, ResetScene: self._reset_scene, AskHistory: self._history, Export: self._export,
        }

    # -- the public surface ---------------------------------------------------------------

    @property
    def tree(self) -> Tree:
        return self.history.current

    @property
    def world(self) -> Any:
        """The world the visible runs move (None until the first run)."""
        return self._world

    @property
    def teaching(self) -> RunReport | None:
        """The failed run the robot asked for help with, while it waits for that help."""
        return self._failure.report if self._failure is not None else None

    def handle(self, said: str) -> Turn:
        """One operator input: understand it, act on it, and say what happened."""
        return self._input(Turn(said))

    def _input(self, turn: Turn) -> Turn:
        self.turns += 1
        self.observer.heard(turn.said)
        try:
            self._handle(turn.said, turn)
        except AmbiguousTarget as error:  # "'reach object' is at step 2 and step 5. Which one do you mean?"
            example = {"remove": "remove", "move": "move"}.get(turn.intents[0].name if turn.intents else "", "before")
            turn.replies.append(f"{error.message} Say it with the number, for example '{example} {error.candidates[-1]}'.")
        except BTUFError as error:  # an edit that cannot be done, said in words; nothing changed
            turn.replies.append(error.message)
        if turn.changed:
            self.ac += 1
            self._check_ahead()
        self.observer.replied(turn.replies)
        return turn

    def handle_heard(self, heard) -> Turn:
        """One spoken input (a `listening.Heard`): act, confirm or ask again, as its decision says."""
        if heard.decision == "apply":
            return self._input(Turn(heard.text, heard=heard.heard))
        self.turns += 1
        turn = Turn(heard.heard or "(nothing heard)")
        turn.heard = heard.heard
        self.observer.heard(turn.said)
        self._close_question()  # a new question, or none: what was asked before is dropped
        if heard.decision == "confirm":
            text = heard.text
            self._ask(f"Did you say '{text}'?", lambda t: self._act_on_text(text, t, _Said(text, heard.heard)), turn)
        else:
            turn.replies.append("Sorry, I did not catch that. Could you say it again?")
        self.observer.replied(turn.replies)
        return turn

    def close(self) -> None:
        if self._fresh is not None:
            self._fresh.close()
        if self._world is not None and hasattr(self._world, "close"):
            self._world.close()
        self._world = None
        if self.session is not None:
            self.session.close()  # the journal, then the lock

    # -- the states ------------------------------------------------------------------------

    def _ask(self, text: str, on_yes: Callable[[Turn], None], turn: Turn, pending: tuple[Intent, ...] = ()) -> None:
        resume = self._question.resume if self._question is not None else self.state
        self._question, self.state = _Question(text, on_yes, resume, pending), State.ASKING
        turn.replies.append(text)

    def situation(self, running: bool = False) -> Situation:
        """What the next input is read against: a failure waiting for its fix, a run, an open question."""
        failed = None
        if self.state is State.TEACHING or (self._question is not None and self._question.resume is State.TEACHING):
            failed = self._failed_skill()
        question = self._question
        return Situation(failed_step=failed, running=running, asking=question is not None,
                         pending=tuple(i.to_json() for i in question.pending) if question is not None else ())

    def _failed_skill(self) -> str | None:
        """The skill of the step the robot asked for help before (a chain is named by its first action)."""
        if self._failure is None or self._failure.step is None:
            return None
        node = next((n for n in self.tree.nodes() if n.id == self._failure.step), None)
        while node is not None and node.skill is None and node.children:
            node = node.children[-1] if node.children[-1].skill is None or len(node.children) == 1 else node.children[0]
        return node.skill if node is not None else None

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
        parsed = self.reader.read(said, self.tree, self.situation())
        question = self._close_question()
        if parsed.understood and question is not None and len(parsed.intents) == 1 and is_answer(parsed.intents[0]):
            turn.intents = parsed.intents
            if isinstance(parsed.intents[0], Yes):
                question.on_yes(turn)
            else:
                turn.replies.append("OK, I left it as it was.")
            return
        if not parsed.understood:
            self._not_understood(parsed, turn, said)
            return
        turn.intents = parsed.intents
        self._act(parsed.intents, turn, _Said(said, turn.heard))

    def _not_understood(self, parsed: Understood, turn: Turn, said: str = "") -> None:
        words = _Said(turn.said, turn.heard)
        if parsed.pending:  # a reading outside the grammar: read back, done only on "yes"
            pending = tuple(i for i in parsed.pending if not is_answer(i))  # "no, step 4": the corrected edit
            label = parsed.text if parsed.text and parsed.text != turn.said else None  # "Did you mean X?": X is the change
            self._ask(parsed.question or "Shall I?", lambda t: self._act_pending(pending, t, words, label), turn, pending)
        elif parsed.question and not parsed.text.strip() or (parsed.question and not parsed.suggestions and not parsed.corrections
                                                            and parsed.confidence == 0):
            turn.replies.append(parsed.question)  # two meanings ("reset"): the person says which
        elif parsed.question:
            suggestion = parsed.text
            self._ask(parsed.question, lambda t: self._act_on_text(suggestion, t, words), turn)
        elif parsed.problem:
            turn.replies.append(parsed.problem)
        else:
            tries = " or ".join(f"'{s}'" for s in parsed.suggestions[:3])
            turn.replies.append(f"Sorry, I did not understand that. You could say {tries}. Say 'help' for more.")

    def _act_pending(self, intents: tuple[Intent, ...], turn: Turn, said: _Said, label: str | None = None) -> None:
        """Do what a confirmed read-back proposed; `said` is what the person said to get there."""
        turn.intents = list(intents)
        self._act(list(intents), turn, said, label)

    def _act_on_text(self, text: str, turn: Turn, words: _Said) -> None:
        """Act on `text` (a reading confirmed by "yes"); `words` are what was said to get there."""
        parsed = self.understanding.parse(text, self.tree)
        turn.intents = parsed.intents
        self._act(parsed.intents, turn, words, text)

    def _act(self, intents: list[Intent], turn: Turn, said: _Said, label: str | None = None) -> None:
        """Edits said together are one change; other intents act one by one, in order."""
        pending: list[Intent] = []
        for intent in [*intents, None]:
            if intent is not None and is_edit(intent):
                pending.append(intent)
                continue
            if pending:
                self._edit(pending, turn, said, label or said.phrase)
                pending = []
            if intent is not None:
                handler = self.handlers.get(type(intent))
                if handler is None:  # an intent the language has and the dialogue does not do yet
                    raise LanguageError(f"I understood '{intent.name}', but I cannot do it here.")
                handler(intent, turn)

    # -- editing ---------------------------------------------------------------------------

    def _edit(self, intents: list[Intent], turn: Turn, said: _Said, label: str) -> None:
        teach_before = self._failure.step if self.state is State.TEACHING and self._failure is not None else None
        if teach_before is not None and all(n.id != teach_before for n in self.tree.nodes()):
            teach_before = None  # the failed step was undone meanwhile: the edit goes where it says
        result = apply_edits(self.tree, intents, Phrase(self.store, self.registry, teach_before))
        self.history.commit(result.tree, label, said.details(intents, self.registry))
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
            self.history.commit(new_tree(name), f"new tree '{name}'", {"change": "new"})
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
            self.reader = Reader(self.registry, self.store.names(), self.store)
            t.replies.append(f"Saved as '{name}' ({path}).")

        def replace_asked(t: Turn) -> None:
            # The tree this session saved or loaded is updated without asking (its versions are kept).
            ours = self.saved_as is not None and slug(self.saved_as) == slug(name)
            taken = None if self.replace_saved or ours else self.store.taken(name)
            if taken is None:
                save(t)
                return
            steps = f"{plural(taken.steps, 'step')}, " if taken.steps is not None else ""
            self._ask(f"'{taken.existing}' is already saved ({steps}{taken.path}); replace it?", save, t)

        known = self._from_start.get(self.tree)
        if known is not None and known.outcome == "failure":
            where = f"{known.failed_node} fails" if known.failed_node else "it fails"
            self._ask(f"This tree does not work from the start: {where}. Save it as '{name}' anyway?", replace_asked, turn)
        else:
            replace_asked(turn)

    def _load(self, intent: Load, turn: Turn) -> None:
        name = self.store.find(intent.tree_name)
        previous = intent.previous  # "load the previous pick and place": the version saved before it

        def load(t: Turn) -> None:
            if previous:
                tree = self.store.load_previous(name, previous, self.registry)
                label = f"the version of '{name}' saved before the last"
            else:
                tree, label = self.store.load(name, self.registry), f"'{name}'"
            self.history.commit(tree, f"loaded {label}", {"change": "load"})
            self.saved_as, self.unsaved = name, False
            self._stop_teaching()
            t.replies.append(f"Loaded {label}.")
            self._show(t)

        self._unsaved_guard(f"Load '{name}'", load, turn)

    def _export(self, intent: Export, turn: Turn) -> None:
        from btuf import to_xml, write_regular_file
        from btuf.btcpp import tree_id

        path = self.session_dir / "export" / f"{tree_id(self.tree.name)}.xml"
        write_regular_file(path, to_xml(self.tree, self.registry).encode("utf-8"))
        turn.replies.append(f"Exported the tree as BehaviorTree.CPP XML, which Groot2 opens: {path}.")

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

    def _history(self, intent: AskHistory, turn: Turn) -> None:
        changes = TeachingHistory.from_records(self.journal.records, self.registry).last(3)
        if not changes:
            turn.replies.append("Nothing has been taught in this session yet.")
            return
        turn.replies.append(f"The last {plural(len(changes), 'change')} you taught:" if len(changes) > 1
                            else "The last change you taught:")
        for change in changes:
            said = f" ('{change.said}')" if change.canonical and change.said != change.canonical else ""
            after = f", after a run that {change.followed.describe().rstrip('.')}" if change.followed is not None else ""
            then = f"; the next run {change.next_run.describe().rstrip('.')}" if change.next_run is not None else ""
            turn.replies.append(f"{change.number}. {change.edit}{said}{after}{then}.")

    # -- running -----------------------------------------------------------------------------

    def _execute(self, intent: Execute, turn: Turn) -> None:
        if self.world_factory is None:
            turn.replies.append("There is no robot to run the task on in this session.")
            return
        if self._world is None:
            self._world, self._scene_changed = self.world_factory(), False
        tree, from_start = self.tree, not self._scene_changed
        # A simulated run from the start is deterministic (same scenario and seed), so a tree's outcome from the
        # start is known once it ran there or was checked there; only a tree not known yet is checked beside the run.
        known = self._from_start.get(tree) if self._fresh is not None else None
        fresh = self._check_from_start(tree) if not from_start and known is None else None
        runner = self.running = narrated_runner(tree, self.registry, self._world, self.narrate, self.should_stop,
                                                on_tick=self.observer.run_ticked)
        self.observer.run_started(runner)
        try:
            report = self.running.run()
        finally:
            self.running = None
        self.observer.run_ended(runner, report)
        self._scene_changed = self._scene_changed or report.ticks > 0
        checked = self._fresh_result(fresh, report) if fresh is not None else known if not from_start else None
        self._checking = None
        if report.outcome == "success" and not from_start:
            with_fresh(report, checked)
        if from_start and report.outcome in ("success", "failure") and self._fresh is not None:
            self._know_from_start(tree, report)
        elif fresh is not None and checked is not None and checked.outcome in ("success", "failure"):
            self._know_from_start(tree, checked)
        self.run_reports.append(report)
        turn.run_reports.append(report)
        self.history.record_run(report)
        if report.outcome == "success" and report.fresh_outcome == "failure" and checked is not None:
            self._teach(checked)  # it only worked because the world had changed: teach before the step that fails
        elif report.outcome == "success":
            self._stop_teaching()
        elif report.outcome != "stopped":
            self._teach(report)  # the robot asks for help
        if self.state is State.TEACHING and self._fresh is not None:
            self._fresh.prepare()  # the fix's run will be from a changed world: its check's world is built meanwhile
        turn.replies.append(outcome_reply(report))
        self._show(turn, statuses=report.statuses, run=True)

    def stop_during_run(self, said: str) -> Turn:
        """A stop that arrived while a run was going (the run has already halted)."""
        self.turns += 1
        return Turn(said, ["Stopping."], intents=[Stop()])

    def stop(self) -> None:
        """Halt a run from another thread (the chat's input reader), and the check from the start beside it."""
        runner = self.running
        if runner is not None:
            runner.stop()
        if self._fresh is not None:
            self._fresh.stop()

    def _check_from_start(self, tree: Tree) -> Future | None:
        """The check from the start of `tree`: the one already going since it was made, or a new one."""
        if self._fresh is None:
            return None
        if self._checking is not None and self._checking[0] == tree:
            return self._checking[1]
        if self._checking is not None:
            self._checking[1].cancel()  # a check of a tree that is no longer the one on screen
        self._checking = (tree, self._fresh.start(tree))
        return self._checking[1]

    def _check_ahead(self) -> None:
        """After a change in a changed world, start checking the new tree from the start while the person reads on."""
        if self._fresh is not None and self._scene_changed and self.tree not in self._from_start:
            self._check_from_start(self.tree)

    def _know_from_start(self, tree: Tree, report: RunReport) -> None:
        self._from_start[tree] = report
        while len(self._from_start) > KNOWN_TREES:
            del self._from_start[next(iter(self._from_start))]  # the oldest

    def _fresh_result(self, fresh, report: RunReport) -> RunReport | None:
        """The check from the start, when the visible run succeeded; else it is stopped and not waited for."""
        if report.outcome != "success" or self._fresh is None:
            if self._fresh is not None:
                self._fresh.stop()
            return None
        try:
            return fresh.result()
        except Exception:  # a second world that cannot open (or a check cancelled) does not fail the visible run
            return None

    def _reset_scene(self, intent: ResetScene, turn: Turn) -> None:
        if self.world_factory is None:
            turn.replies.append("There is no scene to reset in this session.")
            return
        if self._world is not None:
            if hasattr(self._world, "reset"):
                self._world.reset()
            else:  # a world that cannot reset itself is replaced by a new one
                if hasattr(self._world, "close"):
                    self._world.close()
                self._world = self.world_factory()
        self._scene_changed = False
        turn.replies.append("The scene is back as the scenario starts: the arm tucked under the table and everything "
                            "where it began. The tree is unchanged.")

    # -- showing -----------------------------------------------------------------------------

    def _show(self, turn: Turn, statuses: dict[str, str] | None = None, say: bool = False, run: bool = False) -> None:
        if not run:  # a run's statuses reach the observer through run_ended
            self.observer.tree_changed(self.tree)
            if turn.changed:
                self._check_ahead()  # before drawing: the check gets the picture's time too
        turn.tree_text = text_tree(self.tree, self.registry, statuses)
        if self.pictures:
            self._picture_count += 1
            stem = f"{self._picture_count:03d}-{'run' if run else 'tree'}"
            try:
                where = (self.session.picture_path(stem) if self.session is not None
                         else self.session_dir / "pictures" / f"{stem}.png")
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

