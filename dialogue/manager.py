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

Runs are given a `World` by whoever built the manager (the PyBullet arm in
`btuf chat`, nothing at all in some tests). Every accepted change goes
through the core journal before it is acknowledged.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from btuf import (
    AddAction, AddAlternative, AddChain, AddCondition, After, Alternative, AmbiguousTarget, Before, BTUFError, Condition, History,
    Index, Journal, Last, Move, Named, NodeRef, Remove, RunReport, Runner, Step, TreeStore, new_tree, render,
    apply, text_tree,
)
from btuf.guided import addresses, all_steps, behaviours, steps_node
from btuf.model import Kind, Tree, find_path
from btuf.registry import SkillRegistry

from .language.understanding import Understanding, Understood

__all__ = ["DialogueManager", "Turn", "EDIT_INTENTS"]

EDIT_INTENTS = {"add_action", "add_condition", "add_chain", "remove", "move", "add_alternative"}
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
    intents: list[dict[str, Any]] = field(default_factory=list)
    tree_text: str | None = None
    picture: str | None = None
    run_reports: list[RunReport] = field(default_factory=list)
    heard: str | None = None  # for spoken inputs: the recogniser's words

    @property
    def reply(self) -> str:
        return " ".join(self.replies)

    def to_json(self) -> dict[str, Any]:
        data = {"said": self.said, "reply": self.reply, "changed": self.changed, "intents": self.intents,
                "picture": self.picture, "runs": [r.outcome for r in self.run_reports]}
        if self.heard is not None:
            data["heard"] = self.heard
        return data


@dataclass
class _Question:
    text: str
    on_yes: Callable[[Turn], None]


