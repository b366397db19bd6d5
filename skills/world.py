"""The simulated world: a Franka Panda beside a table, in PyBullet.

One `SimWorld` owns one PyBullet connection — headless DIRECT by default, a
GUI window on request — and persists between runs of a session; `reset()`
puts the scene back as it started. Time advances only through `step()` (one
behaviour-tree tick, a fixed number of physics steps), so a run is
deterministic for a given scenario and seed.

The scene (metres, world frame):

* a table whose top spans x -0.25..1.25, y -0.5..0.5, at height 0.626;
* the Panda at x -0.55, low beside the table, its gripper starting *tucked under the
  table top* (so reaching straight away would drive it into the table);
* a small cube on the table near the arm; scenario ``obstacle`` adds a box
  on the direct path from the arm to the cube. The seed moves both within
  small bounds.

Collisions: every new contact between an arm link and the table or the
obstacle is counted, unless a skill declared that body intended
(`intend_contact`), as RemoveObstacleWithGripper does for the obstacle.

It runs a little over 350 lines because it is one concept, the scene and
its one PyBullet connection (building, stepping, sensing, contacts); the
motions, facts and behaviours that use it are modules of their own.
"""

from __future__ import annotations

import math
import os
import random
import sys
import time
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Iterator


def _import_quietly():
    """Import PyBullet without the build banner its C code writes to stderr on import."""
    sys.stderr.flush()
    saved = os.dup(2)
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), 2)
            import pybullet
    finally:
        os.dup2(saved, 2)
        os.close(saved)
    return pybullet


pybullet = _import_quietly()
import pybullet_data  # noqa: E402

from btuf.errors import RunError  # noqa: E402

__all__ = ["SCENARIOS", "Layout", "SimWorld", "TICK_SECONDS", "PHYSICS_HZ", "GRIPPER_DOWN", "IDLE_POSITION"]

SCENARIOS = ("base", "obstacle")
PHYSICS_HZ = 60  # 3 steps a tick: with 20 solver iterations, stable grasps and pushes at >100x real time headless
SOLVER_ITERATIONS = 20
TICK_SECONDS = 1 / 20  # one behaviour-tree tick of simulated time
TABLE_ORIGIN = (0.5, 0.0, 0.0)
TABLE_TOP_Z = 0.626
TABLE_NEAR_EDGE_X = -0.25
ARM_BASE = (-0.55, 0.0, 0.10)  # low, so the shoulder is below the table top
ARM_JOINTS = tuple(range(7))
FINGER_JOINTS = (9, 10)
GRASP_LINK = 11  # panda_grasptarget, between the fingertips
# Tucked under the table top: the gripper at about (-0.08, 0, 0.34), pointing forward.
TUCKED_POSE = (0.0, -0.1, 0.0, -2.9, 0.0, 3.6, 0.79)
# The way out, in joint space: fold the wrist back, then raise the arm behind the
# table edge, then up to the idle pose. Planned over a grid of joint angles with
# 2 cm clearance from the table (tests/skills check it stays clear).
FREEING_PATH = (
    (0.0, -0.7, 0.0, -3.0, 0.0, 1.0, 0.79),
    (0.0, -1.2, 0.0, -3.0, 0.0, 1.0, 0.79),
    (0.0, -0.74, 0.0, -1.69, 0.0, 0.95, 0.79),  # the idle pose
)
IDLE_POSE = FREEING_PATH[-1]
# Limits of the 7 arm joints and 2 fingers, for IK (the Panda datasheet, a little inside).
LOWER_LIMITS = (-2.9, -1.76, -2.9, -3.07, -2.9, -0.0175, -2.9, 0.0, 0.0)
UPPER_LIMITS = (2.9, 1.76, 2.9, -0.07, 2.9, 3.75, 2.9, 0.04, 0.04)
JOINT_RANGES = tuple(u - l for l, u in zip(LOWER_LIMITS, UPPER_LIMITS))
ARM_FORCES = (87.0,) * 4 + (12.0,) * 3
FINGER_OPEN = 0.04  # per finger, metres
GRIPPER_DOWN = pybullet.getQuaternionFromEuler((3.14159265, 0.0, 0.0))
GRIPPER_FORWARD = pybullet.getQuaternionFromEuler((0.0, 1.5707963, 0.0))
IDLE_POSITION = (-0.35, 0.0, 0.80)  # the idle pose: above the near table edge, gripper down
CUBE_HALF = 0.025
OBSTACLE_HALF = (0.03, 0.06, 0.06)
LIFTED = 0.05  # the object counts as lifted this far above its resting height


@dataclass(frozen=True, slots=True)
class Layout:
    """Where things start, chosen from the scenario and seed."""

    scenario: str
    seed: int
    cube: tuple[float, float, float]
    obstacle: tuple[float, float, float] | None


