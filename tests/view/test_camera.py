"""The camera: a render-only mirror of the scene, and the child process that renders it away from the run loop."""

from __future__ import annotations

import threading

import numpy as np
import pytest

pybullet = pytest.importorskip("pybullet")

from skills.camera import Camera, CameraProcess, MirrorScene, scene_pose  # noqa: E402
from skills.world import SimWorld  # noqa: E402

PNG = "view.png:encode_png"


@pytest.fixture()
def world():
    world = SimWorld("base")
    yield world
    world.close()


def test_the_pose_holds_every_arm_joint_and_each_loose_body(world):
    joints, bodies = scene_pose(world)
    assert len(joints) == pybullet.getNumJoints(world.arm, physicsClientId=world.client)
    assert len(bodies) == 1  # the cube
    (kind, size, rgba), position, _orientation = bodies[0]
    assert kind == pybullet.GEOM_BOX and size == pytest.approx((0.05, 0.05, 0.05)) and rgba[0] > rgba[2]
    assert position == pytest.approx(world.position(world.cube))


def test_the_mirror_follows_the_arm_and_obstacles_coming_and_going(world):
    mirror = MirrorScene(64, 48)
    try:
        before = mirror.render(scene_pose(world))
        world.hold_arm((0.5, -0.3, 0.0, -2.0, 0.0, 1.8, 0.79))
        for _ in range(20):
            world.step()
        obstacle = world.add_obstacle((0.1, 0.2, 0.69))
        after = mirror.render(scene_pose(world))
        for joint, angle in enumerate(world.joint_angles()):
            assert pybullet.getJointState(mirror.arm, joint, physicsClientId=mirror.client)[0] == pytest.approx(angle)
        assert [b for _, b in mirror._bodies][1:] and len(mirror._bodies) == 2
        placed = pybullet.getBasePositionAndOrientation(mirror._bodies[1][1], physicsClientId=mirror.client)[0]
        assert placed == pytest.approx(world.position(obstacle))
        assert not np.array_equal(before, after)  # the arm moved on the picture
        world.reset()  # the base scenario again: no obstacle
        mirror.move_to(scene_pose(world))
        assert len(mirror._bodies) == 1
        assert pybullet.getNumBodies(physicsClientId=mirror.client) == 4  # floor, table, arm, cube
    finally:
        mirror.close()


def test_the_camera_never_renders_the_simulated_client(world, monkeypatch):
    clients = []
    real = pybullet.getCameraImage
    monkeypatch.setattr(pybullet, "getCameraImage", lambda *a, **k: clients.append(k["physicsClientId"]) or real(*a, **k))
    camera = Camera(32, 24)
    try:
        assert camera.frame(world).shape == (24, 32, 3)
    finally:
        camera.close()
    assert clients and world.client not in clients


class Frames:
    def __init__(self) -> None:
        self.got: list[bytes] = []
        self.first = threading.Event()

    def __call__(self, image: bytes) -> None:
        self.got.append(image)
        self.first.set()


def test_the_process_renders_png_frames_and_drops_a_pose_while_busy_unless_it_must_be_shown(world):
    frames = Frames()
    camera = CameraProcess(frames, PNG, 64, 48)
    try:
        assert camera.offer(scene_pose(world))
        assert camera.busy  # the child starts up and renders: one frame at a time
        assert camera.offer(scene_pose(world)) is False  # a tick's frame while busy: dropped
        world.step()
        assert camera.offer(scene_pose(world), must=True)  # a scene change: kept as the next frame
        world.step()
        assert camera.offer(scene_pose(world), must=True)  # ... replacing the one kept before
        assert camera.settle(60)
        assert len(frames.got) == 2 and camera.rendered == 2
        assert all(image.startswith(b"\x89PNG") for image in frames.got)
        assert camera.child_cpu_seconds > 0
    finally:
        camera.close()
    assert not camera.alive and camera.offer(scene_pose(world)) is False


def test_a_camera_process_that_dies_says_so_and_the_view_renders_in_the_run_loop(world, registry):
    from btuf_cli.live import LiveView

    live = LiveView(registry, paced=False).start()
    try:
        assert live.rendering_apart
        live.renderer._child.kill()
        live.renderer._reader.join(10)
        assert not live.rendering_apart and live.settle()
        live.show_world(world)
        assert live.frames == 1 and live.state.frame().startswith(b"\x89PNG")
    finally:
        live.close()
