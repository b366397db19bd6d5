"""Teaching that holds (issue 17): the check from a fresh scene, "reset the scene", and the teaching history.

Most tests use a small world double whose skills read and change it (the
arm is free or not), so the check from the start runs in milliseconds; the
last ones use the simulated arm.
"""

from __future__ import annotations

import threading

from py_trees.common import Status

from btuf import Journal, TeachingHistory, TreeStore
from dialogue.manager import DialogueManager, State
from skills import load_registry

from ..btuf.scripted import Scripted
from ..conftest import phase1_tree

S, F, R = Status.SUCCESS, Status.FAILURE, Status.RUNNING


class ArmWorld:
    """A world with one fact: the arm is free of the table or not. Freeing it is the only lasting change."""

    def __init__(self) -> None:
        self.arm_free = False
        self.sim_seconds = 0.0
        self.collisions = 0
        self.resets = 0

    def step(self) -> None:
        self.sim_seconds += 0.05

    def reset(self) -> None:
        self.arm_free = False
        self.resets += 1


class ArmSkills:
    """The real manifest; free arm frees the arm, removing the obstacle needs a free arm, the rest succeed.

    `script` overrides a skill's statuses (a skill that keeps running, say); `worlds` are the worlds made.
    """

    def __init__(self, **script) -> None:
        self.script = script
        self.worlds: list[ArmWorld] = []
        self.log: list = []

    def registry(self):
        registry = load_registry(plugins=False)
        for spec in list(registry):
            registry.implement(spec.id, self._factory, replace=True)
        return registry

    def world(self) -> ArmWorld:
        self.worlds.append(ArmWorld())
        return self.worlds[-1]

    def _factory(self, node_id, spec, world):
        reason = ""
        if spec.id in self.script:
            entries = self.script[spec.id]
        elif spec.id == "FreeArmFromUnderneathTable":
            entries = [lambda w: (setattr(w, "arm_free", True), S)[1]]
        elif spec.id == "RemoveObstacleWithGripper":
            entries = [lambda w: S if w.arm_free else F]
            reason = "I could not remove the obstacle: the arm is still under the table: free the arm first."
        elif spec.id == "ReachObjectWithArm":
            entries = [lambda w: S if w.arm_free else F]
            reason = "I could not reach the object: the arm is still under the table."
        elif spec.id == "ObjectPlacedOnTable":
            entries = [F]
        else:
            entries = [S]
        return Scripted(spec.name, entries, self.log, world, reason)


def manager_for(tmp_path, skills: ArmSkills, start=None, **kwargs) -> DialogueManager:
    registry = skills.registry()
    return DialogueManager(registry, tmp_path / "session", store=TreeStore(tmp_path / "store"),
                           world_factory=skills.world, fresh_world_factory=skills.world, pictures=False,
                           start=start or phase1_tree(registry), **kwargs)


def without_free_arm(manager: DialogueManager) -> None:
    """Phase 1's tree without its first step: reaching fails while the arm is under the table."""
    manager.handle("remove step 1")


def test_a_fix_that_only_worked_because_the_world_changed_is_caught_before_done(tmp_path):
    skills = ArmSkills()
    manager = manager_for(tmp_path, skills)
    manager.handle("remove step 1")  # free arm
    assert manager.handle("run it").reply.startswith("Step 1 failed. I could not reach the object")
    manager.world.arm_free = True  # as if the caregiver had freed it by hand, or an earlier run had
    manager.handle("remove the obstacle first")  # a wrong fix: it needs the arm free
    turn = manager.handle("try again")
    report = turn.run_reports[0]
    assert report.outcome == "success" and report.fresh_outcome == "failure" and report.fresh_failed_node == "step 1"
    assert "Done" not in turn.reply
    assert turn.reply.startswith("It worked this time because the world had already changed (")
    assert turn.reply.endswith("From the start, step 1 fails. I could not remove the obstacle: the arm is still under "
                               "the table: free the arm first. How should I handle this?")
    assert manager.state is State.TEACHING and manager.teaching.failed_node == "step 1"
    turn = manager.handle("add free arm")  # the next fix goes before the step that fails from the start
    assert turn.replies[0] == "Added 'free arm' as step 1." and manager.state is State.EDITING
    turn = manager.handle("try again")
    assert turn.reply.startswith("Done: the task succeeded")
    assert turn.reply.endswith("Proven from the start: it also succeeds in a fresh scene.")
    assert turn.run_reports[0].fresh_outcome == "success"