def layout_for(scenario: str, seed: int) -> Layout:
    if scenario not in SCENARIOS:
        raise ValueError(f"unknown scenario {scenario!r}; choose one of {', '.join(SCENARIOS)}")
    rng = random.Random(seed)
    # Within the arm's comfortable reach: further out, its upper arm meets the table edge.
    cube = (rng.uniform(-0.025, 0.015), rng.uniform(-0.08, 0.08), TABLE_TOP_Z + CUBE_HALF)
    obstacle = None
    if scenario == "obstacle":
        # A hand's width in front of the cube, on the line from the arm base to the cube.
        x = cube[0] - 0.10 - rng.uniform(0.0, 0.02)
        y = ARM_BASE[1] + (cube[1] - ARM_BASE[1]) * (x - ARM_BASE[0]) / (cube[0] - ARM_BASE[0])
        obstacle = (x, y, TABLE_TOP_Z + OBSTACLE_HALF[2])
    return Layout(scenario, seed, cube, obstacle)


class SimWorld:
    """The PyBullet scene and its clock. Skills read and move it; the runner steps it."""

    def __init__(self, scenario: str = "base", seed: int = 0, gui: bool = False) -> None:
        self.layout = layout_for(scenario, seed)
        self.gui = gui
        if gui and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
            # PyBullet's GUI exits the whole process when there is no display: check first.
            raise RunError("There is no display to show the arm on (DISPLAY is not set); run without --gui.")
        self.client = pybullet.connect(pybullet.GUI if gui else pybullet.DIRECT)
        if self.client < 0:
            raise RunError("PyBullet could not open its window here; run without --gui.")
        self._steps_per_tick = round(TICK_SECONDS * PHYSICS_HZ)
        self._intended: set[int] = set()
        self._touching: set[tuple[int, int]] = set()
        self._build()

    # -- the scene ----------------------------------------------------------------

    def _call(self, function, *args, **kwargs):
        return function(*args, physicsClientId=self.client, **kwargs)

    def _build(self) -> None:
        self._call(pybullet.resetSimulation)
        self._call(pybullet.setAdditionalSearchPath, pybullet_data.getDataPath())
        self._call(pybullet.setGravity, 0, 0, -9.81)
        self._call(pybullet.setTimeStep, 1 / PHYSICS_HZ)
        self._call(pybullet.setPhysicsEngineParameter, numSolverIterations=SOLVER_ITERATIONS, deterministicOverlappingPairs=1)
        self.plane = self._call(pybullet.loadURDF, "plane.urdf")
        self.table = self._call(pybullet.loadURDF, "table/table.urdf", TABLE_ORIGIN, useFixedBase=True)
        self.arm = self._call(pybullet.loadURDF, "franka_panda/panda.urdf", ARM_BASE, useFixedBase=True)
        for link in range(-1, self._call(pybullet.getNumJoints, self.arm)):
            # The arm is mounted above the floor and cannot reach it; checking its meshes
            # against the infinite plane every step was half the cost of the simulation.
            self._call(pybullet.setCollisionFilterPair, self.arm, self.plane, link, -1, 0)
        self.cube = self._box(CUBE_HALF, CUBE_HALF, CUBE_HALF, self.layout.cube, mass=0.05, rgba=(0.9, 0.5, 0.1, 1))
        self.obstacles: list[int] = []
        self.obstacle = None
        if self.layout.obstacle is not None:
            self.obstacle = self.add_obstacle(self.layout.obstacle)
        for joint, angle in zip(ARM_JOINTS, TUCKED_POSE):
            self._call(pybullet.resetJointState, self.arm, joint, angle)
        for joint in FINGER_JOINTS:
            self._call(pybullet.resetJointState, self.arm, joint, 0.04)
        self.hold_arm()
        self.move_fingers(FINGER_OPEN)
        self._grip: int | None = None  # the constraint that holds a grasped object
        self.inspected = False  # set by the inspect skill, read by the inspected condition
        self.sim_seconds = 0.0
        self.collisions = 0
        self.collision_log: list[str] = []
        self._touching = self._contacts()
        self._wall_start: float | None = None

    def _box(self, hx: float, hy: float, hz: float, position, mass: float, rgba) -> int:
        shape = self._call(pybullet.createCollisionShape, pybullet.GEOM_BOX, halfExtents=(hx, hy, hz))
        visual = self._call(pybullet.createVisualShape, pybullet.GEOM_BOX, halfExtents=(hx, hy, hz), rgbaColor=rgba)
        body = self._call(pybullet.createMultiBody, mass, shape, visual, position)
        self._call(pybullet.changeDynamics, body, -1, lateralFriction=1.0)
        return body

    def add_obstacle(self, position) -> int:
        """Put an obstacle on the table (the obstacle scenario, or a fault injected mid-run)."""
        body = self._box(*OBSTACLE_HALF, position, mass=0.3, rgba=(0.2, 0.3, 0.9, 1))
        self.obstacles.append(body)
        return body

    def reset(self) -> None:
        """Put everything back where the scenario starts (same seed)."""
        self._intended.clear()
        self._build()

    def close(self) -> None:
        if self.client is not None and self._call(pybullet.isConnected):
            self._call(pybullet.disconnect)
        self.client = None

    def __enter__(self) -> "SimWorld":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- time ----------------------------------------------------------------------

    def step(self) -> None:
        """Advance one tick: a fixed number of physics steps, then count new contacts."""
        for _ in range(self._steps_per_tick):
            self._call(pybullet.stepSimulation)
        self.sim_seconds += self._steps_per_tick / PHYSICS_HZ
        if self.gui:  # a person is watching: keep to real time
            now = time.perf_counter()
            if self._wall_start is None or now - self._wall_start > self.sim_seconds + 0.5:
                self._wall_start = now - self.sim_seconds  # (re)anchor after pauses between runs
            time.sleep(max(0.0, self._wall_start + self.sim_seconds - now))
        touching = self._contacts()
        for link, body in sorted(touching - self._touching):
            if body not in self._intended:
                self.collisions += 1
                self.collision_log.append(f"{self._link_name(link)} touched the {self._body_name(body)}")
        self._touching = touching

    @contextmanager
    def intend_contact(self, body: int) -> Iterator[None]:
        """Contacts with `body` inside this block are on purpose and not counted."""
        self._intended.add(body)
        try:
            yield
        finally:
            self._intended.discard(body)

    def _contacts(self) -> set[tuple[int, int]]:
        found: set[tuple[int, int]] = set()
        for body in (self.table, *self.obstacles):
            for point in self._call(pybullet.getContactPoints, bodyA=self.arm, bodyB=body):
                found.add((point[3], body))
        return found

    def _link_name(self, link: int) -> str:
        return self._call(pybullet.getJointInfo, self.arm, link)[12].decode() if link >= 0 else "arm base"

    def _body_name(self, body: int) -> str:
        return "table" if body == self.table else "obstacle" if body in self.obstacles else f"body {body}"

    # -- reading the world -------------------------------------------------------------

    def joint_angles(self) -> tuple[float, ...]:
        return tuple(self._call(pybullet.getJointState, self.arm, j)[0] for j in ARM_JOINTS)

    def gripper_position(self) -> tuple[float, float, float]:
        return tuple(self._call(pybullet.getLinkState, self.arm, GRASP_LINK, computeForwardKinematics=True)[4])

    @property
    def arm_base(self) -> tuple[float, float, float]:
        return ARM_BASE

    def aabb(self, body: int):
        return self._call(pybullet.getAABB, body)

    def position(self, body: int) -> tuple[float, float, float]:
        return tuple(self._call(pybullet.getBasePositionAndOrientation, body)[0])

    def gripper_under_table(self) -> bool:
        """The gripper is below the table top and inside its outline."""
        x, y, z = self.gripper_position()
        return x > TABLE_NEAR_EDGE_X - 0.02 and abs(y) < 0.52 and z < TABLE_TOP_Z

    # -- commanding the arm ----------------------------------------------------------

    def gripper_orientation(self) -> tuple[float, float, float, float]:
        return tuple(self._call(pybullet.getLinkState, self.arm, GRASP_LINK, computeForwardKinematics=True)[5])

    def arm_under_table(self) -> bool:
        """Any part of the arm below the table top and inside its outline: the table blocks it."""
        if self.gripper_under_table():
            return True
        for link in (5, 6, 7, 8, 9, 10):
            (x0, y0, _z0), (_x1, y1, z1) = self._call(pybullet.getAABB, self.arm, link)
            if z1 < TABLE_TOP_Z and x0 > TABLE_NEAR_EDGE_X and y1 > -0.5 and y0 < 0.5:
                return True
        return False

    def finger_width(self) -> float:
        return sum(self._call(pybullet.getJointState, self.arm, j)[0] for j in FINGER_JOINTS)

    def fingers_touching(self, body: int) -> bool:
        """Both fingers are in contact with `body`."""
        return all(self._call(pybullet.getContactPoints, bodyA=self.arm, bodyB=body, linkIndexA=j) for j in FINGER_JOINTS)

    def resting_on_table(self, body: int) -> bool:
        """`body` lies still on the table top."""
        (_x, _y, z), _ = self._call(pybullet.getBasePositionAndOrientation, body)
        speed = math.dist((0, 0, 0), self._call(pybullet.getBaseVelocity, body)[0])
        touching = bool(self._call(pybullet.getContactPoints, bodyA=body, bodyB=self.table))
        return touching and speed < 0.05 and abs(z - (TABLE_TOP_Z + CUBE_HALF)) < 0.01

    def moving(self, body: int) -> bool:
        linear, angular = self._call(pybullet.getBaseVelocity, body)
        return math.dist((0, 0, 0), linear) > 0.02 or math.dist((0, 0, 0), angular) > 0.2

    def near_arm(self, body: int, distance: float = 0.06) -> bool:
        """Some part of the arm is within `distance` of `body` (touching, or about to)."""
        return bool(self._call(pybullet.getClosestPoints, self.arm, body, distance))

    def object_lifted(self) -> bool:
        return self.position(self.cube)[2] > TABLE_TOP_Z + CUBE_HALF + LIFTED

    def holding(self) -> bool:
        """The object is held: gripped, between both fingers, at the grasp point."""
        near = math.dist(self.position(self.cube), self.gripper_position()) < 0.03
        # Closed on the object's width (not on nothing): it is between both fingers.
        between = abs(self.finger_width() - 2 * CUBE_HALF) < 0.012
        return self._grip is not None and near and between

    def blocker(self, points, clearance: float = 0.05) -> int | None:
        """The first obstacle that a gripper moving through `points` would touch.

        The gripper pointing down is modelled as a vertical segment from the grasp
        point up through the hand (0.12 m), kept `clearance` away from each box.
        """
        for body in self.obstacles:
            (x0, y0, z0), (x1, y1, z1) = self._call(pybullet.getAABB, body)
            for x, y, z in points:
                inside = x0 - clearance < x < x1 + clearance and y0 - clearance < y < y1 + clearance
                if inside and z < z1 + clearance and z + 0.12 > z0 - clearance:
                    return body
        return None

    # -- commanding the arm ----------------------------------------------------------

    def hold_arm(self, angles: tuple[float, ...] | None = None) -> None:
        """Command the arm joints to `angles` (default: where they are now: the arm freezes)."""
        targets = angles if angles is not None else self.joint_angles()
        self._call(
            pybullet.setJointMotorControlArray, self.arm, list(ARM_JOINTS), pybullet.POSITION_CONTROL,
            targetPositions=list(targets), forces=list(ARM_FORCES),
        )

    def ik(self, position, orientation) -> tuple[float, ...]:
        """Joint angles that put the grasp point at `position`, near the current angles."""
        current = [self._call(pybullet.getJointState, self.arm, j)[0] for j in (*ARM_JOINTS, *FINGER_JOINTS)]
        angles = self._call(
            pybullet.calculateInverseKinematics, self.arm, GRASP_LINK, position, orientation,
            lowerLimits=LOWER_LIMITS, upperLimits=UPPER_LIMITS, jointRanges=JOINT_RANGES, restPoses=current,
            maxNumIterations=20, residualThreshold=1e-4,
        )
        return tuple(angles[:7])

    def move_fingers(self, width: float, force: float = 20.0) -> None:
        """Command each finger to `width` from the centre (0 closes, FINGER_OPEN opens)."""
        for joint in FINGER_JOINTS:
            self._call(pybullet.setJointMotorControl2, self.arm, joint, pybullet.POSITION_CONTROL, targetPosition=width, force=force)

    def grip(self) -> None:
        """Hold the object fixed in the hand (the fingers squeeze it; friction alone is unreliable in simulation)."""
        if self._grip is not None:
            return
        hand_pos, hand_orn = self._call(pybullet.getLinkState, self.arm, GRASP_LINK)[4:6]
        cube_pos, cube_orn = self._call(pybullet.getBasePositionAndOrientation, self.cube)
        inv_pos, inv_orn = self._call(pybullet.invertTransform, hand_pos, hand_orn)
        rel_pos, rel_orn = self._call(pybullet.multiplyTransforms, inv_pos, inv_orn, cube_pos, cube_orn)
        self._grip = self._call(
            pybullet.createConstraint, self.arm, GRASP_LINK, self.cube, -1, pybullet.JOINT_FIXED, (0, 0, 0),
            rel_pos, (0, 0, 0), rel_orn,
        )
        self._call(pybullet.changeConstraint, self._grip, maxForce=50)
        self.move_fingers(self.finger_width() / 2, force=10.0)  # hold the width they closed to, not fight the grip

    def release(self) -> None:
        if self._grip is not None:
            self._call(pybullet.removeConstraint, self._grip)
            self._grip = None

    # -- faults, for tests and demonstrations -----------------------------------------

    def drop_object(self) -> None:
        """The object slips out of the gripper and falls."""
        self.release()
        x, y, _z = self.position(self.cube)
        self._call(pybullet.resetBasePositionAndOrientation, self.cube, (x, y + 0.15, TABLE_TOP_Z + CUBE_HALF), (0, 0, 0, 1))
