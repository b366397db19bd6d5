"""A camera on the scene, rendered headless with PyBullet's TinyRenderer, away from the simulation.

Most machines that run BTUF have no display for PyBullet's window; the live
view and `btuf run --video` show the arm through this instead. The camera
never renders the simulated world's own PyBullet client. It reads the
scene's pose (`scene_pose`: the arm's joint angles and where each loose box
is, ~10 µs) and puts a render-only copy of the scene there (`MirrorScene`,
a second DIRECT client that never steps physics). The copy is built to
render fast: the Panda drawn with its collision meshes (3.4k triangles
instead of its 100k-triangle visual meshes) and a flat box for the floor
instead of the textured plane. A 320×240 frame costs ~17 ms of CPU instead
of ~52 ms (docs/tuning-view.md), and looks the same at that size.

PyBullet holds the GIL through `getCameraImage` and is not thread-safe on
one client, so a render thread would still stop the simulation for each
frame. `CameraProcess` renders in a child process instead (`python -m
skills.camera`): the simulation hands it a pose (a JSON line) and goes on
at once; the frame comes back encoded (a JSON header line with its length,
then its bytes: no pickle either way), and when the child is busy a new pose
is dropped, or kept as the one next frame when it must be shown (a scene change). The
child runs at a lower priority than the simulation.
"""

from __future__ import annotations

import importlib
import json
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .world import ARM_BASE, TABLE_ORIGIN, TABLE_TOP_Z, pybullet, pybullet_data

__all__ = ["Camera", "CameraProcess", "MirrorScene", "scene_pose"]

# A pose: the arm's joint angles, then each loose body as ((kind, size, rgba), position, orientation).
Pose = tuple[tuple[float, ...], tuple[tuple[tuple, tuple, tuple], ...]]
_DARK = (0.35, 0.35, 0.38, 1.0)  # the hand and fingers, so the gripper stands out against the white arm
_FLOOR = (0.78, 0.82, 0.9, 1.0)


def scene_pose(world: Any) -> Pose:
    """Where everything that moves is now, read from the simulated world (cheap: no rendering)."""
    call = world._call
    joints = tuple(state[0] for state in call(pybullet.getJointStates, world.arm,
                                              list(range(call(pybullet.getNumJoints, world.arm)))))
    bodies = []
    for body in (world.cube, *world.obstacles):
        shape = call(pybullet.getVisualShapeData, body)[0]
        kind, size = shape[2], tuple(shape[3])
        if kind != pybullet.GEOM_BOX:  # another shape (a plugin's): shown as its bounding box
            low, high = call(pybullet.getAABB, body)
            kind, size = pybullet.GEOM_BOX, tuple(h - lo for lo, h in zip(low, high))
        position, orientation = call(pybullet.getBasePositionAndOrientation, body)
        bodies.append(((kind, size, tuple(shape[7])), tuple(position), tuple(orientation)))
    return joints, tuple(bodies)


def _fast_panda() -> str:
    """The Panda's URDF with its collision meshes as its visuals, written once to a temporary folder."""
    folder = Path(pybullet_data.getDataPath()) / "franka_panda"
    text = (folder / "panda.urdf").read_text(encoding="utf-8")
    text = text.replace("package://meshes/visual/", f"{folder}/meshes/collision/").replace("package://meshes/", f"{folder}/meshes/")
    path = Path(tempfile.mkdtemp(prefix="btuf-camera-")) / "panda.urdf"
    path.write_text(text, encoding="utf-8")
    return str(path)