def test_the_first_run_and_a_run_after_reset_are_their_own_check_from_the_start(tmp_path):
    skills = ArmSkills()
    manager = manager_for(tmp_path, skills)
    assert manager.handle("run it").run_reports[0].fresh_outcome is None
    manager.handle("reset the scene")
    assert manager.handle("run it").run_reports[0].fresh_outcome is None
    assert len(skills.worlds) == 1  # no check from the start was needed, so no second world was built


def test_a_tree_known_from_the_start_is_not_checked_again(tmp_path):
    skills = ArmSkills()
    manager = manager_for(tmp_path, skills)
    manager.handle("run it")  # from the start: it succeeds there
    before = len(skills.log)
    report = manager.handle("run it again").run_reports[0]
    assert report.fresh_outcome == "success"
    assert len(skills.worlds) == 1  # no second world: the outcome from the start was known
    assert len(skills.log) > before


def test_saving_a_tree_that_fails_from_the_start_asks_first(tmp_path):
    skills = ArmSkills()
    manager = manager_for(tmp_path, skills)
    manager.handle("run it")
    manager.handle("remove step 1")
    manager.handle("run it")  # succeeds: the arm is already free; from the start, reaching fails
    turn = manager.handle("save as pick")
    assert turn.reply == "This tree does not work from the start: step 1 fails. Save it as 'pick' anyway?"
    assert manager.store.names() == []
    assert manager.handle("no").reply == "OK, I left it as it was." and manager.store.names() == []
    manager.handle("save as pick")
    assert manager.handle("yes").reply.startswith("Saved as 'pick'")


def test_stop_halts_the_visible_run_at_once_while_the_check_from_the_start_goes(tmp_path):
    skills = ArmSkills()
    manager = manager_for(tmp_path, skills)
    manager.handle("run it")
    manager.handle("add grasp object")  # a new tree: its outcome from the start is not known
    skills.script["LiftObjectFromTableWithArm"] = [R]  # keeps running, in both worlds
    asked = []

    def should_stop():
        asked.append(True)
        return len(asked) >= 3

    manager.should_stop = should_stop
    done = threading.Event()
    turn = []

    def run():
        turn.append(manager.handle("run it"))
        done.set()

    threading.Thread(target=run, daemon=True).start()
    assert done.wait(10)
    report = turn[0].run_reports[0]
    assert report.outcome == "stopped" and report.ticks == 3 and report.fresh_outcome is None
    assert turn[0].reply == "Stopped. The arm is holding still."
    manager.close()  # the check beside it was stopped too: closing does not wait for a run that never ends


def test_reset_the_scene_changes_the_world_and_not_the_tree(tmp_path):
    skills = ArmSkills()
    manager = manager_for(tmp_path, skills)
    manager.handle("run it")
    assert manager.world.arm_free
    tree, ac = manager.tree, manager.ac
    for phrase in ("reset the scene", "put the box back", "put everything back", "start over with the scene"):
        turn = manager.handle(phrase)
        assert turn.reply.startswith("The scene is back as the scenario starts") and turn.reply.endswith("The tree is unchanged.")
        assert not turn.changed and manager.tree == tree and manager.ac == ac
        assert not manager.world.arm_free
    assert manager.world.resets == 4


def test_reset_the_scene_without_a_robot_says_so(tmp_path):
    registry = load_registry(plugins=False)
    manager = DialogueManager(registry, tmp_path / "s", store=TreeStore(tmp_path / "store"), pictures=False)
    assert manager.handle("reset the scene").reply == "There is no scene to reset in this session."


def test_help_names_the_new_phrases(tmp_path):
    reply = manager_for(tmp_path, ArmSkills()).handle("help").reply
    assert "'reset the scene'" in reply and "'what did I change'" in reply


# -- the teaching history ---------------------------------------------------------------------


def journal(manager: DialogueManager) -> list[dict]:
    return Journal.open(manager.session_dir / "journal.jsonl", read_only=True).records


def test_each_commit_journals_the_words_and_the_canonical_phrase_and_each_run_is_journaled(tmp_path):
    skills = ArmSkills()
    manager = manager_for(tmp_path, skills)
    manager.handle("remove step 1")
    manager.handle("run it")
    manager.handle("add free arm at the start")
    commits = [r for r in journal(manager) if r["op"] == "commit"]
    assert [(c["phrase"], c["via"], c["canonical"], c["change"]) for c in commits] == [
        ("remove step 1", "typed", "remove step 1", "edit"),
        ("add free arm at the start", "typed", "add free arm at position 1", "edit")]
    runs = [r for r in journal(manager) if r["op"] == "run"]
    assert runs == [{"op": "run", "outcome": "failure", "failed_skill": "ReachObjectWithArm", "failed_node": "step 1",
                     "reason": "I could not reach the object: the arm is still under the table."}]


