"""Running trees: tick-by-tick statuses, memory, outcomes, stop and faults."""

from __future__ import annotations

import pytest
import yaml
from py_trees.common import Status

from btuf import AddAction, AddAlternative, AddCondition, RunError, Runner, SkillRegistry, apply_all, build, new_tree
from skills import manifest_path

from ..conftest import PHASE1, phase1_tree, phase2_tree
from .scripted import F, R, S, Scripted, ScriptedSkills


def small_tree(registry, goal=True):
    edits = [AddAction("FreeArmFromUnderneathTable"), AddAction("ReachObjectWithArm")]
    if goal:
        edits.insert(0, AddCondition("ObjectReachedWithArm"))
    return apply_all(new_tree("small"), edits, registry).tree


def statuses(built, tree):
    """Status of every model node, by the skill or role people would name it by."""
    out = {}
    for node in tree.nodes():
        key = node.skill if node.is_leaf and node.role is None else (node.role.value if node.role else node.id)
        if node.role and node.role.value == "reset":
            key = "final reset" if node in tree.root.children else "reset"
        out[key] = built.by_id[node.id].status
    return out


def test_tick_by_tick_statuses():
    skills = ScriptedSkills({"ObjectReachedWithArm": [F], "FreeArmFromUnderneathTable": [R, S], "ReachObjectWithArm": [S]})
    registry = skills.registry()
    tree = small_tree(registry)
    built = build(tree, registry)
    root = built.root

    root.tick_once()
    # goal check fails; free arm is RUNNING, so steps, goal, behaviour and root are RUNNING
    s = statuses(built, tree)
    assert s["ObjectReachedWithArm"] is F
    assert s["FreeArmFromUnderneathTable"] is R
    assert s["ReachObjectWithArm"] is Status.INVALID  # not ticked yet
    assert s["steps"] is R and s["goal"] is R and s["behaviour"] is R and s["root"] is R

    root.tick_once()
    # goal re-checked (reactive) and still false; free arm succeeds, reach succeeds at once,
    # steps and goal succeed, the reset idler runs and succeeds, so does the behaviour and the root
    s = statuses(built, tree)
    assert s["FreeArmFromUnderneathTable"] is S and s["ReachObjectWithArm"] is S
    assert s["steps"] is S and s["goal"] is S and s["reset"] is S
    assert s["behaviour"] is S and s["root"] is S
    assert s["final reset"] is Status.INVALID  # never needed
    # the goal condition was checked on both ticks; free arm was started once (memory)
    assert [e for e in skills.log if e[:2] == ("update", "object reached")] == [("update", "object reached", F)] * 2
    assert skills.ran().count("free arm") == 1


def test_completed_steps_do_not_rerun_while_later_steps_run():
    skills = ScriptedSkills({"ObjectReachedWithArm": [F], "ReachObjectWithArm": [R, R, R, S]})
    registry = skills.registry()
    report = Runner(small_tree(registry), registry).run()
    assert report.outcome == "success"
    # free arm ticked once; reach ticked four times
    updates = [e[1] for e in skills.log if e[0] == "update"]
    assert updates.count("free arm") == 1 and updates.count("reach object") == 4
    assert report.executed == ["FreeArmFromUnderneathTable", "ReachObjectWithArm", "Idler"]
    assert report.ticks == 4


def test_goal_that_becomes_true_preempts_the_work():
    skills = ScriptedSkills({"ObjectReachedWithArm": [F, F, S], "ReachObjectWithArm": [R]})
    registry = skills.registry()
    report = Runner(small_tree(registry), registry).run()
    # tick 1: free arm S, reach R; tick 2: reach R; tick 3: goal true -> reach halted, reset, success
    assert report.outcome == "success" and report.ticks == 3
    assert ("terminate", "reach object", Status.INVALID) in skills.log


def test_a_goal_that_holds_skips_every_step():
    skills = ScriptedSkills({"ObjectReachedWithArm": [S]})
    registry = skills.registry()
    report = Runner(small_tree(registry), registry).run()
    assert report.outcome == "success" and report.executed == ["Idler"]


def test_final_reset_does_not_hide_a_failure():
    skills = ScriptedSkills({"ObjectReachedWithArm": [F], "ReachObjectWithArm": [R, F]},
                            reasons={"ReachObjectWithArm": "I could not reach the object: an obstacle is in the way."})
    registry = skills.registry()
    tree = small_tree(registry)
    runner = Runner(tree, registry)
    report = runner.run()
    assert report.outcome == "failure"  # although the root succeeded through the final reset
    assert report.failed_skill == "ReachObjectWithArm"
    assert report.failed_node == "step 2"
    assert report.reason == "I could not reach the object: an obstacle is in the way."
    assert report.executed == ["FreeArmFromUnderneathTable", "ReachObjectWithArm", "Idler"]
    assert report.statuses[tree.root.id] == "success"