class MirrorScene:
    """A render-only copy of the scene in its own DIRECT client, moved to each pose it is given."""

    def __init__(self, width: int = 320, height: int = 240) -> None:
        self.width, self.height = width, height
        self.client = pybullet.connect(pybullet.DIRECT)
        call = self._call
        call(pybullet.setAdditionalSearchPath, pybullet_data.getDataPath())
        floor = call(pybullet.createVisualShape, pybullet.GEOM_BOX, halfExtents=(2.5, 2.5, 0.005), rgbaColor=_FLOOR)
        call(pybullet.createMultiBody, 0, -1, floor, (0.3, 0.0, -0.005))
        call(pybullet.loadURDF, "table/table.urdf", TABLE_ORIGIN, useFixedBase=True)
        urdf = _fast_panda()
        self.arm = call(pybullet.loadURDF, urdf, ARM_BASE, useFixedBase=True)
        os.remove(urdf)
        os.rmdir(os.path.dirname(urdf))
        for link in (7, 8, 9, 10):
            call(pybullet.changeVisualShape, self.arm, link, rgbaColor=_DARK)
        self._joints = call(pybullet.getNumJoints, self.arm)
        self._bodies: list[tuple[tuple, int]] = []  # (shape, body) of each loose body, in pose order
        target = (ARM_BASE[0] + 0.35, ARM_BASE[1], TABLE_TOP_Z + 0.05)
        self._view = pybullet.computeViewMatrixFromYawPitchRoll(
            cameraTargetPosition=target, distance=1.1, yaw=60, pitch=-28, roll=0, upAxisIndex=2)
        self._projection = pybullet.computeProjectionMatrixFOV(fov=55, aspect=width / height, nearVal=0.05, farVal=5.0)

    def _call(self, function, *args, **kwargs):
        return function(*args, physicsClientId=self.client, **kwargs)

    def move_to(self, pose: Pose) -> None:
        joints, bodies = pose
        for joint, angle in enumerate(joints[: self._joints]):
            self._call(pybullet.resetJointState, self.arm, joint, angle)
        for index, (shape, position, orientation) in enumerate(bodies):
            if index >= len(self._bodies) or self._bodies[index][0] != shape:
                if index < len(self._bodies):
                    self._call(pybullet.removeBody, self._bodies[index][1])
                kind, size, rgba = shape
                visual = self._call(pybullet.createVisualShape, kind, halfExtents=[s / 2 for s in size], rgbaColor=rgba)
                body = self._call(pybullet.createMultiBody, 0, -1, visual, position)
                self._bodies[index:index + 1] = [(shape, body)]
            self._call(pybullet.resetBasePositionAndOrientation, self._bodies[index][1], position, orientation)
        for _shape, body in self._bodies[len(bodies):]:  # an obstacle gone after a reset
            self._call(pybullet.removeBody, body)
        del self._bodies[len(bodies):]

    def render(self, pose: Pose) -> np.ndarray:
        """The scene at `pose`, as an H×W×3 uint8 image."""
        self.move_to(pose)
        _, _, rgba, _, _ = self._call(
            pybullet.getCameraImage, self.width, self.height, self._view, self._projection, shadow=0,
            renderer=pybullet.ER_TINY_RENDERER, flags=pybullet.ER_NO_SEGMENTATION_MASK)
        return np.asarray(rgba, dtype=np.uint8).reshape(self.height, self.width, 4)[:, :, :3]

    def close(self) -> None:
        if self.client is not None and pybullet.isConnected(physicsClientId=self.client):
            pybullet.disconnect(physicsClientId=self.client)
        self.client = None


class Camera:
    """A fixed view from the table's far side, looking at the arm and the object (rendered in this process)."""

    def __init__(self, width: int = 320, height: int = 240) -> None:
        self.width, self.height = width, height
        self._scene: MirrorScene | None = None

    def frame(self, world: Any) -> np.ndarray:
        """The scene now, as an H×W×3 uint8 image."""
        if self._scene is None:
            self._scene = MirrorScene(self.width, self.height)
        return self._scene.render(scene_pose(world))

    def close(self) -> None:
        if self._scene is not None:
            self._scene.close()
            self._scene = None


