"""The skills as py_trees behaviours on the PyBullet arm.

The py_trees lifecycle, strictly:

* ``__init__`` only stores names — no world, no motion;
* ``setup(world=...)`` receives the world (once per run);
* ``initialise`` checks the skill's *needs* against the world (thesis
  §3.3.13, but read from the world rather than flags) and starts the motion;
  a need that does not hold makes the skill refuse: FAILURE with a reason in
  words, and the arm does not move;
* ``update`` advances the motion by one tick and returns RUNNING until done —
  it never blocks — and watches that the world stays sane (the object still
  in the hand, the path still clear);
* ``terminate`` freezes the arm where it is when the skill is interrupted or
  fails, so ``stop`` halts the arm at once.

Each action's motion is written as a generator (`script`): every ``yield`` is
one tick, so a skill reads top to bottom like the motion it makes, and raising
`SkillFailed` ends it with a reason.
"""

from __future__ import annotations

import math
from typing import Callable, Iterator

import py_trees
import pybullet
from py_trees.common import Status

from btuf.registry import SkillSpec

from .facts import PREDICATES, Fact, fact, object_on_table, reach_waypoints, straight_points
from .motion import CartesianMotion, JointMotion, Waypoint
from .world import (
    CUBE_HALF, FINGER_OPEN, FREEING_PATH, GRIPPER_DOWN, IDLE_POSITION, TABLE_TOP_Z, TICK_SECONDS, SimWorld,
)

CARRY_HEIGHT = TABLE_TOP_Z + CUBE_HALF + 0.09  # the object's centre while lifted
SAFE_HEIGHT = 0.85  # the grasp point's height for moving over things on the table


class SkillFailed(Exception):
    """Raised inside a skill's script: the skill fails with this reason."""


class WorldSkill(py_trees.behaviour.Behaviour):
    """What every skill on the simulated arm shares: the world, and a reason when failing."""

    def __init__(self, name: str, spec: SkillSpec) -> None:
        super().__init__(name)
        self.spec = spec
        self.world: SimWorld | None = None

    def setup(self, **kwargs) -> None:
        world = kwargs.get("world")
        if not isinstance(world, SimWorld):
            raise TypeError(f"the skill '{self.spec.name}' needs the simulated world to run in")
        self.world = world


class WorldCondition(WorldSkill):
    """A condition: SUCCESS when its predicate holds in the world now."""

    def __init__(self, name: str, spec: SkillSpec, predicate: Callable[[SimWorld], Fact]) -> None:
        super().__init__(name, spec)
        self.predicate = predicate

    def update(self) -> Status:
        result = self.predicate(self.world)
        self.feedback_message = "" if result.holds else f"{result.why_not[:1].upper()}{result.why_not[1:]}."
        return Status.SUCCESS if result.holds else Status.FAILURE


class ArmAction(WorldSkill):
    """An action that moves the arm, one tick at a time."""

    timeout = 20.0  # simulated seconds; a skill that takes longer fails

    def __init__(self, name: str, spec: SkillSpec, remedies: dict[str, str]) -> None:
        super().__init__(name, spec)
        self.remedies = remedies  # need -> what to do first: "free the arm first"
        self._script: Iterator[None] | None = None
        self._refusal: str | None = None

    # -- the lifecycle ---------------------------------------------------------------

    def initialise(self) -> None:
        self._refusal = self._unmet_need()
        self._started = self.world.sim_seconds
        self._script = None if self._refusal else self.script()
        self.feedback_message = ""

    def update(self) -> Status:
        if self._refusal is not None:
            return self._fail(self._refusal)
        if self.world.sim_seconds - self._started > self.timeout:
            return self._fail(f"it did not finish within {self.timeout:g} seconds")
        try:
            next(self._script)
        except StopIteration:
            return self._finish()
        except SkillFailed as failure:
            return self._fail(str(failure))
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if new_status in (Status.INVALID, Status.FAILURE) and self.world is not None and self._script is not None:
            self.world.hold_arm()  # interrupted or failed: freeze where we are
        self._script = None

    # -- helpers for scripts ------------------------------------------------------

    def script(self) -> Iterator[None]:
        raise NotImplementedError

    def verify(self) -> Fact:
        """After the script: did the skill achieve what it promises?"""
        for statement in self.spec.achieves:
            result = fact(self.world, statement)
            if not result.holds:
                return result
        return Fact(True)

    def follow(self, motion, watch: Callable[[], str | None] | None = None) -> Iterator[None]:
        """Run a motion to its end, checking `watch` every tick."""
        while not motion.advance():
            if watch is not None and (problem := watch()):
                raise SkillFailed(problem)
            yield
        if isinstance(motion, CartesianMotion) and motion.off_target() > 0.03:
            raise SkillFailed(f"the arm could not get there ({motion.off_target() * 100:.0f} cm short)")

    def pause(self, seconds: float) -> Iterator[None]:
        for _ in range(max(1, round(seconds / TICK_SECONDS))):
            yield

    def keep_holding(self) -> str | None:
        return None if self.world.holding() else "the object slipped out of the gripper"

    def _unmet_need(self) -> str | None:
        for statement in self.spec.needs:
            result = fact(self.world, statement)
            if not result.holds:
                remedy = self.remedies.get(statement)
                return f"{result.why_not}: {remedy}" if remedy else result.why_not
        return None

    def _fail(self, reason: str) -> Status:
        said = self.spec.spoken[1] if len(self.spec.spoken) > 1 else self.spec.name  # "reach the object"
        self.feedback_message = f"I could not {said}: {reason}."
        return Status.FAILURE

    def _finish(self) -> Status:
        result = self.verify()
        if not result.holds:
            return self._fail(f"when I finished, {result.why_not}")
        return Status.SUCCESS


