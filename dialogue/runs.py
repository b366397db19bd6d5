"""Running the tree for the dialogue: the narrated run, the check from a fresh scene, what is said after, where to teach.

The dialogue manager owns when to run and what state follows; this module
owns how a run is watched (each action announced once as it starts, a stop
asked for between ticks), the worlds a session runs in and what is known
of each tree from the scenario's start (`Scene`), the proof from a fresh
scene (`FreshCheck`, its worker in `dialogue.fresh_worker`), and the words
of an outcome, so all can be read and tested without a session.
"""

from __future__ import annotations

from concurrent.futures import BrokenExecutor, Future
from dataclasses import dataclass
from typing import Any, Callable

from btuf import RunReport, Runner
from btuf.guided import addresses, all_steps, behaviours, plural
from btuf.model import Kind, Tree, find_path
from btuf.registry import SkillRegistry

__all__ = ["narrated_runner", "outcome_reply", "fresh_reply", "step_to_teach_before", "FreshCheck", "Scene", "SimWorlds",
           "with_fresh"]


def narrated_runner(tree: Tree, registry: SkillRegistry, world: Any, narrate: Callable[[str], None],
                    should_stop: Callable[[], bool], on_tick: Callable[[Runner], None] | None = None) -> Runner:
    """A runner for `tree` that says each action as it starts, and stops between ticks when asked to.

    `on_tick(runner)` is called after each tick too (the session's observer)."""
    names = addresses(tree)
    announced: set[str] = set()

    def each_tick(runner: Runner) -> None:
        for node_id, status in runner.statuses.items():
            node = runner.model[node_id]
            if status != "not ticked" and node.kind is Kind.ACTION and node_id not in announced:
                announced.add(node_id)
                if names.get(node_id, "").endswith("reset"):
                    continue  # the resets are the tree's own, not taught steps: said after a failure they confuse
                narrate(f"{names.get(node_id, node_id).capitalize()}: {registry.name(node.skill)}.")
        if on_tick is not None:
            on_tick(runner)
        if should_stop():
            runner.stop()

    return Runner(tree, registry, context=world, world=world, on_tick=each_tick)


def outcome_reply(report: RunReport) -> str:
    """What the robot says when a run ends; a failure asks for help.

    A success that fails from the scenario's start (`fresh_outcome`) is not
    "Done": it says that the world made it work, and asks for help with
    the step that fails from the start.
    """
    timing = f"{report.sim_seconds:.1f} s on the arm, {plural(report.collisions, 'collision')}"
    if report.outcome == "success":
        via = "" if report.behaviour in (None, "main") else f", through {report.behaviour}"
        ran = [s for s in report.executed if s != "Idler"]
        if report.fresh_outcome == "failure":
            return fresh_reply(report, f"{plural(len(ran), 'step')} ran{via}, {timing}")
        proven = " Proven from the start: it also succeeds in a fresh scene." if report.fresh_outcome == "success" else ""
        if not ran:
            return f"Done: the task was already done{via}, so only the reset ran ({timing}).{proven}"
        return f"Done: the task succeeded{via} ({plural(len(ran), 'step')} ran, {timing}).{proven}"
    if report.outcome == "stopped":
        return "Stopped. The arm is holding still."
    where = f"{report.failed_node.capitalize()} failed. " if report.failed_node else ""
    return f"{where}{report.reason} How should I handle this?"


def fresh_reply(report: RunReport, detail: str) -> str:
    """A success only because the world had changed: where it fails from the start, and a request for help."""
    where = f"{report.fresh_failed_node} fails" if report.fresh_failed_node else "it fails"
    why = f" {report.fresh_reason}" if report.fresh_reason else ""
    return (f"It worked this time because the world had already changed ({detail}). "
            f"From the start, {where}.{why} How should I handle this?")


def with_fresh(report: RunReport, fresh: RunReport | None) -> RunReport:
    """`report` with the fresh run's outcome, failed step and reason (a stopped or missing check says nothing)."""
    if fresh is not None and fresh.outcome in ("success", "failure"):
        report.fresh_outcome = fresh.outcome
        report.fresh_failed_node = fresh.failed_node if fresh.outcome == "failure" else None
        report.fresh_reason = fresh.reason if fresh.outcome == "failure" else None
    return report


