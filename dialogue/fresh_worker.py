"""The worker of `runs.FreshCheck`: the second, headless world and the checks run in it.

PyBullet keeps Python's interpreter lock while it steps, so a check on a
thread only takes turns with the visible run and adds its whole time to the
reply. The simulated arm (`runs.SimWorlds`) is therefore checked in a
worker process of its own (`ProcessWorker`: a plain Python started with
this module's `serve`, jobs and replies as JSON lines over two pipes: no
pickle, so nothing but a tree, a scenario and a report crosses), which runs
on the other core; any other world (the tests' scripted ones) on a thread
(`ThreadWorker`). Both run the same jobs below, one at a time, in order.
"""

from __future__ import annotations

import atexit
import functools
import itertools
import os
import json
import queue
import signal
import subprocess
import sys
import threading
from dataclasses import asdict
from concurrent.futures import BrokenExecutor, Future, ThreadPoolExecutor
from typing import Any, Callable

from btuf import RunReport, Runner
from btuf.files import tree_from_dict, tree_to_dict
from btuf.model import Tree
from btuf.registry import SkillRegistry

__all__ = ["ThreadWorker", "ProcessWorker", "serve"]


class _Halt:
    """The number of the last check to stop: a check numbered at or below it stops between two ticks."""

    def __init__(self) -> None:
        self.value = 0


# -- the jobs (in the worker thread, or the worker process's main thread) ---------------------

_here = threading.local()  # the worker's state: one worker thread (or process) per FreshCheck


class _State:
    def __init__(self, factory: Callable[[], Any], registry: SkillRegistry, halt: _Halt) -> None:
        self.factory, self.registry, self.halt = factory, registry, halt
        self.world: Any = None
        self.used = False  # the world has run since it was built or reset


def begin(factory: Callable[[], Any], registry: SkillRegistry | None, halt: _Halt) -> None:
    """The worker's start; in a process (`registry` None) the skill library is loaded there."""
    if registry is None:
        from skills import load_registry

        registry = load_registry()
    _here.state = _State(factory, registry, halt)


def ready() -> None:
    """The world built, or put back to the scenario's start if a check has moved it."""
    state = _here.state
    if state.world is None:
        state.world, state.used = state.factory(), False
    elif state.used:
        state.world.reset()
        state.used = False


def check(tree: Tree, number: int) -> RunReport:
    """Run `tree` from the start; it stops between two ticks once check `number` is to stop."""
    state = _here.state
    ready()
    state.used = True

    def each_tick(runner: Runner) -> None:
        if number <= state.halt.value:
            runner.stop()

    return Runner(tree, state.registry, context=state.world, world=state.world, on_tick=each_tick).run()


def close_world() -> None:
    state = _here.state
    if state.world is not None and hasattr(state.world, "close"):
        state.world.close()
    state.world = None


JOBS: dict[str, Callable[..., Any]] = {"ready": ready, "check": check}


# -- the two workers ------------------------------------------------------------------------

class ThreadWorker:
    """The jobs on one thread of this process."""

    def __init__(self, factory: Callable[[], Any], registry: SkillRegistry) -> None:
        self._halt = _Halt()
        self._pool = ThreadPoolExecutor(1, thread_name_prefix="btuf-fresh", initializer=begin,
                                        initargs=(factory, registry, self._halt))
        self.numbers = itertools.count(1)  # of the checks, for `halt`

    def submit(self, job: str, *args: Any) -> Future:
        return self._pool.submit(JOBS[job], *args)

    def halt(self, number: int) -> None:
        self._halt.value = max(self._halt.value, number)

    def shutdown(self) -> None:
        self._pool.shutdown(wait=True)

    def release(self) -> None:
        """Done with: its world is closed with it."""
        try:
            self._pool.submit(close_world)
        except RuntimeError:  # already shut down
            pass
        self.shutdown()