def test_failure_inside_a_chain_names_the_chain_step():
    skills = ScriptedSkills({"ObjectPlacedOnTable": [F], "ObstacleRemoved": [F], "RemoveObstacleWithGripper": [F]})
    registry = skills.registry()
    report = Runner(phase2_tree(registry), registry).run()
    assert (report.outcome, report.failed_skill, report.failed_node) == ("failure", "RemoveObstacleWithGripper", "step 2.1")
    assert report.reason == "'remove obstacle' did not succeed."


def test_a_chain_whose_check_holds_skips_its_actions():
    skills = ScriptedSkills({"ObjectPlacedOnTable": [F], "ObstacleRemoved": [S]})
    registry = skills.registry()
    report = Runner(phase2_tree(registry), registry).run()
    assert report.outcome == "success"
    assert report.executed == [*PHASE1, "Idler"]


def test_alternative_succeeds_when_the_behaviour_fails():
    skills = ScriptedSkills({"ObjectPlacedOnTable": [F], "ObstacleRemoved": [F], "ReachObjectWithArm": [F]})
    registry = skills.registry()
    main = phase1_tree(registry)
    alternative = apply_all(new_tree("just free"), [AddAction("FreeArmFromUnderneathTable")], registry).tree
    tree = apply_all(main, [AddAlternative("just free", alternative)], registry).tree
    report = Runner(tree, registry).run()
    assert report.outcome == "success" and report.behaviour == "alternative 1"
    assert report.attempts == [{"behaviour": "main", "failed_skill": "ReachObjectWithArm", "failed_node": "step 2",
                                "reason": "'reach object' did not succeed."}]


def test_stop_halts_at_once_and_terminates_the_running_skill():
    skills = ScriptedSkills({"ObjectReachedWithArm": [F], "FreeArmFromUnderneathTable": [R]})
    registry = skills.registry()

    def stop_after_three(runner):
        if runner.ticks == 3:
            runner.stop()

    report = Runner(small_tree(registry), registry, on_tick=stop_after_three).run()
    assert report.outcome == "stopped" and report.ticks == 3
    assert skills.log[-1][0] == "terminate" and skills.log[-1][1] == "free arm"


def test_tick_budget_and_timeout():
    skills = ScriptedSkills({"ObjectReachedWithArm": [F], "FreeArmFromUnderneathTable": [R]})
    registry = skills.registry()
    report = Runner(small_tree(registry), registry, tick_budget=50).run()
    assert report.outcome == "failure" and report.ticks == 50
    assert report.reason == "The task did not finish within 50 ticks."
    assert report.failed_skill == "FreeArmFromUnderneathTable"
    report = Runner(small_tree(registry), registry, timeout=0.05).run()
    assert report.outcome == "failure" and "within 0.05 seconds" in report.reason


def test_a_skill_that_raises_fails_the_run_not_the_program():
    skills = ScriptedSkills({"ObjectReachedWithArm": [F], "ReachObjectWithArm": [R, ValueError("gripper driver lost")]})
    registry = skills.registry()
    report = Runner(small_tree(registry), registry).run()
    assert report.outcome == "failure"
    assert report.failed_skill == "ReachObjectWithArm" and report.failed_node == "step 2"
    assert report.reason == "'reach object' stopped with an error: gripper driver lost"


def test_without_a_goal_a_rerun_repeats_the_pipeline_thesis_subtask_3():
    def place(world):
        world["placed"] = True
        return S

    def placed(world):
        return S if world.get("placed") else F

    skills = ScriptedSkills({"ObjectPlacedOnTable": [placed], "PlaceObjectOnTable": [place]})
    registry = skills.registry()
    without_goal = apply_all(new_tree(), [AddAction(s) for s in PHASE1], registry).tree
    with_goal = phase1_tree(registry)
    assert Runner(without_goal, registry).run().executed == [*PHASE1, "Idler"]
    assert Runner(without_goal, registry).run().executed == [*PHASE1, "Idler"]  # again, all of it
    skills.world.clear()
    assert Runner(with_goal, registry).run().executed == [*PHASE1, "Idler"]
    assert Runner(with_goal, registry).run().executed == ["Idler"]  # the goal holds: nothing repeats


def test_a_skill_without_implementation_is_a_clear_error(phase1):
    manifest_only = SkillRegistry.from_manifest(yaml.safe_load(manifest_path().read_text())["skills"])
    with pytest.raises(RunError, match="'object placed' \\(ObjectPlacedOnTable\\) has no implementation"):
        Runner(phase1, manifest_only).run()


def test_a_skill_that_raises_while_stopping_is_reported(monkeypatch):
    skills = ScriptedSkills({"ObjectReachedWithArm": [F], "FreeArmFromUnderneathTable": [R]})
    registry = skills.registry()

    def broken_terminate(self, new_status):
        if self.name == "free arm":
            raise RuntimeError("motor driver gone")

    def stop_at_once(runner):
        runner.stop()

    monkeypatch.setattr(Scripted, "terminate", broken_terminate)
    report = Runner(small_tree(registry), registry, on_tick=stop_at_once).run()
    assert report.outcome == "failure" and report.failed_skill == "FreeArmFromUnderneathTable"
    assert report.reason == "'free arm' could not stop cleanly: motor driver gone"