@dataclass(frozen=True)
class SimWorlds:
    """Opens the simulated arm's world for a scenario and seed (PyBullet is loaded only when it is called).

    A value, not a closure, so that it crosses as JSON: `FreshCheck` sends it
    to the process that owns the second world."""

    scenario: str = "base"
    seed: int = 0
    gui: bool = False

    def __call__(self) -> Any:
        from skills.world import SimWorld

        return SimWorld(self.scenario, seed=self.seed, gui=self.gui)


class FreshCheck:
    """The tree run from the scenario's start in a second, headless world, beside the visible run.

    One worker owns the second world: `warm` starts it ahead (beside the
    first run, which is from the start and needs no check), `prepare` builds
    the world once a run has failed (a fix and a check are coming; a session
    whose runs all succeed from the start builds none), each check runs
    there and the world is put back to the start right after, while the
    conversation goes on. The run uses the same skills, seed and collision
    accounting as the visible one, and nothing of it is narrated.
    Cancelling a check's future, or `stop`, ends it between two ticks. The
    simulated arm is checked in a process of its own, on the other core
    (see `dialogue.fresh_worker`).
    """

    def __init__(self, world_factory: Callable[[], Any], registry: SkillRegistry) -> None:
        self._factory = world_factory
        self._registry = registry
        self._worker: Any = None  # started by the first use
        self._last = 0  # the number of the last check this session started (its worker numbers them)
        self._closed = False

    def _started(self) -> Any:
        if self._worker is None:
            from . import fresh_worker

            self._worker = (fresh_worker.ProcessWorker.take(self._factory) if isinstance(self._factory, SimWorlds)
                            else fresh_worker.ThreadWorker(self._factory, self._registry))
        return self._worker

    def warm(self) -> None:
        """Start the worker now (idempotent): a worker process takes a while to import PyBullet and the skills.

        The world itself is built later (`prepare`, or the first check), so a session that never needs one builds none."""
        if not self._closed:
            try:
                self._started()
            except OSError:  # no process could be started (no fds, fork refused): the checks will say there is no proof
                pass

    def prepare(self) -> None:
        """Build the second world now, in the background: a failed run asks for a fix, and the fix's
        "try again" then runs from a changed world, which is checked from the start."""
        self._later("ready")

    def start(self, tree: Tree) -> "Future[RunReport]":
        """Run `tree` from the scenario's start; the future gives its report (or the error that stopped it).

        Cancelling the future stops that check between two ticks (or before it starts).
        """
        try:
            worker = self._started()
            number = self._last = next(worker.numbers)
            future = worker.submit("check", tree, number)
        except (BrokenExecutor, RuntimeError, OSError) as error:  # a worker that died or never started: no proof, said so
            future = Future()
            future.set_exception(error)
            return future
        future.add_done_callback(lambda f: self._later("ready"))  # back to the start meanwhile
        original = future.cancel

        def cancel() -> bool:
            self._worker.halt(number)
            return original()

        future.cancel = cancel  # type: ignore[method-assign]
        return future

    def stop(self) -> None:
        """Stop every check that has not finished."""
        if self._worker is not None:
            self._worker.halt(self._last)

    def close(self) -> None:
        """Stop any check, and give the worker up (a worker process may be kept for the next session)."""
        if self._closed:
            return
        self._closed = True
        if self._worker is None:
            return
        self.stop()
        self._worker.release()

    def _later(self, job: str) -> None:
        try:
            if not self._closed:
                self._started().submit(job)
        except (BrokenExecutor, RuntimeError, OSError):  # closed meanwhile, or no worker: nothing more to get ready
            pass


KNOWN_TREES = 32  # trees whose outcome from the start is remembered: more than a session goes back and forth between