class DialogueManager:
    def __init__(
        self,
        registry: SkillRegistry,
        session_dir: str | Path,
        *,
        store: TreeStore | None = None,
        world_factory: Callable[[], Any] | None = None,
        start: Tree | None = None,
        narrate: Callable[[str], None] | None = None,
        should_stop: Callable[[], bool] | None = None,
        pictures: bool = True,
    ) -> None:
        self.registry = registry
        self.session_dir = Path(session_dir)
        self.store = store or TreeStore()
        self.world_factory = world_factory
        self.narrate = narrate or (lambda line: None)
        self.should_stop = should_stop or (lambda: False)
        self.pictures = pictures
        self.session_dir.mkdir(parents=True, exist_ok=True)
        journal = Journal.open(self.session_dir / "journal.jsonl")
        self.restored = len([r for r in journal.records if r.get("op") != "start"])
        self.history = History.recover(journal, start or new_tree("new task"))
        if start is not None and self.restored == 0 and self.history.current != start:
            self.history.commit(start, "start")
        self.understanding = Understanding(registry, self.store.names())
        self._world = None
        self._question: _Question | None = None
        self.teaching: RunReport | None = None
        self._failed_step: str | None = None  # the id of the step to teach before
        self.saved_as: str | None = None
        self.unsaved = False
        self.turns = 0
        self.ac = 0
        self.run_reports: list[RunReport] = []
        self._picture_count = 0
        self.running: Runner | None = None

    # -- the public surface ---------------------------------------------------------------

    @property
    def tree(self) -> Tree:
        return self.history.current

    def handle(self, said: str) -> Turn:
        """One operator input: understand it, act on it, and say what happened."""
        self.turns += 1
        turn = Turn(said)
        try:
            self._handle(said, turn)
        except AmbiguousTarget as error:  # "'reach object' is at step 2 and step 5. Which one do you mean?"
            example = {"remove": "remove", "move": "move"}.get(turn.intents[0]["intent"] if turn.intents else "", "before")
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
        if heard.decision == "confirm":
            text = heard.text
            question = f"Did you say '{text}'?"
            self._question = _Question(question, lambda t: self._act_on_text(text, t))
            turn.replies.append(question)
        else:
            self._question = None
            turn.replies.append("Sorry, I did not catch that. Could you say it again?")
        return turn

    def close(self) -> None:
        if self._world is not None and hasattr(self._world, "close"):
            self._world.close()
        self._world = None

    # -- understanding ---------------------------------------------------------------------

    def _handle(self, said: str, turn: Turn) -> None:
        parsed = self.understanding.parse(said, self.tree)
        question, self._question = self._question, None
        if parsed.understood and question is not None and [i["intent"] for i in parsed.intents] in (["yes"], ["no"]):
            turn.intents = parsed.intents
            if parsed.intents[0]["intent"] == "yes":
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
            self._question = _Question(parsed.question, lambda t: self._act_on_text(suggestion, t))
            turn.replies.append(parsed.question)
        elif parsed.problem:
            turn.replies.append(parsed.problem)
        else:
            tries = " or ".join(f"'{s}'" for s in parsed.suggestions[:3])
            turn.replies.append(f"Sorry, I did not understand that. You could say {tries}. Say 'help' for more.")

    def _act_on_text(self, text: str, turn: Turn) -> None:
        parsed = self.understanding.parse(text, self.tree)
        turn.intents = parsed.intents
        self._act(parsed.intents, turn, text)

    def _act(self, intents: list[dict[str, Any]], turn: Turn, said: str) -> None:
        """Edits said together are one change; other intents act one by one, in order."""
        pending: list[dict[str, Any]] = []
        for intent in [*intents, None]:
            if intent is not None and intent["intent"] in EDIT_INTENTS:
                pending.append(intent)
                continue
            if pending:
                self._edit(pending, turn, said)
                pending = []
            if intent is not None:
                getattr(self, f"_do_{intent['intent']}")(intent, turn)

    # -- editing ---------------------------------------------------------------------------

    def _edit(self, intents: list[dict[str, Any]], turn: Turn, said: str) -> None:
        teaching = self.teaching is not None and self._failed_step is not None
        tree = self.tree
        messages: list[str] = []
        added: dict[str, str] = {}  # skill -> id of the node this phrase just added
        for intent in intents:
            edit = self._edit_for(intent, added, teaching)
            before = {n.id for n in tree.nodes()}
            result = apply(tree, edit, self.registry)
            for node in result.tree.nodes():
                if node.id not in before and node.skill and node.kind is Kind.ACTION:
                    added[node.skill] = node.id
            tree = result.tree
            messages.extend(result.messages)
        self.history.commit(tree, said)
        self.unsaved = True
        turn.changed = True
        turn.replies.extend(messages)
        if teaching:
            self.teaching, self._failed_step = None, None
            turn.replies.append("Say 'try again' to run it again.")
        self._show(turn)

    def _edit_for(self, intent: dict[str, Any], added: dict[str, str], teaching: bool):
        kind = intent["intent"]
        at = self._position(intent.get("at"), added)
        if teaching and at is None and kind in ("add_action", "add_chain") and not intent.get("replace"):
            at = Before(NodeRef(self._failed_step))  # where the failure was: thesis phase 2 in one phrase
        if kind == "add_action":
            return AddAction(intent["skill"], at=at)
        if kind == "add_condition":
            return AddCondition(intent["condition"])
        if kind == "add_chain":
            replace = self._target(intent["replace"]) if intent.get("replace") else None
            return AddChain(intent["condition"], tuple(intent["actions"]), at=None if replace else at, replace=replace)
        if kind == "remove":
            return Remove(self._target(intent["target"]))
        if kind == "move":
            return Move(self._target(intent["target"]), self._position(intent.get("at"), added))
        if kind == "add_alternative":
            name = self.store.find(intent["name"])
            return AddAlternative(name, self.store.load(name, self.registry))
        raise BTUFError(f"I cannot do '{kind}' as an edit.")

    @staticmethod
    def _target(target: dict[str, Any]):
        if "step" in target:
            return Step(*(int(p) for p in str(target["step"]).split(".")))
        if "condition" in target:
            return Condition(int(target["condition"]))
        if "alternative" in target:
            return Alternative(int(target["alternative"]))
        if "last" in target:
            return Last()
        return Named(target["name"])

    @staticmethod
    def _position(at: dict[str, Any] | None, added: dict[str, str]):
        if at is None:
            return None
        if "index" in at:
            return Index(int(at["index"]))
        side, skill = ("before", at["before"]) if "before" in at else ("after", at["after"])
        # "add A and B after X": B goes after the A this phrase just added, not another A.
        target = NodeRef(added[skill]) if skill in added else Named(skill)
        return Before(target) if side == "before" else After(target)

    # -- the session -------------------------------------------------------------------------

    def _do_undo(self, intent: dict[str, Any], turn: Turn) -> None:
        self._moved_in_history(f"Undone: {self.history.undo(int(intent.get('steps', 1)))}.", turn)

    def _do_redo(self, intent: dict[str, Any], turn: Turn) -> None:
        self._moved_in_history(f"Redone: {self.history.redo(int(intent.get('steps', 1)))}.", turn)

    def _moved_in_history(self, reply: str, turn: Turn) -> None:
        turn.changed = True
        self.unsaved = True
        turn.replies.append(reply)
        self._show(turn)

    def _unsaved_guard(self, what: str, then: Callable[[Turn], None], turn: Turn) -> None:
        if self.unsaved and self.tree.tbtn > new_tree().tbtn:
            question = f"The tree has changes that are not saved. {what} anyway?"
            self._question = _Question(question, then)
            turn.replies.append(question)
        else:
            then(turn)

    def _do_new(self, intent: dict[str, Any], turn: Turn) -> None:
        name = intent.get("name") or "new task"

        def start(t: Turn) -> None:
            self.history.commit(new_tree(name), f"new tree '{name}'")
            self.saved_as, self.unsaved, self.teaching = None, False, None
            t.replies.append(f"Started a new tree, '{name}'.")
            self._show(t)

        self._unsaved_guard(f"Start '{name}'", start, turn)

    def _do_save(self, intent: dict[str, Any], turn: Turn) -> None:
        name = intent.get("name") or self.saved_as or self.tree.name
        path = self.store.save(self.tree, name)
        self.saved_as, self.unsaved = name, False
        self.understanding = Understanding(self.registry, self.store.names())  # the new name can be said
        turn.replies.append(f"Saved as '{name}' ({path}).")

    def _do_load(self, intent: dict[str, Any], turn: Turn) -> None:
        name = self.store.find(intent["name"])

        def load(t: Turn) -> None:
            tree = self.store.load(name, self.registry)
            self.history.commit(tree, f"loaded '{name}'")
            self.saved_as, self.unsaved, self.teaching = name, False, None
            t.replies.append(f"Loaded '{name}'.")
            self._show(t)

        self._unsaved_guard(f"Load '{name}'", load, turn)

    def _do_show(self, intent: dict[str, Any], turn: Turn) -> None:
        self._show(turn, say=True)

    def _do_list_skills(self, intent: dict[str, Any], turn: Turn) -> None:
        actions = ", ".join(s.name for s in self.registry.actions())
        conditions = ", ".join(s.name for s in self.registry.conditions())
        turn.replies.append(f"I can do these actions: {actions}. I can check these conditions: {conditions}.")

    def _do_help(self, intent: dict[str, Any], turn: Turn) -> None:
        turn.replies.append(HELP)

    def _do_yes(self, intent: dict[str, Any], turn: Turn) -> None:
        turn.replies.append("There is nothing to confirm.")

    def _do_no(self, intent: dict[str, Any], turn: Turn) -> None:
        turn.replies.append("There is nothing to cancel.")

    def _do_stop(self, intent: dict[str, Any], turn: Turn) -> None:
        turn.replies.append("Nothing is running.")

    # -- running -----------------------------------------------------------------------------

    def _do_execute(self, intent: dict[str, Any], turn: Turn) -> None:
        if self.world_factory is None:
            turn.replies.append("There is no robot to run the task on in this session.")
            return
        if self._world is None:
            self._world = self.world_factory()
        names = addresses(self.tree)
        announced: set[str] = set()

        def each_tick(runner: Runner) -> None:
            for node_id, status in runner.statuses.items():
                node = runner.model[node_id]
                if status != "not ticked" and node.kind is Kind.ACTION and node_id not in announced:
                    announced.add(node_id)
                    self.narrate(f"{names.get(node_id, node_id).capitalize()}: {self.registry.name(node.skill)}.")
            if self.should_stop():
                runner.stop()

        runner = Runner(self.tree, self.registry, context=self._world, world=self._world, on_tick=each_tick)
        self.running = runner
        try:
            report = runner.run()
        finally:
            self.running = None
        self.run_reports.append(report)
        turn.run_reports.append(report)
        self._after_run(report, turn)

    def stop_during_run(self, said: str) -> Turn:
        """A stop that arrived while a run was going (the run has already halted)."""
        self.turns += 1
        return Turn(said, ["Stopping."], intents=[{"intent": "stop"}])

    def stop(self) -> None:
        """Halt a run from another thread (the chat's input reader)."""
        runner = self.running
        if runner is not None:
            runner.stop()

    def _after_run(self, report: RunReport, turn: Turn) -> None:
        collisions = f"{report.collisions} collision{'s' if report.collisions != 1 else ''}"
        timing = f"{report.sim_seconds:.1f} s on the arm, {collisions}"
        if report.outcome == "success":
            self.teaching = None
            via = "" if report.behaviour in (None, "main") else f", through {report.behaviour}"
            ran = [s for s in report.executed if s != "Idler"]
            if not ran:
                turn.replies.append(f"Done: the task was already done{via}, so only the reset ran ({timing}).")
            else:
                steps = f"{len(ran)} step{'s' if len(ran) != 1 else ''} ran"
                turn.replies.append(f"Done: the task succeeded{via} ({steps}, {timing}).")
        elif report.outcome == "stopped":
            turn.replies.append("Stopped. The arm is holding still.")
        else:
            self.teaching = report
            self._failed_step = self._step_to_teach_before(report)
            where = f"{report.failed_node.capitalize()} failed. " if report.failed_node else ""
            turn.replies.append(f"{where}{report.reason} How should I handle this?")
        self._show(turn, statuses=report.statuses, run=True)

    def _step_to_teach_before(self, report: RunReport) -> str | None:
        """The id of the step (in a list of steps) that holds the leaf that failed."""
        names = addresses(self.tree)
        leaf = next((i for i, a in names.items() if a == report.failed_node), None)
        if leaf is None:
            return None
        steps = {entry.node.id for beh in behaviours(self.tree) for entry in all_steps(beh)}
        path = find_path(self.tree.root, leaf) or []
        inside = [n.id for n in path if n.id in steps]
        return inside[-1] if inside else None

    # -- showing -----------------------------------------------------------------------------

    def _show(self, turn: Turn, statuses: dict[str, str] | None = None, say: bool = False, run: bool = False) -> None:
        turn.tree_text = text_tree(self.tree, self.registry, statuses)
        if self.pictures:
            self._picture_count += 1
            kind = "run" if run else "tree"
            picture = render(self.tree, self.session_dir / "pictures" / f"{self._picture_count:03d}-{kind}.png",
                             self.registry, statuses)
            turn.picture = str(picture.image or picture.dot)
            if picture.note:
                turn.replies.append(picture.note)
        if say:
            steps = len(steps_node(behaviours(self.tree)[0]).children) if behaviours(self.tree) else 0
            turn.replies.append(f"This is '{self.saved_as or self.tree.name}': {steps} step{'s' if steps != 1 else ''}, "
                                f"{self.tree.tbtn} nodes.")

    def summary(self) -> dict[str, Any]:
        outcome = self.run_reports[-1].outcome if self.run_reports else None
        successes = [i for i, r in enumerate(self.run_reports, 1) if r.outcome == "success"]
        return {"ac": self.ac, "turns": self.turns, "tbtn": self.tree.tbtn, "runs": len(self.run_reports),
                "rc": successes[0] if successes else None, "outcome": outcome}