class CameraProcess:
    """Frames rendered and encoded by a child process; `on_frame(bytes)` is called from a reader thread.

    `encoder` names a function from an H×W×3 array to bytes as "module:function"
    (the CLI passes the view's PNG writer; the skills import no view).
    At most one frame is in the child at a time.
    """

    def __init__(self, on_frame: Callable[[bytes], None], encoder: str, width: int = 320, height: int = 240) -> None:
        self.on_frame = on_frame
        self.rendered = 0
        self.child_cpu_seconds = 0.0  # the child's CPU time spent rendering and encoding, as it reports it
        self._changed = threading.Condition()
        self._busy = False
        self._pending: Pose | None = None
        here = str(Path(__file__).resolve().parents[1])  # so the child imports these very skills
        env = dict(os.environ, PYTHONPATH=os.pathsep.join([here, *filter(None, [os.environ.get("PYTHONPATH")])]))
        self._child = subprocess.Popen([sys.executable, "-m", "skills.camera", encoder, str(width), str(height)],
                                       stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, env=env)
        self.alive = True
        self.last_peak_rss_mib: float | None = None
        self._reader = threading.Thread(target=self._read, name="btuf-camera", daemon=True)
        self._reader.start()

    @property
    def busy(self) -> bool:
        return self._busy

    @property
    def has_pending(self) -> bool:
        """A frame waits for the child to be free."""
        return self._pending is not None

    def offer(self, pose: Pose, must: bool = False) -> bool:
        """Render `pose` if the child is free; if busy, keep it as the next frame when `must`. Whether it will be shown."""
        with self._changed:
            if not self.alive:
                return False
            if self._busy:
                if must:
                    self._pending = pose
                return must
            self._busy = True
        return self._send(pose)

    def _send(self, pose: Pose) -> bool:
        try:
            self._child.stdin.write(json.dumps(pose).encode() + b"\n")
            self._child.stdin.flush()
            return True
        except (OSError, ValueError):
            self._died()
            return False

    def _read(self) -> None:
        while True:
            try:
                image, cpu = _read_frame(self._child.stdout)
            except (EOFError, OSError, ValueError, KeyError, TypeError):
                return self._died()
            self.rendered += 1
            self.child_cpu_seconds += cpu
            self.on_frame(image)
            with self._changed:
                pose, self._pending = self._pending, None
                self._busy = pose is not None
                self._changed.notify_all()
            if pose is not None:
                self._send(pose)

    def _died(self) -> None:
        with self._changed:
            self.alive, self._busy, self._pending = False, False, None
            self._changed.notify_all()

    def settle(self, timeout: float = 10.0) -> bool:
        """Wait until every frame asked for has arrived; False on timeout."""
        with self._changed:
            return self._changed.wait_for(lambda: not self._busy, timeout=timeout)

    def peak_rss_mib(self) -> float | None:
        """The child's peak resident memory (Linux; None elsewhere or once it has ended)."""
        try:
            with open(f"/proc/{self._child.pid}/status", encoding="ascii") as status:
                return next(int(line.split()[1]) / 1024 for line in status if line.startswith("VmHWM:"))
        except (OSError, StopIteration, ValueError):
            return None

    def close(self) -> None:
        self.last_peak_rss_mib = self.peak_rss_mib()
        with self._changed:
            self.alive = False
        try:
            self._child.stdin.close()
        except OSError:
            pass
        self._child.terminate()  # it holds nothing to keep, and may still be starting up
        try:
            self._child.wait(timeout=2)
        except subprocess.TimeoutExpired:
            self._child.kill()
            self._child.wait()
        self._reader.join(timeout=2)
        try:
            self._child.stdout.close()
        except OSError:
            pass


def _tuples(value: Any) -> Any:
    """A pose read back from JSON: its lists as the tuples `MirrorScene` compares shapes by."""
    return tuple(_tuples(item) for item in value) if isinstance(value, list) else value


def _read_frame(stream) -> tuple[bytes, float]:
    """One frame from the child: its header line, then exactly that many bytes."""
    header = stream.readline()
    if not header:
        raise EOFError("the camera's process has ended")
    info = json.loads(header)
    image = stream.read(int(info["bytes"]))
    if len(image) != int(info["bytes"]):
        raise EOFError("the camera's process ended in the middle of a frame")
    return image, float(info["cpu"])


def _serve(encoder: str, width: int, height: int) -> None:
    """The child: read poses from stdin, write (encoded frame, CPU seconds) to stdout, until stdin closes."""
    try:
        # Below the simulation (same session, so same scheduling group): with --fast the run goes first, and a
        # paced run sleeps most of the time anyway.
        os.nice(5)
    except (AttributeError, OSError):
        pass
    out = os.fdopen(os.dup(1), "wb")
    os.dup2(os.open(os.devnull, os.O_WRONLY), 1)  # PyBullet prints to stdout; it must not mix with frames
    module, _, name = encoder.partition(":")
    encode = getattr(importlib.import_module(module), name)
    scene = MirrorScene(width, height)
    source = sys.stdin.buffer
    while True:
        try:
            line = source.readline()
            if not line:
                break
            pose = _tuples(json.loads(line))
        except (OSError, ValueError):
            break
        started = time.process_time()
        image = bytes(encode(scene.render(pose)))
        out.write(json.dumps({"bytes": len(image), "cpu": time.process_time() - started}).encode() + b"\n" + image)
        out.flush()
    scene.close()


if __name__ == "__main__":
    _serve(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]))
