"""A camera on the scene, rendered headless with PyBullet's TinyRenderer.

Most machines that run BTUF have no display for PyBullet's window; the live
view and `btuf run --video` show the arm through this instead. TinyRenderer
runs on the CPU in DIRECT mode, so it works wherever the simulation does.
"""

from __future__ import annotations

import numpy as np
import pybullet

from .world import ARM_BASE, TABLE_TOP_Z, SimWorld

__all__ = ["Camera"]


class Camera:
    """A fixed view from the table's far side, looking at the arm and the object."""

    def __init__(self, width: int = 320, height: int = 240) -> None:
        self.width, self.height = width, height
        target = (ARM_BASE[0] + 0.35, ARM_BASE[1], TABLE_TOP_Z + 0.05)
        self._view = pybullet.computeViewMatrixFromYawPitchRoll(
            cameraTargetPosition=target, distance=1.1, yaw=60, pitch=-28, roll=0, upAxisIndex=2)
        self._projection = pybullet.computeProjectionMatrixFOV(fov=55, aspect=width / height, nearVal=0.05, farVal=5.0)

    def frame(self, world: SimWorld) -> np.ndarray:
        """The scene now, as an H×W×3 uint8 image."""
        _, _, rgba, _, _ = pybullet.getCameraImage(
            self.width, self.height, self._view, self._projection,
            renderer=pybullet.ER_TINY_RENDERER, physicsClientId=world.client)
        return np.asarray(rgba, dtype=np.uint8).reshape(self.height, self.width, 4)[:, :, :3]