class Scene:
    """The worlds a session runs its tree in, and what is known of each tree from the scenario's start.

    The visible world is opened by the first run and moved by every run
    (`changed`) until it is reset. A run from the start is its own proof;
    a run from a changed world is checked from the start beside it
    (`FreshCheck`), unless that tree's outcome from the start is already
    known: a simulated run from the start is deterministic (same scenario
    and seed), so it is known once the tree ran or was checked there.
    """

    def __init__(self, registry: SkillRegistry, world_factory: Callable[[], Any] | None,
                 fresh_world_factory: Callable[[], Any] | None = None, *, warm: bool = False) -> None:
        self.registry = registry
        self.factory = world_factory
        self.world: Any = None  # the world the visible runs move (None until the first run)
        self.changed = False  # a run has moved the world since it was built or reset
        self.running: Runner | None = None
        self._fresh = FreshCheck(fresh_world_factory, registry) if fresh_world_factory is not None else None
        if self._fresh is not None and warm:
            self._fresh.warm()  # its worker starts now, so it is ready before the first success can need it
        self._from_start: dict[Tree, RunReport] = {}  # trees whose run from the start is known, and how it went
        self._checking: tuple[Tree, Future] | None = None  # a check from the start going on in the background

    def known(self, tree: Tree) -> RunReport | None:
        """How `tree` runs from the scenario's start, when that is known."""
        return self._from_start.get(tree)

    def run(self, tree: Tree, narrate: Callable[[str], None], should_stop: Callable[[], bool],
            observer: Any) -> tuple[RunReport, RunReport | None]:
        """Run `tree` in the visible world; returns its report (with the fresh outcome of a success from a changed
        world) and the run from the start it was checked against (None when there was none)."""
        if self.world is None:
            self.world, self.changed = self.factory(), False
        from_start = not self.changed
        known = self._from_start.get(tree) if self._fresh is not None else None
        fresh = self._check(tree) if not from_start and known is None else None
        runner = self.running = narrated_runner(tree, self.registry, self.world, narrate, should_stop,
                                                on_tick=observer.run_ticked)
        observer.run_started(runner)
        try:
            report = runner.run()
        finally:
            self.running = None
        observer.run_ended(runner, report)
        self.changed = self.changed or report.ticks > 0
        checked = self._result(fresh, report) if fresh is not None else known if not from_start else None
        self._checking = None
        if report.outcome == "success" and not from_start:
            with_fresh(report, checked)
        if from_start and report.outcome in ("success", "failure") and self._fresh is not None:
            self._know(tree, report)
        elif fresh is not None and checked is not None and checked.outcome in ("success", "failure"):
            self._know(tree, checked)
        return report, checked

    def check_ahead(self, tree: Tree) -> None:
        """After a change in a changed world, start checking the new tree from the start while the person reads on."""
        if self._fresh is not None and self.changed and tree not in self._from_start:
            self._check(tree)

    def prepare(self) -> None:
        """A run failed and the robot asks for help: the fix's run will be from a changed world, so get its check ready."""
        if self._fresh is not None:
            self._fresh.prepare()

    def reset(self) -> None:
        """The visible world back as the scenario starts (a world that cannot reset itself is replaced)."""
        if self.world is not None:
            if hasattr(self.world, "reset"):
                self.world.reset()
            else:
                if hasattr(self.world, "close"):
                    self.world.close()
                self.world = self.factory()
        self.changed = False

    def stop(self) -> None:
        """Halt the visible run (from another thread), and the check from the start beside it."""
        runner = self.running
        if runner is not None:
            runner.stop()
        if self._fresh is not None:
            self._fresh.stop()

    def close(self) -> None:
        if self._fresh is not None:
            self._fresh.close()
        if self.world is not None and hasattr(self.world, "close"):
            self.world.close()
        self.world = None

    def _check(self, tree: Tree) -> Future | None:
        """The check from the start of `tree`: the one already going since it was made, or a new one."""
        if self._fresh is None:
            return None
        if self._checking is not None and self._checking[0] == tree:
            return self._checking[1]
        if self._checking is not None:
            self._checking[1].cancel()  # a check of a tree that is no longer the one on screen
        self._checking = (tree, self._fresh.start(tree))
        return self._checking[1]

    def _know(self, tree: Tree, report: RunReport) -> None:
        self._from_start[tree] = report
        while len(self._from_start) > KNOWN_TREES:
            del self._from_start[next(iter(self._from_start))]  # the oldest

    def _result(self, fresh: Future, report: RunReport) -> RunReport | None:
        """The check from the start, when the visible run succeeded; else it is stopped and not waited for."""
        if report.outcome != "success" or self._fresh is None:
            if self._fresh is not None:
                self._fresh.stop()
            return None
        try:
            return fresh.result()
        except Exception:  # a second world that cannot open (or a check cancelled) does not fail the visible run
            return None


def step_to_teach_before(tree: Tree, report: RunReport) -> str | None:
    """The id of the step (in a list of steps) that holds the leaf that failed."""
    names = addresses(tree)
    leaf = next((i for i, a in names.items() if a == report.failed_node), None)
    if leaf is None:
        return None
    steps = {entry.node.id for beh in behaviours(tree) for entry in all_steps(beh)}
    path = find_path(tree.root, leaf) or []
    inside = [n.id for n in path if n.id in steps]
    return inside[-1] if inside else None
