"""What the conditions of the skill library mean, read from the simulated world.

Each condition id maps to a predicate that looks at the world and returns a
`Fact`: whether it holds and, if not, why not in plain words. The condition
behaviours, the actions' safety checks ("needs") and their own results
("achieves") all ask here, so "the arm is blocked by the table" means one
thing everywhere.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from .world import GRIPPER_DOWN, IDLE_POSITION, SimWorld

__all__ = ["Fact", "PREDICATES", "fact", "reach_waypoints", "straight_points", "PREGRASP_HEIGHT"]

PREGRASP_HEIGHT = 0.07  # above the object's centre, before going down around it
GRASP_HEIGHT = 0.003
REACHED_WITHIN = 0.02  # metres between the grasp point and the object's centre


@dataclass(frozen=True, slots=True)
class Fact:
    holds: bool
    why_not: str = ""  # when it does not hold, in words: "the arm is still under the table"


def straight_points(a, b, every: float = 0.02) -> list[tuple[float, float, float]]:
    steps = max(1, math.ceil(math.dist(a, b) / every))
    return [tuple(p + (q - p) * i / steps for p, q in zip(a, b)) for i in range(steps + 1)]  # type: ignore[misc]


def reach_waypoints(world: SimWorld, start=None):
    """The reach's path from `start` (default: the idle pose): above the object, then down around it."""
    from .motion import Waypoint

    x, y, z = world.position(world.cube)
    start = start or IDLE_POSITION
    above = (x, y, z + PREGRASP_HEIGHT)
    at = (x, y, z + GRASP_HEIGHT)
    points = straight_points(start, above) + straight_points(above, at)
    return [Waypoint(above, GRIPPER_DOWN), Waypoint(at, GRIPPER_DOWN)], points


def obstacle_removed(world: SimWorld) -> Fact:
    _waypoints, points = reach_waypoints(world)
    body = world.blocker(points)
    if body is None:
        # Out of the way, and left there: not still sliding, and the hand that pushed it gone.
        if any(world.moving(o) or world.near_arm(o) for o in world.obstacles):
            return Fact(False, "the obstacle is still being moved")
        return Fact(True)
    x, y, _z = world.position(body)
    return Fact(False, f"an obstacle is in the way of the object (the box at x {x:+.2f} m, y {y:+.2f} m)")


def object_reached(world: SimWorld) -> Fact:
    distance = math.dist(world.gripper_position(), world.position(world.cube))
    if distance < REACHED_WITHIN:
        return Fact(True)
    return Fact(False, f"the gripper is not at the object ({distance * 100:.0f} cm away)")


def object_grasped(world: SimWorld) -> Fact:
    if world.holding():
        return Fact(True)
    return Fact(False, "the object is not held in the gripper")


def object_inspected(world: SimWorld) -> Fact:
    if world.inspected:
        return Fact(True)
    return Fact(False, "the object has not been inspected while lifted")


def object_placed(world: SimWorld) -> Fact:
    if world.holding():
        return Fact(False, "the object is still in the gripper")
    if not world.resting_on_table(world.cube):
        return Fact(False, "the object is not resting on the table")
    if not world.inspected:
        return Fact(False, "the object has not been inspected yet")
    return Fact(True)


def arm_blocked_by_table(world: SimWorld) -> Fact:
    if world.arm_under_table():
        return Fact(True)
    return Fact(False, "the arm is not under the table")


def object_on_table(world: SimWorld) -> Fact:
    """Used by the place skills: resting and released, inspected or not."""
    if world.holding():
        return Fact(False, "the object is still in the gripper")
    if not world.resting_on_table(world.cube):
        return Fact(False, "the object is not resting on the table")
    return Fact(True)


PREDICATES: dict[str, Callable[[SimWorld], Fact]] = {
    "ObstacleRemoved": obstacle_removed,
    "ObjectReachedWithArm": object_reached,
    "ObjectGraspedWithGripper": object_grasped,
    "ObjectInspectedWhileLiftedFromTable": object_inspected,
    "ObjectPlacedOnTable": object_placed,
    "ArmBlockedByTable": arm_blocked_by_table,
}

_NEGATED = {"ArmBlockedByTable": "the arm is still under the table"}


def fact(world: SimWorld, statement: str) -> Fact:
    """Evaluate a manifest statement: a condition id, or "not <id>"."""
    negated = statement.startswith("not ")
    condition = statement.removeprefix("not ")
    predicate = PREDICATES.get(condition)
    if predicate is None:
        raise KeyError(f"no predicate for the condition {condition!r}")
    result = predicate(world)
    if not negated:
        return result
    if result.holds:
        return Fact(False, _NEGATED.get(condition, f"'{condition}' is true"))
    return Fact(True)