# -- the actions ----------------------------------------------------------------------


class FreeArmFromUnderneathTable(ArmAction):
    def script(self):
        if not self.world.arm_under_table():
            return  # already free: nothing to do
        # A planned joint-space path (see world.FREEING_PATH): straight lines of the
        # hand cannot get the elbow out from under the table top.
        yield from self.follow(JointMotion(self.world, FREEING_PATH, seconds=1.5))
        yield from self.follow(CartesianMotion(self.world, [Waypoint(IDLE_POSITION, GRIPPER_DOWN)]))  # settle exactly


class ReachObjectWithArm(ArmAction):
    def script(self):
        world = self.world
        world.move_fingers(FINGER_OPEN)
        gx, gy, gz = world.gripper_position()
        if gz < IDLE_POSITION[2] - 0.05:
            # Low down (after a push, say): rise straight up first. Moving up and away
            # from the table top cannot run into what stands on it, so this leg is not checked.
            yield from self.follow(CartesianMotion(world, [Waypoint((gx, gy, SAFE_HEIGHT), GRIPPER_DOWN)]))
        # The object is always approached from the idle pose, along the path that
        # "obstacle removed" checks; from elsewhere, go there first, over the table.
        waypoints, _points = reach_waypoints(world)
        if math.dist(world.gripper_position(), IDLE_POSITION) > 0.05:
            waypoints.insert(0, Waypoint(IDLE_POSITION, GRIPPER_DOWN))
        motion = CartesianMotion(world, waypoints)
        if world.blocker(motion.remaining_points) is not None:
            raise SkillFailed("an obstacle is in the way of the object")

        def path_clear() -> str | None:  # an obstacle placed mid-run stops the reach before it hits
            return "an obstacle appeared in the way" if world.blocker(motion.remaining_points[1:]) is not None else None

        yield from self.follow(motion, watch=path_clear)


class GraspObjectWithGripper(ArmAction):
    def script(self):
        world = self.world
        world.move_fingers(0.0)
        for _ in range(round(0.8 / TICK_SECONDS)):
            yield
            if world.fingers_touching(world.cube):
                world.grip()
                yield from self.pause(0.2)  # let the fingers settle on it
                return
        world.move_fingers(FINGER_OPEN)
        raise SkillFailed("the fingers closed without catching the object")


class LiftObjectFromTableWithArm(ArmAction):
    def script(self):
        x, y, _z = self.world.gripper_position()
        lift = CartesianMotion(self.world, [Waypoint((x, y, CARRY_HEIGHT), GRIPPER_DOWN)], speed=0.15)
        yield from self.follow(lift, watch=self.keep_holding)

    def verify(self) -> Fact:
        if not self.world.object_lifted():
            return Fact(False, "the object is not lifted")
        return Fact(True) if self.world.holding() else Fact(False, "the object is not in the gripper")


class InspectObjectWhileLiftedFromTable(ArmAction):
    def script(self):
        world = self.world
        lifted_throughout = world.object_lifted()
        q = world.joint_angles()
        turn = JointMotion(world, [(*q[:6], q[6] + 1.2), (*q[:6], q[6] - 1.2), q], seconds=0.8)
        while not turn.advance():  # turn the object in view of the camera, both ways
            if problem := self.keep_holding():
                raise SkillFailed(problem)
            lifted_throughout = lifted_throughout and world.object_lifted()
            yield
        if lifted_throughout:
            world.inspected = True  # the record the "object inspected" condition reads

    def verify(self) -> Fact:
        if not self.world.inspected:
            return Fact(False, "the object was not lifted while I turned it: lift the object first")
        return super().verify()


