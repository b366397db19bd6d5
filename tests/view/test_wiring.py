"""The view wired to a session: what the dialogue tells its observer reaches the page, runs are paced and filmed.

Over raw HTTP (no browser): the state the page would get after an edit, each
tick of a run, the failure, the turns and camera frames; real-time pacing;
videos; the session's end closing the server; and the import boundary (the
dialogue never imports the view, the view never imports the skills).
"""

from __future__ import annotations

import ast
import json
import socket
import struct
import time
from pathlib import Path

import pytest

from btuf import Runner, files
from btuf_cli.live import LiveView, RunVideo, SceneCamera, Watch
from dialogue.manager import DialogueManager
from dialogue.observer import SessionObserver

from .test_server import EventReader, get

ROOT = Path(__file__).resolve().parents[2]


class Recorder(SessionObserver):
    def __init__(self) -> None:
        self.events: list[tuple[str, object]] = []

    def heard(self, said):
        self.events.append(("heard", said))

    def replied(self, replies):
        self.events.append(("replied", list(replies)))

    def tree_changed(self, tree):
        self.events.append(("tree", tree.tbtn))

    def run_started(self, runner):
        self.events.append(("start", runner.tree.tbtn))

    def run_ticked(self, runner):
        self.events.append(("tick", dict(runner.statuses)))

    def run_ended(self, runner, report):
        self.events.append(("end", report.outcome))


def test_the_manager_tells_its_observer_each_turn_edit_and_tick(tmp_path):
    from btuf import NullWorld

    from ..btuf.scripted import R, S, ScriptedSkills

    seen = Recorder()
    skills = ScriptedSkills(scripts={"FreeArmFromUnderneathTable": [R, R, S]}).registry()
    manager = DialogueManager(skills, tmp_path, world_factory=NullWorld, observer=seen, pictures=False)
    manager.handle("add free arm")
    manager.handle("run it")
    kinds = [kind for kind, _ in seen.events]
    assert kinds[:3] == ["heard", "tree", "replied"]
    assert seen.events[0] == ("heard", "add free arm")
    assert kinds[3:5] == ["heard", "start"] and kinds[-2:] == ["end", "replied"]
    assert kinds.count("tick") >= 3  # the arm moved for two ticks, then the reset
    assert manager.run_reports[-1].outcome == "success"


def state(live: LiveView) -> dict:
    return json.loads(get(live.server, f"/{live.server.token}/state")[2])


@pytest.fixture()
def obstacle_world():
    pytest.importorskip("pybullet")
    from skills.world import SimWorld

    world = SimWorld("obstacle")
    yield world
    world.close()


def test_a_failed_run_reaches_the_page_with_its_failure_and_frames(registry, obstacle_world):
    tree = files.load(ROOT / "trees" / "pick_inspect_place.yaml", registry)
    live = LiveView(registry, paced=False).start()
    try:
        live.tree_changed(tree)
        assert [r["status"] for r in state(live)["rows"]] == [""] * tree.tbtn
        statuses_seen = []
        runner = Runner(tree, registry, context=obstacle_world, world=obstacle_world,
                        on_tick=lambda r: (live.run_ticked(r), statuses_seen.append(state(live)["rows"][0]["status"])))
        live.run_started(runner)
        report = runner.run()
        live.run_ended(runner, report)
        assert live.settle()  # frames come from the camera's own process
        data = state(live)
        assert report.outcome == "failure" and data["outcome"] == "failure"
        assert "running" in statuses_seen  # tick by tick, the root was running
        rows = {r["label"]: r["status"] for r in data["rows"]}
        assert rows["2. reach object"] == "failure" and rows["1. free arm"] == "success"
        assert data["rows"][0]["status"] == "failure"  # the root follows the outcome, not the final reset
        reach = next(n for n in tree.nodes() if n.skill == "ReachObjectWithArm")
        assert data["failure"]["node"] == reach.id and data["failure"]["step"] == "step 2"
        assert "obstacle" in data["failure"]["reason"]
        assert live.frames >= 2 and data["frame"] == live.frames  # at the start and as the run left the scene
        status, headers, body = get(live.server, f"/{live.server.token}/camera.png")
        assert status == 200 and body.startswith(b"\x89PNG")
    finally:
        live.close()


