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

Every accepted change goes through the core journal before it is
acknowledged, with the words it came from (as typed or heard, and in the
canonical phrase), and every run is journaled after it, so `btuf history`
can tell which fix followed which failure.

The machine (states, transitions, the dispatch table) is this file; the
values it keeps are `dialogue.turns`; the worlds (given by whoever built
the manager) and what is known from the start, `runs.Scene`; read-backs
of phrases not understood as they stand, `asking.Asking`; the named-tree
handlers, `tree_files.TreeFiles`; answers that only read, `replies`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable

from btuf import AmbiguousTarget, BTUFError, History, Journal, RunReport, Runner, TreeStore, new_tree, text_tree
from btuf.model import Tree
from btuf.registry import SkillRegistry

from .commands import Phrase, apply_edits
from .errors import LanguageError
from .language.intents import Execute, Export, Help, Intent, ListSkills, Load, New, No, Redo, ResetScene, Save, Show
from .language.intents import History as AskHistory
from .language.intents import Stop, Undo, Yes, is_answer, is_edit
from .language.reading import Situation
from .asking import Asking
from .observer import SessionObserver
from .replies import ANSWERS, draw, export_path, export_reply, history_replies, skills_reply, tree_summary
from .runs import Scene, outcome_reply, step_to_teach_before
from .tree_files import TreeFiles
from .turns import Failure, Question, Said, State, Turn

__all__ = ["DialogueManager", "Turn", "State"]


