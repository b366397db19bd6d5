"""The simulated world: a Franka Panda beside a table, in PyBullet.

One `SimWorld` owns one PyBullet connection — headless DIRECT by default, a
GUI window on request — and persists between runs of a session; `reset()`
puts the scene back as it started. Time advances only through `step()` (one
behaviour-tree tick, a fixed number of physics steps), so a run is
deterministic for a given scenario and seed.

The scene (metres, world frame):

* a table whose top spans x -0.25..1.25, y -0.5..0.5, at height 0.626;
* the Panda on a pedestal at x -0.55, its gripper starting *tucked under the
  table top* (so reaching straight away would drive it into the table);
* a small cube on the table near the arm; scenario ``obstacle`` adds a box
  on the direct path from the arm to the cube. The seed moves both within
  small bounds.

Collisions: every new contact between an arm link and the table or the
obstacle is counted, unless a skill declared that body intended
(`intend_contact`), as RemoveObstacleWithGripper does for the obstacle.
"""

from __future__ import annotations

import random
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Iterator

import pybullet
import pybullet_data

__all__ = ["SCENARIOS", "Layout", "SimWorld", "TICK_SECONDS", "PHYSICS_HZ"]

SCENARIOS = ("base", "obstacle")
PHYSICS_HZ = 240
TICK_SECONDS = 1 / 30  # one behaviour-tree tick of simulated time
TABLE_ORIGIN = (0.5, 0.0, 0.0)
TABLE_TOP_Z = 0.626
TABLE_NEAR_EDGE_X = -0.25
ARM_BASE = (-0.55, 0.0, 0.30)
ARM_JOINTS = tuple(range(7))
FINGER_JOINTS = (9, 10)
GRASP_LINK = 11  # panda_grasptarget, between the fingertips
# Tucked under the table top (found with IK for a gripper at (-0.12, 0, 0.42), pointing forward).
TUCKED_POSE = (-0.70, 0.44, 0.50, -2.91, 2.90, 1.46, 0.55)
CUBE_HALF = 0.025
OBSTACLE_HALF = (0.03, 0.06, 0.06)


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
    cube = (0.08 + rng.uniform(-0.03, 0.03), rng.uniform(-0.08, 0.08), TABLE_TOP_Z + CUBE_HALF)
    obstacle = None
    if scenario == "obstacle":
        # Between the table edge and the cube, on the line from the arm base to the cube.
        t = rng.uniform(0.45, 0.6)
        x = TABLE_NEAR_EDGE_X + 0.08 + (cube[0] - TABLE_NEAR_EDGE_X - 0.08) * t
        y = ARM_BASE[1] + (cube[1] - ARM_BASE[1]) * (x - ARM_BASE[0]) / (cube[0] - ARM_BASE[0])
        obstacle = (x, y, TABLE_TOP_Z + OBSTACLE_HALF[2])
    return Layout(scenario, seed, cube, obstacle)


class SimWorld:
    """The PyBullet scene and its clock. Skills read and move it; the runner steps it."""

    def __init__(self, scenario: str = "base", seed: int = 0, gui: bool = False) -> None:
        self.layout = layout_for(scenario, seed)
        self.client = pybullet.connect(pybullet.GUI if gui else pybullet.DIRECT)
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
        self.plane = self._call(pybullet.loadURDF, "plane.urdf")
        self.table = self._call(pybullet.loadURDF, "table/table.urdf", TABLE_ORIGIN, useFixedBase=True)
        self.arm = self._call(pybullet.loadURDF, "franka_panda/panda.urdf", ARM_BASE, useFixedBase=True)
        self.cube = self._box(CUBE_HALF, CUBE_HALF, CUBE_HALF, self.layout.cube, mass=0.05, rgba=(0.9, 0.5, 0.1, 1))
        self.obstacle = None
        if self.layout.obstacle is not None:
            self.obstacle = self._box(*OBSTACLE_HALF, self.layout.obstacle, mass=0.3, rgba=(0.2, 0.3, 0.9, 1))
        for joint, angle in zip(ARM_JOINTS, TUCKED_POSE):
            self._call(pybullet.resetJointState, self.arm, joint, angle)
        for joint in FINGER_JOINTS:
            self._call(pybullet.resetJointState, self.arm, joint, 0.04)
        self.hold_arm()
        self.sim_seconds = 0.0
        self.collisions = 0
        self.collision_log: list[str] = []
        self._touching = self._contacts()

    def _box(self, hx: float, hy: float, hz: float, position, mass: float, rgba) -> int:
        shape = self._call(pybullet.createCollisionShape, pybullet.GEOM_BOX, halfExtents=(hx, hy, hz))
        visual = self._call(pybullet.createVisualShape, pybullet.GEOM_BOX, halfExtents=(hx, hy, hz), rgbaColor=rgba)
        body = self._call(pybullet.createMultiBody, mass, shape, visual, position)
        self._call(pybullet.changeDynamics, body, -1, lateralFriction=1.0)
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
        for body in (self.table, self.obstacle):
            if body is None:
                continue
            for point in self._call(pybullet.getContactPoints, bodyA=self.arm, bodyB=body):
                found.add((point[3], body))
        return found

    def _link_name(self, link: int) -> str:
        return self._call(pybullet.getJointInfo, self.arm, link)[12].decode() if link >= 0 else "arm base"

    def _body_name(self, body: int) -> str:
        return "table" if body == self.table else "obstacle" if body == self.obstacle else f"body {body}"

    # -- reading the world -------------------------------------------------------------

    def joint_angles(self) -> tuple[float, ...]:
        return tuple(self._call(pybullet.getJointState, self.arm, j)[0] for j in ARM_JOINTS)

    def gripper_position(self) -> tuple[float, float, float]:
        return tuple(self._call(pybullet.getLinkState, self.arm, GRASP_LINK, computeForwardKinematics=True)[4])

    def position(self, body: int) -> tuple[float, float, float]:
        return tuple(self._call(pybullet.getBasePositionAndOrientation, body)[0])

    def gripper_under_table(self) -> bool:
        """The gripper is below the table top and inside its outline."""
        x, y, z = self.gripper_position()
        return x > TABLE_NEAR_EDGE_X - 0.02 and abs(y) < 0.52 and z < TABLE_TOP_Z

    # -- commanding the arm ----------------------------------------------------------

    def hold_arm(self, angles: tuple[float, ...] | None = None) -> None:
        """Command the arm joints to `angles` (default: where they are now)."""
        targets = angles if angles is not None else self.joint_angles()
        self._call(
            pybullet.setJointMotorControlArray, self.arm, list(ARM_JOINTS), pybullet.POSITION_CONTROL,
            targetPositions=list(targets), forces=[87.0] * 4 + [12.0] * 3,
        )
