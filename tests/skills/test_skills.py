"""Each skill alone on the simulated arm: what it does, what it refuses, what it reads."""

from __future__ import annotations

import math

import pytest
from py_trees.common import Status

from skills.facts import fact
from skills.world import IDLE_POSITION

from .conftest import run_skill

S, F = Status.SUCCESS, Status.FAILURE


def holds(world, statement):
    return fact(world, statement).holds


def do(registry, world, *skill_ids):
    for skill_id in skill_ids:
        status, message = run_skill(registry, world, skill_id)
        assert status is S, f"{skill_id}: {message}"


def test_conditions_read_the_starting_world(registry, base, obstacle):
    assert holds(base, "ArmBlockedByTable") and holds(obstacle, "ArmBlockedByTable")
    assert holds(base, "ObstacleRemoved") and not holds(obstacle, "ObstacleRemoved")
    for world in (base, obstacle):
        for condition in ("ObjectReachedWithArm", "ObjectGraspedWithGripper", "ObjectInspectedWhileLiftedFromTable",
                          "ObjectPlacedOnTable"):
            assert not holds(world, condition), condition
    assert "the box at x" in fact(obstacle, "ObstacleRemoved").why_not


def test_condition_behaviours_explain_a_false_condition(registry, base):
    assert run_skill(registry, base, "ArmBlockedByTable")[0] is S
    status, message = run_skill(registry, base, "ObjectGraspedWithGripper")
    assert status is F and message == "The object is not held in the gripper."


def test_free_arm_gets_out_from_under_the_table_without_touching_it(registry, base):
    do(registry, base, "FreeArmFromUnderneathTable")
    assert not holds(base, "ArmBlockedByTable")
    assert math.dist(base.gripper_position(), IDLE_POSITION) < 0.03
    assert base.collisions == 0
    before = base.sim_seconds
    do(registry, base, "FreeArmFromUnderneathTable")  # already free: nothing to do
    assert base.sim_seconds - before < 0.1


def test_reach_before_free_arm_is_refused_and_nothing_moves(registry, base):
    start = base.joint_angles()
    status, message = run_skill(registry, base, "ReachObjectWithArm")
    for _ in range(30):
        base.step()
    assert status is F
    assert message == "I could not reach the object: the arm is still under the table: free the arm first."
    assert max(abs(a - b) for a, b in zip(start, base.joint_angles())) < 0.01
    assert base.collisions == 0


def test_grasp_before_reach_is_refused(registry, base):
    do(registry, base, "FreeArmFromUnderneathTable")
    status, message = run_skill(registry, base, "GraspObjectWithGripper")
    assert status is F and message.startswith("I could not grasp the object: the gripper is not at the object")
    assert message.endswith(": reach the object first.")


def test_pick_inspect_place_skill_by_skill(registry, base):
    home = base.position(base.cube)
    do(registry, base, "FreeArmFromUnderneathTable", "ReachObjectWithArm")
    assert holds(base, "ObjectReachedWithArm")
    do(registry, base, "GraspObjectWithGripper")
    assert holds(base, "ObjectGraspedWithGripper")
    do(registry, base, "LiftObjectFromTableWithArm")
    assert base.object_lifted() and holds(base, "ObjectGraspedWithGripper")
    assert not holds(base, "ObjectInspectedWhileLiftedFromTable")
    do(registry, base, "InspectObjectWhileLiftedFromTable")
    assert holds(base, "ObjectInspectedWhileLiftedFromTable")
    assert not holds(base, "ObjectPlacedOnTable")  # still in the hand
    do(registry, base, "PlaceObjectOnTable")
    assert holds(base, "ObjectPlacedOnTable") and not holds(base, "ObjectGraspedWithGripper")
    assert math.dist(base.position(base.cube)[:2], home[:2]) < 0.015  # back where it came from
    do(registry, base, "Idler")
    assert math.dist(base.gripper_position(), IDLE_POSITION) < 0.03
    assert base.collisions == 0