class PlaceObjectOnTable(ArmAction):
    further = 0.0  # metres further from the arm than where the object came from

    def target(self) -> tuple[float, float]:
        x, y, _z = self.world.layout.cube
        if not self.further:
            return x, y
        bx, by, _bz = self.world.arm_base
        distance = math.dist((bx, by), (x, y))
        return x + (x - bx) / distance * self.further, y + (y - by) / distance * self.further

    def script(self):
        world = self.world
        x, y = self.target()
        gx, gy, gz = world.gripper_position()
        carry = max(gz, CARRY_HEIGHT)
        down = TABLE_TOP_Z + CUBE_HALF + 0.006
        path = [Waypoint((gx, gy, carry), GRIPPER_DOWN), Waypoint((x, y, carry), GRIPPER_DOWN), Waypoint((x, y, down), GRIPPER_DOWN)]
        if world.blocker(straight_points((gx, gy, carry), (x, y, carry)) + straight_points((x, y, carry), (x, y, down))):
            raise SkillFailed("an obstacle is where the object should go")
        yield from self.follow(CartesianMotion(world, path, speed=0.15), watch=self.keep_holding)
        world.release()
        world.move_fingers(FINGER_OPEN)
        yield from self.pause(0.4)
        yield from self.follow(CartesianMotion(world, [Waypoint((x, y, down + 0.08), GRIPPER_DOWN)], speed=0.2))

    def verify(self) -> Fact:
        return object_on_table(self.world)


class PlaceObjectFurtherAwayOnTable(PlaceObjectOnTable):
    further = 0.06


class RemoveObstacleWithGripper(ArmAction):
    push = 0.20  # how far the obstacle is pushed sideways

    def script(self):
        world = self.world
        _waypoints, points = reach_waypoints(world)
        body = world.blocker(points)
        if body is None:
            return  # nothing in the way
        ox, oy, _oz = world.position(body)
        cy = world.position(world.cube)[1]
        side = -1.0 if cy >= oy else 1.0  # push away from the line to the object
        (_x0, y0, _z0), (_x1, y1, z1) = world.aabb(body)
        half = (y1 - y0) / 2
        start_y = oy - side * (half + 0.06)
        low = TABLE_TOP_Z + 0.04
        gx, gy, gz = world.gripper_position()
        over = max(SAFE_HEIGHT, z1 + 0.12)
        # The hand is wide along its fingers: turn it so its narrow side pushes.
        across = pybullet.getQuaternionFromEuler((math.pi, 0.0, math.pi / 2))
        world.move_fingers(0.0)
        with world.intend_contact(body):
            yield from self.follow(CartesianMotion(world, [
                Waypoint((gx, gy, over), GRIPPER_DOWN),
                Waypoint((ox, start_y, over), across),
                Waypoint((ox, start_y, low), across),
            ]))
            yield from self.follow(CartesianMotion(world, [Waypoint((ox, oy + side * self.push, low), across)], speed=0.12))
            yield from self.follow(CartesianMotion(world, [
                Waypoint((ox, oy + side * self.push, over), GRIPPER_DOWN),
                Waypoint(IDLE_POSITION, GRIPPER_DOWN),
            ]))
        world.move_fingers(FINGER_OPEN)

    def verify(self) -> Fact:
        removed = PREDICATES["ObstacleRemoved"](self.world)
        return removed if removed.holds else Fact(False, "the obstacle is still in the way")


class Idler(ArmAction):
    def script(self):
        world = self.world
        if world.arm_under_table():
            return  # tucked away is a resting pose too; moving from there needs "free arm"
        gx, gy, gz = world.gripper_position()
        path = [Waypoint((gx, gy, max(gz, SAFE_HEIGHT)), GRIPPER_DOWN), Waypoint(IDLE_POSITION, GRIPPER_DOWN)]
        yield from self.follow(CartesianMotion(world, path))


ACTIONS: dict[str, type[ArmAction]] = {
    cls.__name__: cls
    for cls in (
        FreeArmFromUnderneathTable, ReachObjectWithArm, GraspObjectWithGripper, LiftObjectFromTableWithArm,
        InspectObjectWhileLiftedFromTable, PlaceObjectOnTable, PlaceObjectFurtherAwayOnTable,
        RemoveObstacleWithGripper, Idler,
    )
}