def test_a_confirmed_correction_journals_what_was_typed(tmp_path):
    manager = manager_for(tmp_path, ArmSkills())
    manager.handle("add reech objct")
    manager.handle("yes")
    commit = [r for r in journal(manager) if r["op"] == "commit"][-1]
    assert (commit["phrase"], commit["label"], commit["canonical"]) == ("add reech objct", "add reach object",
                                                                         "add reach object")


def test_a_spoken_change_journals_the_recognisers_words(tmp_path):
    from dialogue.speech.listening import Heard

    manager = manager_for(tmp_path, ArmSkills())
    manager.handle_heard(Heard("uh remove step one", "remove step 1", 0.9, "apply"))
    manager.handle_heard(Heard("add lift object", "add lift object", 0.6, "confirm"))
    manager.handle("yes")
    commits = [r for r in journal(manager) if r["op"] == "commit"]
    assert [(c["phrase"], c["heard"], c["via"]) for c in commits] == [
        ("remove step 1", "uh remove step one", "spoken"), ("add lift object", "add lift object", "spoken")]


def test_what_did_i_change_tells_the_last_three_changes_and_the_failures_they_followed(tmp_path):
    skills = ArmSkills()
    manager = manager_for(tmp_path, skills)
    assert manager.handle("what did i change").reply == "Nothing has been taught in this session yet."
    for phrase in ("add lift object", "remove step 7", "remove step 1"):
        manager.handle(phrase)
    manager.handle("run it")
    manager.handle("add free arm")
    manager.handle("run it")
    turn = manager.handle("what did you learn")
    assert not turn.changed
    assert turn.replies == [
        "The last 3 changes you taught:",
        "2. remove step 7; the next run failed at step 1: I could not reach the object: the arm is still under the table.",
        "3. remove step 1; the next run failed at step 1: I could not reach the object: the arm is still under the table.",
        "4. add free arm before reach object ('add free arm'), after a run that failed at step 1: I could not reach the object: the arm is still under "
        "the table; the next run succeeded from the start.",
    ]
    history = TeachingHistory.from_records(journal(manager), manager.registry)
    assert history.last(1)[0].fixed


# -- on the simulated arm --------------------------------------------------------------------


def test_reset_the_scene_puts_the_obstacle_and_the_arm_back(tmp_path, registry):
    from dialogue.session import SessionOptions, open_session
    from skills.world import TUCKED_POSE

    manager = open_session(SessionOptions(tmp_path / "s", scenario="obstacle", store=TreeStore(tmp_path / "store"),
                                          start=phase1_tree(registry), registry=registry))
    try:
        manager.handle("add remove obstacle after free arm")
        assert manager.handle("run it").run_reports[0].outcome == "success"
        world = manager.world
        start = world.layout.obstacle
        moved = world.position(world.obstacle)
        assert max(abs(a - b) for a, b in zip(moved, start)) > 0.02 and not world.arm_under_table()
        tree = manager.tree
        manager.handle("reset the scene")
        assert manager.tree == tree and manager.world is world
        assert max(abs(a - b) for a, b in zip(world.position(world.obstacle), start)) < 1e-3
        assert max(abs(a - b) for a, b in zip(world.joint_angles(), TUCKED_POSE)) < 1e-3
        assert world.arm_under_table() and world.sim_seconds == 0.0
    finally:
        manager.close()


def test_the_history_of_phases_1_and_2_lists_the_fix_against_the_failure(tmp_path, registry):
    from tests.transcripts.test_transcripts import HERE, replay_file

    phase1, _ = replay_file(HERE / "phase1.txt", tmp_path / "1", registry)
    phase2, _ = replay_file(HERE / "phase2.txt", tmp_path / "2", registry)
    first = TeachingHistory.from_records(journal(phase1), registry)
    assert [c.kind for c in first.changes] == ["edit", "edit"] and first.runs_recorded
    assert all(c.followed is None for c in first.changes)  # taught before any run
    assert first.changes[-1].next_run.outcome == "success"
    second = TeachingHistory.from_records(journal(phase2), registry)
    [fix] = second.edits
    assert fix.said == "check if obstacle removed, otherwise remove obstacle"
    # placed where the failure was, so the canonical phrase says where
    assert fix.canonical == "check if obstacle removed, otherwise remove obstacle before reach object"
    assert fix.diff.describe() == ["added step 2: remove obstacle (check: obstacle removed)"]
    assert (fix.followed.outcome, fix.followed.failed_node) == ("failure", "step 2")
    assert fix.followed.reason.startswith("I could not reach the object: an obstacle is in the way")
    assert fix.next_run.outcome == "success" and fix.next_run.fresh_outcome == "success" and fix.fixed