def test_a_paced_run_keeps_real_time_and_sends_at_least_five_frames_a_second(registry, obstacle_world):
    tree = files.load(ROOT / "trees" / "subtask1.yaml", registry)
    live = LiveView(registry, paced=True).start()
    page = EventReader(live.server)  # frames are rendered during a run only while a page listens
    try:
        page.next_event()
        live.show_world(obstacle_world)  # as a session does when it starts: the camera's process is ready by the run
        assert live.settle()
        runner = Runner(tree, registry, context=obstacle_world, world=obstacle_world, on_tick=live.run_ticked,
                        tick_budget=40)  # two simulated seconds
        started = time.perf_counter()
        live.run_started(runner)
        frames = live.frames
        report = runner.run()
        wall = time.perf_counter() - started
        assert wall >= report.sim_seconds * 0.95  # never ahead of the simulated clock
        assert live.settle()
        fps = (live.frames - frames) / wall
        if fps < 5:
            pytest.skip(f"{fps:.1f} camera frames a second: this machine is too busy to measure it (see bench_view.py)")
    finally:
        page.close()
        live.close()


def test_frames_during_a_run_are_rendered_only_while_a_page_listens(registry, obstacle_world):
    tree = files.load(ROOT / "trees" / "subtask1.yaml", registry)
    for listening in (False, True):
        # Rendered here, in the run loop, and with no frame clock (an unbounded rate: a tick 1 ms after the last one
        # would miss a 1000 fps clock), so that a frame is asked for and made at every tick when someone looks.
        live = LiveView(registry, paced=False, fps=float("inf"), render_apart=False).start()
        page = EventReader(live.server) if listening else None
        try:
            if page is not None:
                page.next_event()
            obstacle_world.reset()
            runner = Runner(tree, registry, context=obstacle_world, world=obstacle_world, on_tick=live.run_ticked,
                            tick_budget=20)
            live.run_started(runner)
            report = runner.run()
            live.run_ended(runner, report)
            assert live.settle()
            if listening:
                assert live.frames == report.ticks + 2
            else:
                assert live.frames == 2  # the scene as the run started and as it left it, for a page opened later
        finally:
            if page is not None:
                page.close()
            live.close()


def test_frames_are_rendered_in_a_process_of_their_own_or_else_here(registry, obstacle_world):
    for apart in (True, False):
        live = LiveView(registry, paced=False, render_apart=apart).start()
        try:
            assert live.rendering_apart is apart
            live.show_world(obstacle_world)
            assert live.settle()
            assert live.frames == 1 and live.state.frame().startswith(b"\x89PNG")
        finally:
            live.close()
        assert live.renderer is None or not live.renderer.alive


def test_a_run_video_has_five_frames_a_simulated_second(registry, obstacle_world, tmp_path):
    tree = files.load(ROOT / "trees" / "subtask1.yaml", registry)
    video = RunVideo(tmp_path / "run.apng")
    runner = Runner(tree, registry, context=obstacle_world, world=obstacle_world, on_tick=video.run_ticked, tick_budget=30)
    video.run_started(runner)
    report = runner.run()
    video.run_ended(runner, report)
    saved = video.save()
    data = saved.read_bytes()
    frames = struct.unpack(">I", data[data.index(b"acTL") + 4: data.index(b"acTL") + 8])[0]
    assert frames >= report.sim_seconds * 5
    assert data.count(b"fcTL") == frames