def test_inspecting_on_the_table_does_not_count(registry, base):
    do(registry, base, "FreeArmFromUnderneathTable", "ReachObjectWithArm", "GraspObjectWithGripper")
    status, message = run_skill(registry, base, "InspectObjectWhileLiftedFromTable")
    assert status is F and "lift the object first" in message
    assert not holds(base, "ObjectInspectedWhileLiftedFromTable")


def test_place_further_away_moves_the_object_away_from_the_arm(registry, base):
    home = base.position(base.cube)
    do(registry, base, "FreeArmFromUnderneathTable", "ReachObjectWithArm", "GraspObjectWithGripper",
       "LiftObjectFromTableWithArm", "PlaceObjectFurtherAwayOnTable")
    arm = base.arm_base[:2]
    moved = math.dist(base.position(base.cube)[:2], arm) - math.dist(home[:2], arm)
    assert 0.04 < moved < 0.08
    assert base.resting_on_table(base.cube) and base.collisions == 0


def test_reach_names_the_obstacle_and_does_not_touch_it(registry, obstacle):
    where = obstacle.position(obstacle.obstacle)
    do(registry, obstacle, "FreeArmFromUnderneathTable")
    status, message = run_skill(registry, obstacle, "ReachObjectWithArm")
    assert status is F and "an obstacle is in the way of the object" in message and "remove the obstacle first" in message
    assert obstacle.collisions == 0 and obstacle.position(obstacle.obstacle)[:2] == pytest.approx(where[:2], abs=1e-3)


def test_remove_obstacle_pushes_it_off_the_path(registry, obstacle):
    where = obstacle.position(obstacle.obstacle)
    do(registry, obstacle, "FreeArmFromUnderneathTable", "RemoveObstacleWithGripper")
    assert holds(obstacle, "ObstacleRemoved")
    assert math.dist(obstacle.position(obstacle.obstacle)[:2], where[:2]) > 0.1
    assert obstacle.collisions == 0  # touching the obstacle on purpose is not a collision
    do(registry, obstacle, "ReachObjectWithArm")
    assert holds(obstacle, "ObjectReachedWithArm") and obstacle.collisions == 0


def test_remove_obstacle_refuses_under_the_table(registry, obstacle):
    status, message = run_skill(registry, obstacle, "RemoveObstacleWithGripper")
    assert status is F and message.endswith("the arm is still under the table: free the arm first.")


def test_idler_leaves_a_tucked_arm_where_it_rests(registry, base):
    start = base.gripper_position()
    do(registry, base, "Idler")
    assert math.dist(start, base.gripper_position()) < 0.01 and base.collisions == 0


def test_lifecycle_nothing_happens_before_setup(registry):
    behaviour = registry.create("ReachObjectWithArm", "n1")  # building touches no world
    assert behaviour.world is None
    with pytest.raises(TypeError, match="needs the simulated world"):
        behaviour.setup()


def test_terminate_freezes_the_arm(registry, base):
    behaviour = registry.create("FreeArmFromUnderneathTable", "n1")
    behaviour.setup(world=base)
    for _ in range(30):
        behaviour.tick_once()
        base.step()
    assert behaviour.status is Status.RUNNING
    behaviour.stop(Status.INVALID)
    frozen = base.gripper_position()
    for _ in range(30):
        base.step()
    assert math.dist(frozen, base.gripper_position()) < 0.01


def test_a_skill_times_out_with_a_reason(registry, base, monkeypatch):
    from skills.behaviours import ArmAction, FreeArmFromUnderneathTable

    def forever(self):
        while True:
            yield

    monkeypatch.setattr(FreeArmFromUnderneathTable, "script", forever)
    monkeypatch.setattr(ArmAction, "timeout", 1.0)
    status, message = run_skill(registry, base, "FreeArmFromUnderneathTable")
    assert status is F and message == "I could not free the arm: it did not finish within 1 seconds."
