"""The live view and run videos, wired to a session: the observers `--view` and `--video` pass in.

`LiveView` serves the page (`view.LiveServer`) and pushes into its state
what the session tells it (`dialogue.observer`): each turn, the tree after
every edit, each node's status tick by tick, the last failure, and camera
frames of the arm. Frames are rendered by a child process
(`skills.camera.CameraProcess`): the run loop only hands it the scene's
pose, so the camera never slows the simulation to its own frame rate, with
`--fast` as when paced. During a run a frame is asked for at most `fps`
times a second of wall time, and only while a page is open; one is always
shown at a run's start and end and after a scene change. If the child
cannot run, frames are rendered here in the run loop, less often with
`--fast`. With `paced`, each tick waits until the wall clock has caught up
with the simulated one, so the arm moves in real time on the page.
`RunVideo` keeps frames at `fps` a second of *simulated* time and writes
them as one animated PNG.

This module is where the command line meets the view: the dialogue never
imports `view`, and `view` never imports the skills. It runs a little over
350 lines because the pacing, the frame clock and the video share one run
loop's state; splitting them would pass that state between modules.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import IO, Any, Callable, Sequence

from btuf import RunReport, Runner, write_regular_file
from btuf.guided import addresses
from btuf.model import Tree
from btuf.registry import SkillRegistry
from dialogue.observer import SessionObserver

__all__ = ["SceneCamera", "LiveView", "RunVideo", "Watch", "VIEW_FPS", "VIDEO_FPS", "add_view_options",
           "announce_view", "wait_for_enter"]

VIEW_FPS = 6.0  # camera frames a second of wall time on the page (the issue asks at least 5)
FAST_VIEW_FPS = 2.0  # with --fast and no camera process: each frame (~20 ms of CPU) then stops the run loop
VIDEO_FPS = 5.0  # frames a second of simulated time in a run's video


class SceneCamera:
    """One camera for the page and the video: a frame of one moment is rendered once."""

    def __init__(self, width: int = 320, height: int = 240) -> None:
        self.width, self.height = width, height
        self._camera = None
        self._last: tuple[tuple[int, float], Any] | None = None
        self.rendered = 0

    def has_frame(self, world: Any) -> bool:
        """A frame of this very moment was rendered already (for the video, say): showing it costs nothing."""
        return self._last is not None and hasattr(world, "client") and self._last[0] == (id(world), round(world.sim_seconds, 6))

    def frame(self, world: Any):
        """The scene now (H×W×3), or None when the world has no camera (a world without PyBullet)."""
        if not hasattr(world, "client"):
            return None
        key = (id(world), round(world.sim_seconds, 6))
        if self._last is not None and self._last[0] == key:
            return self._last[1]
        if self._camera is None:
            from skills.camera import Camera

            self._camera = Camera(self.width, self.height)
        image = self._camera.frame(world)
        self.rendered += 1
        self._last = (key, image)
        return image

    def close(self) -> None:
        """Let the render-only copy of the scene go (a second PyBullet client), if one was made."""
        if self._camera is not None:
            self._camera.close()
            self._camera = None


class LiveView(SessionObserver):
    """The page of one session, served on 127.0.0.1 from `start()` until `close()`.

    `render_apart=False` renders frames in the run loop's thread instead of a child process.
    """

    def __init__(self, registry: SkillRegistry, *, paced: bool = True, fps: float | None = None,
                 camera: SceneCamera | None = None, title: str = "BTUF", port: int = 0, render_apart: bool = True) -> None:
        from view import LiveServer, LiveState

        self.state = LiveState(registry, title=title)
        self.server = LiveServer(self.state, port=port)
        self.paced = paced
        self._fps = fps
        self.camera = camera or SceneCamera()
        self.render_apart = render_apart
        self.renderer = None  # the camera's child process, from start()
        self.frames = 0  # camera frames that reached the page
        self.frame_cpu_seconds = 0.0  # the run loop's CPU time spent on frames (the pose, or render and encode)
        self._next_frame = 0.0
        self._clock: tuple[float, float] | None = None  # (wall, simulated) seconds when the run started

    @property
    def url(self) -> str:
        return self.server.url

    @property
    def fps(self) -> float:
        """Frames asked for a second of wall time during a run."""
        if self._fps:
            return self._fps
        return VIEW_FPS if self.paced or self.rendering_apart else FAST_VIEW_FPS

    @property
    def rendering_apart(self) -> bool:
        return self.renderer is not None and self.renderer.alive

    def start(self) -> "LiveView":
        self.server.start()
        if self.render_apart and self.renderer is None:
            try:
                from skills.camera import CameraProcess

                self.renderer = CameraProcess(self._arrived, "view.png:encode_frame", self.camera.width, self.camera.height)
            except (ImportError, OSError):  # no PyBullet, or no process to be had: render here
                self.renderer = None
        return self

    def settle(self, timeout: float = 10.0) -> bool:
        """Wait until every frame asked for is on the page (tests, benchmarks); False on timeout."""
        return self.renderer.settle(timeout) if self.rendering_apart else True

    def close(self) -> None:
        """Stop serving: open pages see the stream end and retry on their own."""
        if self.renderer is not None:
            self.renderer.close()
        self.server.stop()

    # -- what the session tells it ---------------------------------------------------

    def heard(self, said: str) -> None:
        self.state.say("you", said)

    def replied(self, replies: Sequence[str]) -> None:
        for reply in replies:
            self.state.say("robot", reply)

    def say(self, line: str) -> None:
        """A line the robot says outside a turn (narration during a run)."""
        self.state.say("robot", line)

    def tree_changed(self, tree: Tree) -> None:
        self.state.show_tree(tree)

    def run_started(self, runner: Runner) -> None:
        self.state.show_tree(runner.tree)
        self.state.clear_failure()
        self._clock = (time.perf_counter(), getattr(runner.world, "sim_seconds", 0.0))
        self._send_frame(runner.world, must=True)
        self._next_frame = time.perf_counter() + 1.0 / self.fps

    def run_ticked(self, runner: Runner) -> None:
        self.state.show_statuses(runner.statuses)
        if self.paced and self._clock is not None:
            wall0, sim0 = self._clock
            ahead = (getattr(runner.world, "sim_seconds", 0.0) - sim0) - (time.perf_counter() - wall0)
            if ahead > 0:
                time.sleep(min(ahead, 1.0))
        if not self.server.watchers:  # no page open: no frames during the run, the one at its end will do
            return
        # By the wall clock, from when the frame was asked for (not when it came): a steady rate.
        now = time.perf_counter()
        if self.paced and self.rendering_apart and self.renderer.has_pending:
            self._send_frame(runner.world, must=True)  # the frame waiting for the camera: this tick's newer pose
        elif now >= self._next_frame:
            # Paced, a frame due while the camera is busy waits for it (no wait for a tick after it is free).
            # With --fast, ticks come too quickly to bother: the frame is dropped and asked for again.
            if self._send_frame(runner.world, must=self.paced):
                period = 1.0 / self.fps  # the rate kept when a tick comes late, never two frames back to back
                self._next_frame = max(self._next_frame + period, now + period / 2)

    def run_ended(self, runner: Runner, report: RunReport) -> None:
        self.state.show_statuses(report.statuses, report.outcome)
        if report.outcome == "failure":
            names = {address: node for node, address in addresses(runner.tree).items()}
            self.state.show_failure(names.get(report.failed_node or ""), report.failed_node or "the task",
                                    report.reason or "")
        self._clock = None
        self._send_frame(runner.world, must=True)  # the scene as the run left it

    def scene_changed(self, world: Any) -> None:
        self._send_frame(world, must=True)

    def show_world(self, world: Any) -> None:
        """A frame of the scene now (at the start of a session, say)."""
        self._send_frame(world, must=True)

    def _send_frame(self, world: Any, must: bool = False) -> bool:
        """Ask for a frame of the scene now; False when none will come of it (the child is busy, or no camera)."""
        if not hasattr(world, "client"):
            return False
        started = time.thread_time()  # the run loop's own CPU time, not the server's threads'
        try:
            if self.rendering_apart:
                from skills.camera import scene_pose

                return self.renderer.offer(scene_pose(world), must)
            image = self.camera.frame(world)
            if image is None:
                return False
            from view import encode_frame

            self._arrived(encode_frame(image))
            return True
        finally:
            self.frame_cpu_seconds += time.thread_time() - started

    def _arrived(self, png: bytes) -> None:
        self.state.show_frame(png)
        self.frames += 1


class RunVideo(SessionObserver):
    """A run (or several) as an animated PNG: one frame every 1/`fps` s of simulated time.

    `path_for(number)` names the file of run `number` when each run gets its
    own (the chat); without it, every run goes into one video saved by `save`.
    """

    def __init__(self, path: str | Path | None = None, *, fps: float = VIDEO_FPS, camera: SceneCamera | None = None,
                 path_for: Callable[[int], Path] | None = None, on_saved: Callable[[Path], None] | None = None) -> None:
        from view import AnimatedPNG

        self._new = lambda: AnimatedPNG(fps)
        self.video = self._new()
        self.path = Path(path) if path is not None else None
        self.path_for = path_for
        self.on_saved = on_saved
        self.fps = fps
        self.camera = camera or SceneCamera()
        self.runs = 0
        self._next = 0.0

    def run_started(self, runner: Runner) -> None:
        self.runs += 1
        self._next = getattr(runner.world, "sim_seconds", 0.0)
        self._take(runner.world)

    def run_ticked(self, runner: Runner) -> None:
        self._take(runner.world)

    def run_ended(self, runner: Runner, report: RunReport) -> None:
        image = self.camera.frame(runner.world)
        if image is not None:
            self.video.add(image)  # the last moment, whatever the clock says
        if self.path_for is not None:
            self.save(self.path_for(self.runs))
            self.video = self._new()

    def _take(self, world: Any) -> None:
        now = getattr(world, "sim_seconds", 0.0)
        if now + 1e-9 < self._next:
            return
        image = self.camera.frame(world)
        if image is None:
            return
        self.video.add(image)
        self._next = now + 1.0 / self.fps

    def save(self, path: str | Path | None = None) -> Path | None:
        """Write the frames so far (nothing when there are none); the file written."""
        target = Path(path) if path is not None else self.path
        if target is None or len(self.video) == 0:
            return None
        write_regular_file(target, self.video.to_bytes())
        if self.on_saved is not None:
            self.on_saved(target)
        return target


def add_view_options(parser: argparse.ArgumentParser) -> None:
    """--view and --fast, the same on every command that has them."""
    parser.add_argument("--view", action="store_true",
                        help="show the tree, the run and the arm live in a browser (a page on 127.0.0.1)")
    parser.add_argument("--fast", action="store_true", help="with --view: run as fast as the machine can, not in real time")


def announce_view(live: LiveView, out: IO[str] = sys.stdout) -> None:
    """The page's address, token included, on a line of its own (tests read it from there)."""
    print(f"View: {live.url}", file=out, flush=True)
    print("  (open it in a browser on this machine; it is served to 127.0.0.1 only)", file=out, flush=True)


