"""Arm motions that advance one tick at a time, so no skill ever blocks a tick.

A `CartesianMotion` moves the grasp point along straight lines through
waypoints at a steady speed. Every tick it moves the target a little further
along the line, solves inverse kinematics for it *seeded from the current
joints* (so the arm never jumps to another IK branch) and commands the joints
there. Interpolating joint angles between far-apart IK solutions instead
swings the hand through the table, which is what the tucked start punishes.

A `JointMotion` turns joints directly, for small wrist motions where a
straight line of the grasp point is not the point (inspecting the object).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import pybullet

from .world import TICK_SECONDS, SimWorld

Vector = tuple[float, float, float]
Quaternion = tuple[float, float, float, float]

SETTLE_TICKS = 20  # ticks allowed at the end of a path for the arm to catch up
TOLERANCE = 0.012  # metres from the final waypoint that count as arrived


@dataclass(frozen=True, slots=True)
class Waypoint:
    position: Vector
    orientation: Quaternion


def _lerp(a: Sequence[float], b: Sequence[float], t: float) -> Vector:
    return tuple(x + (y - x) * t for x, y in zip(a, b))  # type: ignore[return-value]


class CartesianMotion:
    """Straight lines of the grasp point through `waypoints`, at `speed` m/s."""

    def __init__(self, world: SimWorld, waypoints: Sequence[Waypoint], speed: float = 0.3) -> None:
        self.world = world
        start = Waypoint(world.gripper_position(), world.gripper_orientation())
        self.legs = list(zip([start, *waypoints[:-1]], waypoints))
        self.speed = speed
        self._leg = 0
        self._t = 0.0
        self._settle = 0

    @staticmethod
    def _leg_ticks(a: Waypoint, b: Waypoint, speed: float) -> int:
        # Pure turns still take time: count 0.5 rad of rotation like 0.1 m of travel.
        angle = pybullet.getAxisAngleFromQuaternion(pybullet.getDifferenceQuaternion(a.orientation, b.orientation))[1]
        distance = math.dist(a.position, b.position) + 0.2 * abs(angle)
        return max(1, math.ceil(distance / (speed * TICK_SECONDS)))

    @property
    def remaining_points(self) -> list[Vector]:
        """Points still ahead on the path, every 2 cm (for checking it stays clear)."""
        points: list[Vector] = [self.world.gripper_position()]
        for index in range(self._leg, len(self.legs)):
            a, b = self.legs[index]
            steps = max(1, math.ceil(math.dist(a.position, b.position) / 0.02))
            start = math.floor(self._t * steps) if index == self._leg else 0
            points.extend(_lerp(a.position, b.position, i / steps) for i in range(start, steps + 1))
        return points

    def advance(self) -> bool:
        """Command the next bit of the path; True once the arm has arrived."""
        if self._leg < len(self.legs):
            a, b = self.legs[self._leg]
            self._t = min(1.0, self._t + 1.0 / self._leg_ticks(a, b, self.speed))
            position = _lerp(a.position, b.position, self._t)
            orientation = pybullet.getQuaternionSlerp(a.orientation, b.orientation, self._t)
            self.world.hold_arm(self.world.ik(position, orientation))
            if self._t >= 1.0:
                self._leg, self._t = self._leg + 1, 0.0
            return False
        final = self.legs[-1][1].position if self.legs else self.world.gripper_position()
        self._settle += 1
        if math.dist(self.world.gripper_position(), final) < TOLERANCE or self._settle > SETTLE_TICKS:
            return True
        self.world.hold_arm(self.world.ik(final, self.legs[-1][1].orientation))
        return False

    def off_target(self) -> float:
        """How far the grasp point ended from where it was sent (metres)."""
        final = self.legs[-1][1].position if self.legs else self.world.gripper_position()
        return math.dist(self.world.gripper_position(), final)


class JointMotion:
    """Interpolate the arm joints through `poses` (small motions only), `seconds` per pose."""

    def __init__(self, world: SimWorld, poses: Sequence[Sequence[float]], seconds: float = 0.8) -> None:
        self.world = world
        start = world.joint_angles()
        self.legs = list(zip([start, *poses[:-1]], poses))
        self.ticks_per_leg = max(1, round(seconds / TICK_SECONDS))
        self._tick = 0

    def advance(self) -> bool:
        total = len(self.legs) * self.ticks_per_leg
        if self._tick >= total:
            return True
        self._tick += 1
        leg, step = divmod(self._tick - 1, self.ticks_per_leg)
        a, b = self.legs[leg]
        self.world.hold_arm(_lerp(a, b, (step + 1) / self.ticks_per_leg))
        return False