class ProcessWorker:
    """The jobs in a Python process of their own; its output and errors never reach the person's terminal.

    Starting one (a Python importing PyBullet and the skills) takes longer
    than a check, so a session done with it gives it back (`release`) and
    the next session on the same scenario and seed in this process takes it
    (`take`), its world already built: replays, the demo and the tests run
    many sessions one after another.
    """

    _idle: dict[Any, list["ProcessWorker"]] = {}
    _idle_lock = threading.Lock()
    KEEP_IDLE = 2  # workers kept for later sessions, at most (each holds a PyBullet world)

    @classmethod
    def take(cls, factory: Callable[[], Any]) -> "ProcessWorker":
        with cls._idle_lock:
            idle = cls._idle.get(factory, [])
            while idle:
                worker = idle.pop()
                if not worker._broken and worker._process.poll() is None:
                    return worker
                worker.shutdown()
        return cls(factory)

    def release(self) -> None:
        """Kept for the next session on the same world, unless enough are kept (then it ends)."""
        with ProcessWorker._idle_lock:
            idle = [w for workers in ProcessWorker._idle.values() for w in workers]
            if not self._broken and self._process.poll() is None and len(idle) < self.KEEP_IDLE:
                if not ProcessWorker._idle:
                    atexit.register(ProcessWorker._end_idle)
                ProcessWorker._idle.setdefault(self._factory, []).append(self)
                return
        self.shutdown()

    @classmethod
    def _end_idle(cls) -> None:
        with cls._idle_lock:
            workers = [w for idle in cls._idle.values() for w in idle]
            cls._idle.clear()
        for worker in workers:
            worker.shutdown()

    def __init__(self, factory: Callable[[], Any]) -> None:
        self._factory = factory
        self.numbers = itertools.count(1)  # of the checks, for `halt`: shared by the sessions that use this worker
        boot = f"import sys; sys.path[:0] = {sys.path!r}; from dialogue.fresh_worker import serve; serve()"
        self._process = subprocess.Popen([sys.executable, "-c", boot], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                         stderr=subprocess.DEVNULL, start_new_session=True)  # Ctrl-C is the chat's
        self._lock = threading.Lock()
        self._waiting: dict[int, Future] = {}
        self._ids = itertools.count(1)
        self._broken = False
        self._send(["begin", asdict(factory)])  # a runs.SimWorlds: its scenario, seed and window
        self._reader = threading.Thread(target=self._read, daemon=True, name="btuf-fresh-replies")
        self._reader.start()

    def submit(self, job: str, *args: Any) -> Future:
        future: Future = Future()
        with self._lock:
            if self._broken:
                raise BrokenExecutor("the check's worker process has stopped")
            number = next(self._ids)
            self._waiting[number] = future
            self._send(["job", number, job, _encode(job, args)])
        return future

    def halt(self, number: int) -> None:
        with self._lock:
            if not self._broken:
                self._send(["halt", number])

    def shutdown(self) -> None:
        with self._lock:
            if self._process.stdin is not None and not self._process.stdin.closed:
                try:
                    self._process.stdin.close()  # the worker finishes its jobs and ends
                except OSError:
                    pass
        try:
            self._process.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self._process.kill()
            self._process.wait()
        self._reader.join()
        self._process.stdout.close()

    def _send(self, message: list) -> None:
        try:
            self._process.stdin.write(json.dumps(message).encode() + b"\n")
            self._process.stdin.flush()
        except (OSError, ValueError):  # the worker has gone: its jobs fail, said as no proof
            self._broken = True

    def _read(self) -> None:
        while True:
            try:
                number, job, ok, value = json.loads(self._process.stdout.readline())
            except Exception:  # the worker ended (or died): whatever still waits fails
                break
            with self._lock:
                future = self._waiting.pop(number, None)
            if future is not None and future.set_running_or_notify_cancel():
                future.set_result(_decode(job, value)) if ok else future.set_exception(RuntimeError(value))
        with self._lock:
            self._broken = True
            waiting, self._waiting = list(self._waiting.values()), {}
        for future in waiting:
            if future.set_running_or_notify_cancel():
                future.set_exception(BrokenExecutor("the check's worker process has stopped"))


def serve() -> None:
    """The worker process: jobs from stdin, in order; replies on what was stdout (now /dev/null, for C output)."""
    replies = os.fdopen(os.dup(1), "wb")
    with open(os.devnull, "wb") as devnull:
        os.dup2(devnull.fileno(), 1)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    inbox = sys.stdin.buffer
    halt = _Halt()
    jobs: queue.Queue = queue.Queue()

    def read() -> None:  # a halt is read while a check runs; jobs wait their turn
        while True:
            try:
                message = json.loads(inbox.readline())
            except Exception:
                jobs.put(None)
                return
            if message[0] == "halt":
                halt.value = max(halt.value, message[1])
            else:
                jobs.put(message)

    threading.Thread(target=read, daemon=True).start()
    while (message := jobs.get()) is not None:
        if message[0] == "begin":
            from skills.world import SimWorld

            scene = message[1]  # what runs.SimWorlds holds
            begin(functools.partial(SimWorld, scene["scenario"], seed=scene["seed"], gui=scene["gui"]), None, halt)
            continue
        _, number, job, args = message
        try:
            reply = [number, job, True, _result(job, JOBS[job](*_decoded(job, args)))]
        except Exception as error:  # sent back as the check's error: the conversation says it has no proof
            reply = [number, job, False, str(error) or type(error).__name__]
        replies.write(json.dumps(reply).encode() + b"\n")
        replies.flush()
    close_world()


# -- what crosses the pipes: JSON of trees and reports, nothing else ----------------------------

def _encode(job: str, args: tuple) -> list:
    return [tree_to_dict(args[0]), args[1]] if job == "check" else list(args)


def _decoded(job: str, args: list) -> list:
    return [tree_from_dict(args[0], _here.state.registry), args[1]] if job == "check" else args


def _result(job: str, value: Any) -> Any:
    return asdict(value) if job == "check" else None  # not to_json: its rounding would change the report


def _decode(job: str, value: Any) -> Any:
    return RunReport(**value) if job == "check" else value
