"""The thesis's trees on the simulated arm: phases 1 and 2, the subtasks, faults, seeds."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from btuf import AddAction, AddCondition, Index, Remove, Runner, Step, apply, files
from skills.world import SimWorld

from ..conftest import PHASE1

TREES = Path(__file__).resolve().parents[2] / "trees"


def tree(name, registry):
    return files.load(TREES / f"{name}.yaml", registry)


def run(tree, registry, world, **kwargs):
    return Runner(tree, registry, context=world, world=world, **kwargs).run()


def test_phase1_succeeds_in_base_without_collisions(registry):
    with SimWorld("base", seed=0) as world:
        report = run(tree("pick_inspect_place", registry), registry, world)
    assert report.outcome == "success", report.reason
    assert report.executed == [*PHASE1, "Idler"] and report.collisions == 0
    assert report.sim_seconds > 5 and report.ticks > 100


def test_phase1_fails_at_the_reach_in_obstacle_naming_it(registry):
    with SimWorld("obstacle", seed=0) as world:
        report = run(tree("pick_inspect_place", registry), registry, world)
    assert report.outcome == "failure"
    assert (report.failed_skill, report.failed_node) == ("ReachObjectWithArm", "step 2")
    assert "an obstacle is in the way of the object" in report.reason and report.collisions == 0
    assert report.executed == ["FreeArmFromUnderneathTable", "ReachObjectWithArm", "Idler"]


@pytest.mark.parametrize("scenario", ["base", "obstacle"])
def test_phase2_succeeds_in_both_scenarios(registry, scenario):
    with SimWorld(scenario, seed=0) as world:
        report = run(tree("pick_inspect_place_obstacle", registry), registry, world)
    assert report.outcome == "success", report.reason
    assert report.collisions == 0
    assert ("RemoveObstacleWithGripper" in report.executed) == (scenario == "obstacle")


@pytest.mark.parametrize("seed", range(20))
def test_phase2_succeeds_over_seeds(registry, seed):
    with SimWorld("obstacle", seed=seed) as world:
        report = run(tree("pick_inspect_place_obstacle", registry), registry, world)
    assert report.outcome == "success" and report.collisions == 0, (report.reason, world.collision_log)


def test_reach_before_free_arm_is_refused_in_a_tree(registry, phase1):
    swapped = apply(phase1, __import__("btuf").Move(Step(2), Index(1)), registry).tree
    with SimWorld("base", seed=0) as world:
        report = run(swapped, registry, world)
    assert report.outcome == "failure" and report.failed_node == "step 1"
    assert report.reason.endswith("the arm is still under the table: free the arm first.")
    assert report.collisions == 0


def test_subtask1_misses_the_grasp_and_one_insert_fixes_it(registry):
    broken = tree("subtask1", registry)
    with SimWorld("base", seed=0) as world:
        report = run(broken, registry, world)
    assert report.failed_skill == "LiftObjectFromTableWithArm"
    assert report.reason.endswith("grasp the object first.")
    fixed = apply(broken, AddAction("GraspObjectWithGripper", at=Index(3)), registry).tree
    with SimWorld("base", seed=0) as world:
        assert run(fixed, registry, world).outcome == "success"


def test_subtask2_has_a_superfluous_chain_and_removing_it_fixes_it(registry):
    broken = tree("subtask2", registry)
    with SimWorld("obstacle", seed=0) as world:
        report = run(broken, registry, world)
    assert report.failed_skill == "RemoveObstacleWithGripper" and report.failed_node == "step 1.1"
    assert "free the arm first" in report.reason
    fixed = apply(broken, Remove(Step(1)), registry).tree
    with SimWorld("obstacle", seed=0) as world:
        assert run(fixed, registry, world).outcome == "success"


def test_subtask3_repeats_everything_until_the_goal_condition_is_added(registry):
    broken = tree("subtask3", registry)
    with SimWorld("base", seed=0) as world:
        first, second = run(broken, registry, world), run(broken, registry, world)
    assert first.outcome == second.outcome == "success"
    assert "ReachObjectWithArm" in second.executed and "PlaceObjectOnTable" in second.executed  # all again
    fixed = apply(broken, AddCondition("ObjectPlacedOnTable"), registry).tree
    with SimWorld("base", seed=0) as world:
        first, second = run(fixed, registry, world), run(fixed, registry, world)
    assert first.outcome == second.outcome == "success"
    assert second.executed == ["Idler"]  # the goal holds: nothing repeats


# -- faults ------------------------------------------------------------------------------


def running(runner, skill_id):
    return any(runner.model[i].skill == skill_id and s == "running" for i, s in runner.statuses.items())


def test_object_dropped_mid_lift_is_a_failure_report(registry):
    with SimWorld("base", seed=0) as world:
        def drop(runner):
            if running(runner, "LiftObjectFromTableWithArm") and world.holding():
                world.drop_object()

        report = run(tree("pick_inspect_place", registry), registry, world, on_tick=drop)
    assert report.outcome == "failure" and report.failed_skill == "LiftObjectFromTableWithArm"
    assert report.reason == "I could not lift the object: the object slipped out of the gripper."


def test_obstacle_placed_mid_reach_stops_the_reach_before_it_hits(registry):
    with SimWorld("base", seed=0) as world:
        placed, reaching = [], []

        def place(runner):
            reaching.append(running(runner, "ReachObjectWithArm"))
            if sum(reaching) == 5 and not placed:  # a few ticks into the motion
                x, y, _z = world.position(world.cube)
                placed.append(world.add_obstacle((x - 0.11, y * 0.8, 0.686)))

        report = run(tree("pick_inspect_place_obstacle", registry), registry, world, on_tick=place)
    assert placed and report.outcome == "failure" and report.failed_skill == "ReachObjectWithArm"
    assert "an obstacle appeared in the way" in report.reason and report.collisions == 0


def test_a_skill_that_raises_fails_the_run_not_the_program(registry, monkeypatch):
    from skills.behaviours import GraspObjectWithGripper

    def broken(self):
        raise RuntimeError("gripper firmware fault")
        yield

    monkeypatch.setattr(GraspObjectWithGripper, "script", broken)
    with SimWorld("base", seed=0) as world:
        report = run(tree("pick_inspect_place", registry), registry, world)
    assert report.outcome == "failure" and report.failed_skill == "GraspObjectWithGripper"
    assert "gripper firmware fault" in report.reason


def test_stop_freezes_the_arm_within_a_tick(registry):
    with SimWorld("base", seed=0) as world:
        def stop_mid_free(runner):
            if runner.ticks == 40:
                runner.stop()

        report = run(tree("pick_inspect_place", registry), registry, world, on_tick=stop_mid_free)
        assert report.outcome == "stopped" and report.ticks == 40
        frozen = world.gripper_position()
        for _ in range(30):
            world.step()
        assert math.dist(frozen, world.gripper_position()) < 0.01


def test_the_world_persists_between_runs_and_resets_on_request(registry):
    phase1 = tree("pick_inspect_place", registry)
    with SimWorld("base", seed=0) as world:
        assert run(phase1, registry, world).outcome == "success"
        assert run(phase1, registry, world).executed == ["Idler"]  # the second run sees the first's world
        world.reset()
        assert run(phase1, registry, world).executed == [*PHASE1, "Idler"]


def test_a_run_is_deterministic_for_a_scenario_and_seed(registry):
    phase2 = tree("pick_inspect_place_obstacle", registry)
    outcomes = []
    for _ in range(2):
        with SimWorld("obstacle", seed=7) as world:
            report = run(phase2, registry, world)
            outcomes.append((report.ticks, report.executed, world.position(world.cube), world.position(world.obstacle)))
    assert outcomes[0] == outcomes[1]