def wait_for_enter(prompt: str, out: IO[str] = sys.stdout) -> None:
    """Wait for a line on standard input, so a page can be opened first; at once when there is none to read."""
    if sys.stdin is None or sys.stdin.closed:
        return
    print(prompt, file=out, flush=True)
    try:
        sys.stdin.readline()
    except (OSError, ValueError):
        pass


class Watch:
    """What `--view` (and the chat's videos) add to a session, built from the command's arguments.

    `observer` goes into `SessionOptions`; `narrating(say)` makes the robot's
    narration reach the page too; `begin` prints the address and waits for
    Enter, `end` waits again and closes the server.
    """

    def __init__(self, registry: SkillRegistry, *, view: bool, fast: bool = False, videos: Path | None = None,
                 title: str = "BTUF", out: IO[str] = sys.stdout) -> None:
        self.out = out
        camera = SceneCamera()
        self.video = None
        if videos is not None:  # one animated PNG per run, in this folder
            self.video = RunVideo(camera=camera, path_for=lambda n: Path(videos) / f"run-{n:03d}.apng",
                                  on_saved=lambda path: print(f"  (video: {path})", file=out, flush=True))
        self.camera = camera
        self.live = LiveView(registry, paced=not fast, camera=camera, title=title) if view else None
        self._closed = False
        self.observer: SessionObserver | None = None
        if self.video is not None or self.live is not None:
            from dialogue.observer import Observers

            # the video first: with no camera process, the page reuses the frame the video just rendered
            self.observer = Observers(self.video, self.live)

    @classmethod
    def from_args(cls, args: argparse.Namespace, registry: SkillRegistry, *, videos: Path | None = None,
                  out: IO[str] = sys.stdout) -> "Watch":
        return cls(registry, view=getattr(args, "view", False), fast=getattr(args, "fast", False), videos=videos, out=out)

    def narrating(self, say: Callable[[str], None] | None) -> Callable[[str], None] | None:
        if self.live is None:
            return say
        live = self.live

        def both(line: str) -> None:
            if say is not None:
                say(line)
            live.say(line)

        return both

    def begin(self, tree: Tree | None = None, prompt: str | None = None) -> None:
        if self.live is None:
            return
        self.live.start()
        if tree is not None:
            self.live.tree_changed(tree)
        announce_view(self.live, self.out)
        if prompt:
            wait_for_enter(prompt, self.out)

    def end(self, prompt: str | None = None) -> None:
        """The session is over: wait for Enter (so the page can be read), then close."""
        if self.live is not None and not self._closed and prompt:
            wait_for_enter(prompt, self.out)
        self.close()

    def close(self) -> None:
        """Stop serving (once; safe to call again), and let the camera go."""
        if self.live is not None and not self._closed:
            self._closed = True
            self.live.close()
        self.camera.close()