class DialogueManager(Asking, TreeFiles):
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
        self._know_saved_names()
        self.state = State.EDITING
        self._question: Question | None = None  # set exactly while ASKING
        self._failure: Failure | None = None  # set while TEACHING (and kept while a question is asked then)
        self.saved_as: str | None = None
        self.replace_saved = False  # saving over another saved tree replaces it without asking (--force)
        self.unsaved = False
        self.turns = 0
        self.ac = 0
        self.run_reports: list[RunReport] = []
        self._picture_count = 0
        self.scene = Scene(registry, world_factory, fresh_world_factory, warm=not journal.read_only)
        self.handlers: dict[type[Intent], Callable[[Any, Turn], None]] = {
            Undo: self._undo, Redo: self._redo, New: self._new, Save: self._save, Load: self._load, Show: self._show_tree,
            ListSkills: self._list_skills, Help: self._answer, Yes: self._answer, No: self._answer, Stop: self._answer,
            Execute: self._execute, ResetScene: self._reset_scene, AskHistory: self._history, Export: self._export,
        }

    # -- the public surface ---------------------------------------------------------------

    @property
    def tree(self) -> Tree:
        return self.history.current

    @property
    def world(self) -> Any:
        """The world the visible runs move (None until the first run)."""
        return self.scene.world

    @property
    def running(self) -> Runner | None:
        """The visible run going on (None between runs)."""
        return self.scene.running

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
            self.scene.check_ahead(self.tree)
        self.observer.replied(turn.replies)
        return turn

    def close(self) -> None:
        self.scene.close()
        if self.session is not None:
            self.session.close()  # the journal, then the lock

    # -- the states ------------------------------------------------------------------------

    def _ask(self, text: str, on_yes: Callable[[Turn], None], turn: Turn, pending: tuple[Intent, ...] = ()) -> None:
        resume = self._question.resume if self._question is not None else self.state
        self._question, self.state = Question(text, on_yes, resume, pending), State.ASKING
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

    def _close_question(self) -> Question | None:
        """The open question, which the input being handled answers or drops."""
        question, self._question = self._question, None
        if question is not None:
            self.state = question.resume
        return question

    def _teach(self, report: RunReport) -> None:
        self._failure, self.state = Failure(report, step_to_teach_before(self.tree, report)), State.TEACHING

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
            self._not_understood(parsed, turn)
            return
        turn.intents = parsed.intents
        self._act(parsed.intents, turn, Said(said, turn.heard))

    def _act(self, intents: list[Intent], turn: Turn, said: Said, label: str | None = None) -> None:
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

    def _edit(self, intents: list[Intent], turn: Turn, said: Said, label: str) -> None:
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

    def _export(self, intent: Export, turn: Turn) -> None:
        # Through the session, so the file is recorded as BTUF's and a read-only session writes none (it says so).
        where = (self.session.file(export_path(self.tree)) if self.session is not None
                 else self.session_dir / export_path(self.tree))
        turn.replies.append(export_reply(self.tree, self.registry, where))

    def _show_tree(self, intent: Show, turn: Turn) -> None:
        self._show(turn, say=True)

    def _list_skills(self, intent: ListSkills, turn: Turn) -> None:
        turn.replies.append(skills_reply(self.registry))

    def _answer(self, intent: Intent, turn: Turn) -> None:
        turn.replies.append(ANSWERS[type(intent)])

    def _history(self, intent: AskHistory, turn: Turn) -> None:
        turn.replies.extend(history_replies(self.journal.records, self.registry))

    # -- running -----------------------------------------------------------------------------

    def _execute(self, intent: Execute, turn: Turn) -> None:
        if self.scene.factory is None:
            turn.replies.append("There is no robot to run the task on in this session.")
            return
        report, checked = self.scene.run(self.tree, self.narrate, self.should_stop, self.observer)
        self.run_reports.append(report)
        turn.run_reports.append(report)
        self.history.record_run(report)
        if report.outcome == "success" and report.fresh_outcome == "failure" and checked is not None:
            self._teach(checked)  # it only worked because the world had changed: teach before the step that fails
        elif report.outcome == "success":
            self._stop_teaching()
        elif report.outcome != "stopped":
            self._teach(report)  # the robot asks for help
        if self.state is State.TEACHING:
            self.scene.prepare()  # the fix's run will be from a changed world: its check's world is built meanwhile
        turn.replies.append(outcome_reply(report))
        self._show(turn, statuses=report.statuses, run=True)

    def stop_during_run(self, said: str) -> Turn:
        """A stop that arrived while a run was going (the run has already halted)."""
        self.turns += 1
        return Turn(said, ["Stopping."], intents=[Stop()])

    def stop(self) -> None:
        """Halt a run from another thread (the chat's input reader), and the check from the start beside it."""
        self.scene.stop()

    def _reset_scene(self, intent: ResetScene, turn: Turn) -> None:
        if self.scene.factory is None:
            turn.replies.append("There is no scene to reset in this session.")
            return
        self.scene.reset()
        turn.replies.append("The scene is back as the scenario starts: the arm tucked under the table and everything "
                            "where it began. The tree is unchanged.")

    # -- showing -----------------------------------------------------------------------------

    def _show(self, turn: Turn, statuses: dict[str, str] | None = None, say: bool = False, run: bool = False) -> None:
        # Shown under the name it was saved or loaded as ("save as X" names what is on screen X).
        shown = self.tree.renamed(self.saved_as) if self.saved_as and self.saved_as != self.tree.name else self.tree
        if not run:  # a run's statuses reach the observer through run_ended
            self.observer.tree_changed(shown)
            if turn.changed:
                self.scene.check_ahead(self.tree)  # before drawing: the check gets the picture's time too
        turn.tree_text = text_tree(shown, self.registry, statuses)
        if self.pictures:
            self._picture_count += 1
            stem = f"{self._picture_count:03d}-{'run' if run else 'tree'}"
            where = (self.session.picture_path(stem) if self.session is not None
                     else self.session_dir / "pictures" / f"{stem}.png")
            draw(turn, shown, self.registry, where, statuses)
        if say:
            turn.replies.append(tree_summary(self.tree, self.saved_as or self.tree.name))

    def summary(self) -> dict[str, Any]:
        outcome = self.run_reports[-1].outcome if self.run_reports else None
        successes = [i for i, r in enumerate(self.run_reports, 1) if r.outcome == "success"]
        return {"ac": self.ac, "turns": self.turns, "tbtn": self.tree.tbtn, "runs": len(self.run_reports),
                "rc": successes[0] if successes else None, "outcome": outcome}

