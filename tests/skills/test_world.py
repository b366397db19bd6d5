"""The PyBullet scene: layout by scenario and seed, the tucked start, collisions, reset."""

from __future__ import annotations

import pytest

from btuf import Runner
from skills.world import SCENARIOS, TABLE_NEAR_EDGE_X, TABLE_TOP_Z, TICK_SECONDS, SimWorld, layout_for

from ..btuf.scripted import R, S, ScriptedSkills

# Joint angles that put the gripper above the cube: fine from the free pose,
# but driven to straight from the tucked start they push the arm into the table.
REACH_POSE = (0.0, 0.11, 0.0, -1.69, 0.0, 1.8, 0.79)


@pytest.fixture
def world():
    with SimWorld("obstacle", seed=1) as w:
        yield w


def test_layout_depends_only_on_scenario_and_seed():
    assert layout_for("obstacle", 4) == layout_for("obstacle", 4)
    assert layout_for("obstacle", 4) != layout_for("obstacle", 5)
    assert layout_for("base", 4).obstacle is None
    with pytest.raises(ValueError, match="unknown scenario 'kitchen'"):
        layout_for("kitchen", 0)


@pytest.mark.parametrize("seed", range(20))
def test_obstacle_sits_on_the_path_to_the_cube(seed):
    layout = layout_for("obstacle", seed)
    (cx, cy, cz), (ox, oy, oz) = layout.cube, layout.obstacle
    assert TABLE_NEAR_EDGE_X < ox < cx  # between the table edge and the cube
    assert abs(oy - cy) < 0.05 and cz > TABLE_TOP_Z and oz > TABLE_TOP_Z


def test_arm_starts_tucked_under_the_table_and_holds_still(world):
    assert world.gripper_under_table()
    start = world.gripper_position()
    for _ in range(60):
        world.step()
    assert world.sim_seconds == pytest.approx(60 * TICK_SECONDS)
    assert max(abs(a - b) for a, b in zip(start, world.gripper_position())) < 0.01
    assert world.collisions == 0


def test_driving_the_tucked_arm_up_hits_the_table_and_is_counted(world):
    world.hold_arm(REACH_POSE)
    for _ in range(90):
        world.step()
    assert world.collisions >= 1
    assert any("table" in entry for entry in world.collision_log)


def test_intended_contact_is_not_counted(world):
    with world.intend_contact(world.table):
        world.hold_arm(REACH_POSE)
        for _ in range(90):
            world.step()
    assert world.collisions == 0


def test_world_persists_until_reset(world):
    world.hold_arm(REACH_POSE)
    for _ in range(30):
        world.step()
    start = (-0.08, 0.0, 0.337)  # where the tucked gripper sits
    assert max(abs(a - b) for a, b in zip(world.gripper_position(), start)) > 0.02  # the arm moved...
    world.reset()
    assert world.gripper_under_table() and world.collisions == 0 and world.sim_seconds == 0  # ...and is back
    assert world.position(world.cube) == pytest.approx(world.layout.cube, abs=1e-6)


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_the_runner_reports_simulated_time_and_collisions(scenario, registry):
    from ..conftest import phase1_tree

    skills = ScriptedSkills({"ObjectPlacedOnTable": [S], "Idler": [R, R, S]})
    scripted = skills.registry()
    with SimWorld(scenario, seed=0) as world:
        report = Runner(phase1_tree(scripted), scripted, context=world, world=world).run()
    assert report.outcome == "success" and report.ticks == 3
    assert report.sim_seconds == pytest.approx(3 * TICK_SECONDS) and report.collisions == 0