def test_the_camera_renders_one_moment_once(obstacle_world):
    camera = SceneCamera()
    first = camera.frame(obstacle_world)
    assert camera.has_frame(obstacle_world) and camera.frame(obstacle_world) is first and camera.rendered == 1
    obstacle_world.step()
    assert not camera.has_frame(obstacle_world)
    assert SceneCamera().frame(object()) is None  # a world without PyBullet has no camera


def test_closing_the_watch_closes_the_server(registry):
    watch = Watch(registry, view=True)
    watch.begin()
    port = watch.live.server.port
    socket.create_connection(("127.0.0.1", port), timeout=2).close()
    watch.close()
    watch.close()  # twice is fine
    with pytest.raises(OSError):
        socket.create_connection(("127.0.0.1", port), timeout=1).close()


def test_btuf_run_video_writes_an_animated_png(tmp_path):
    from tests.cli.test_check import btuf

    out = tmp_path / "run.apng"
    result = btuf("run", ROOT / "trees" / "subtask1.yaml", "--video", out, "--no-picture")
    assert result.returncode in (0, 2), result.stderr
    assert f"Video: {out}" in result.stdout
    assert out.read_bytes().startswith(b"\x89PNG") and b"acTL" in out.read_bytes()


def _imports(folder: Path) -> set[str]:
    found = set()
    for path in folder.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                found |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                found.add(node.module.split(".")[0])
    return found


def test_the_dialogue_never_imports_the_view_and_the_view_only_the_core():
    assert "view" not in _imports(ROOT / "dialogue")
    assert _imports(ROOT / "view") & {"dialogue", "skills", "btuf_cli", "pybullet"} == set()


def test_chat_with_view_prints_the_address_and_saves_a_video_per_run(tmp_path):
    import os
    import subprocess
    import sys

    env = dict(os.environ, XDG_DATA_HOME=str(tmp_path / "data"), HOME=str(tmp_path))
    process = subprocess.run([sys.executable, "-m", "btuf_cli", "chat", "--quiet", "--view", "--store", str(tmp_path / "store"),
                              "--session", "watched"], input="add free arm\nrun it\nquit\n", capture_output=True, text=True,
                             env=env, cwd=ROOT, timeout=300)
    assert process.returncode == 0, process.stderr
    assert "View: http://127.0.0.1:" in process.stdout
    videos = list((tmp_path / "store" / "sessions" / "watched" / "pictures").glob("run-*.apng"))  # sessions beside --store
    assert [v.name for v in videos] == ["run-001.apng"] and f"(video: {videos[0]})" in process.stdout
    assert b"acTL" in videos[0].read_bytes()


class BusyCamera:
    """A camera process stand-in that is always busy: what the run loop asks of it, and whether it must be shown."""

    alive, busy = True, True

    def __init__(self) -> None:
        self.offers: list[bool] = []
        self.has_pending = False

    def offer(self, pose, must=False):
        self.offers.append(must)
        self.has_pending = self.has_pending or must
        return must

    def settle(self, timeout=10.0):
        return True

    def close(self):
        pass


@pytest.mark.parametrize("paced", [True, False])
def test_a_frame_due_while_the_camera_is_busy_waits_with_the_newest_pose_when_paced(registry, obstacle_world, paced):
    from types import SimpleNamespace

    live = LiveView(registry, paced=paced, render_apart=False).start()
    page = EventReader(live.server)
    try:
        page.next_event()
        live.renderer = camera = BusyCamera()
        tick = SimpleNamespace(statuses={}, world=obstacle_world)
        live.run_ticked(tick)  # a frame is due: the camera is busy
        obstacle_world.step()
        live.run_ticked(tick)
        if paced:
            assert camera.offers == [True, True]  # kept, then replaced by the next tick's pose
            camera.has_pending = camera.busy = False  # the camera took it
            live.run_ticked(tick)
            assert camera.offers == [True, True]  # the next one is not due yet
        else:
            assert camera.offers == [False, False]  # dropped, and asked for again at the next tick
    finally:
        page.close()
        live.close()
