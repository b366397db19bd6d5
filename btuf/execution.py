"""Build py_trees from the model, run it, and report what the *behaviour* did.

Memory semantics (decided once, here):

* A composite whose children before the last are all *checks* (conditions,
  or control nodes made only of conditions) is **reactive**: it re-checks them
  on every tick. The goal fallback F0 and every chain ("check if obstacle
  removed, otherwise remove obstacle") are of this kind, so a goal or check
  that becomes true mid-run stops the work it guards at once.
* Every other sequence or fallback has **memory**: a child that finished is not
  ticked again in the same run, so completed actions never re-run while later
  steps are RUNNING, and a failed behaviour is not retried before its
  alternatives (the root R0 has memory). Parallels with policy "all"
  synchronise: children that succeeded wait for the rest.
* Between runs nothing is remembered by the tree: it is built afresh. Work
  already done is skipped because conditions read the world — the goal
  conditions under F0 are checked before any step runs (thesis §3.3.3), and
  a chain runs its actions only when its check fails. Without a goal
  condition, a re-run repeats the whole pipeline (thesis subtask 3).

The run ends when the root finishes (so the final reset has run), but the
outcome is that of the behaviour: a failure that the reset I0 "catches" is
still reported as a failure, with the leaf that failed and why.
"""

from __future__ import annotations

import threading
import time
from dataclasses import asdict, dataclass, field
from typing import Any, Callable, Protocol

import py_trees
from py_trees.common import ParallelPolicy, Status

from .errors import RunError
from .guided import addresses
from .model import COMPOSITES, Kind, Node, Role, Tree
from .registry import SkillRegistry

__all__ = ["World", "NullWorld", "BuiltTree", "build", "RunReport", "Runner", "is_reactive"]


class World(Protocol):
    """What the runner needs from a world (the skills issue provides a real one)."""

    def step(self) -> None:
        """Advance the world by one tick period."""

    @property
    def sim_seconds(self) -> float: ...

    @property
    def collisions(self) -> int: ...


class NullWorld:
    """No world at all: for trees of scripted behaviours and tests."""

    sim_seconds = 0.0
    collisions = 0

    def step(self) -> None:
        pass


def _is_check(node: Node) -> bool:
    if node.kind is Kind.CONDITION:
        return True
    return node.kind is not Kind.ACTION and bool(node.children) and all(_is_check(c) for c in node.children)


def is_reactive(node: Node) -> bool:
    """True when a composite re-ticks its children every tick (see module doc)."""
    return all(_is_check(c) for c in node.children[:-1])


@dataclass
class BuiltTree:
    root: py_trees.behaviour.Behaviour
    by_id: dict[str, py_trees.behaviour.Behaviour]
    ids: dict[int, str]  # id(behaviour) -> model node id


def build(tree: Tree, registry: SkillRegistry, context: Any = None) -> BuiltTree:
    """A fresh py_trees tree for one run; leaves come from the registry's factories."""
    by_id: dict[str, py_trees.behaviour.Behaviour] = {}

    def make(node: Node) -> py_trees.behaviour.Behaviour:
        if node.is_leaf:
            behaviour = registry.create(node.skill or "", node.id, context)
        else:
            children = [make(c) for c in node.children]
            name = node.label or f"{node.kind} {node.id}"
            if node.kind is Kind.SEQUENCE:
                behaviour = py_trees.composites.Sequence(name, memory=not is_reactive(node), children=children)
            elif node.kind is Kind.FALLBACK:
                behaviour = py_trees.composites.Selector(name, memory=not is_reactive(node), children=children)
            elif node.kind is Kind.PARALLEL:
                policy = ParallelPolicy.SuccessOnOne() if node.policy == "one" else ParallelPolicy.SuccessOnAll(synchronise=True)
                behaviour = py_trees.composites.Parallel(name, policy=policy, children=children)
            elif node.kind is Kind.INVERTER:
                behaviour = py_trees.decorators.Inverter(name, child=children[0])
            else:  # pragma: no cover - the model has no other kinds
                raise RunError(f"Cannot build a {node.kind}.")
        by_id[node.id] = behaviour
        return behaviour

    root = make(tree.root)
    return BuiltTree(root, by_id, {id(b): i for i, b in by_id.items()})


@dataclass
class RunReport:
    """DESIGN.md §6. `outcome` is the behaviour's, not the root's."""

    outcome: str
    failed_skill: str | None = None
    failed_node: str | None = None
    reason: str | None = None
    executed: list[str] = field(default_factory=list)
    ticks: int = 0
    sim_seconds: float = 0.0
    wall_seconds: float = 0.0
    collisions: int = 0
    behaviour: str | None = None  # which behaviour succeeded: "main" or "alternative N"
    attempts: list[dict[str, Any]] = field(default_factory=list)  # behaviours that failed
    statuses: dict[str, str] = field(default_factory=dict)  # node id -> last status, for pictures
    # The same tree run from the scenario's start in a second world, when this run started from a changed
    # one (DESIGN.md §6): "success", "failure", or None when it was not checked.
    fresh_outcome: str | None = None
    fresh_failed_node: str | None = None
    fresh_reason: str | None = None

    def to_json(self) -> dict[str, Any]:
        data = asdict(self)
        data["sim_seconds"] = round(self.sim_seconds, 4)
        data["wall_seconds"] = round(self.wall_seconds, 4)
        return data


_STATUS_NAMES = {Status.SUCCESS: "success", Status.FAILURE: "failure", Status.RUNNING: "running"}


class Runner:
    """Runs one tree once. `stop()` may be called from any thread."""

    def __init__(
        self,
        tree: Tree,
        registry: SkillRegistry,
        context: Any = None,
        world: World | None = None,
        *,
        tick_budget: int = 20_000,
        timeout: float = 300.0,
        on_tick: Callable[["Runner"], None] | None = None,
    ) -> None:
        self.tree = tree
        self.registry = registry
        self.context = context
        self.world = world or NullWorld()
        self.tick_budget = tick_budget
        self.timeout = timeout
        self.on_tick = on_tick
        self._stop = threading.Event()
        self.names = addresses(tree)
        self.model = {n.id: n for n in tree.nodes()}
        self.statuses: dict[str, str] = {}
        self.executed: list[str] = []
        self.ticks = 0
        self._behaviours = [c for c in tree.root.children if c.role in (Role.BEHAVIOUR, Role.ALTERNATIVE)]
        self._attempts: dict[str, dict[str, Any]] = {}

    def stop(self) -> None:
        self._stop.set()

    # -- the loop ---------------------------------------------------------------

    def run(self) -> RunReport:
        built = build(self.tree, self.registry, self.context)
        started = time.perf_counter()
        sim0, col0 = self.world.sim_seconds, self.world.collisions
        root = built.root
        crash: tuple[str | None, str] | None = None
        stopped = limit = None
        try:
            for behaviour in root.iterate():
                behaviour.setup(world=self.context)
        except Exception as exc:  # a skill that cannot even set up fails the run, not the program
            crash = (self._culprit(exc, built), f"could not get ready: {exc}")
        active: set[str] = set()
        while crash is None:
            if self._stop.is_set():
                stopped = True
                break
            if self.ticks >= self.tick_budget:
                limit = f"The task did not finish within {self.tick_budget} ticks."
                break
            if time.perf_counter() - started > self.timeout:
                limit = f"The task did not finish within {self.timeout:g} seconds."
                break
            visited_running: list[str] = []
            try:
                for behaviour in root.tick():
                    self._record(behaviour, built, active, visited_running)
            except Exception as exc:
                crash = (self._culprit(exc, built), f"stopped with an error: {exc}")
                break
            self.ticks += 1
            active = {i for i in active.union(visited_running) if built.by_id[i].status is Status.RUNNING}
            self.world.step()
            if self.on_tick is not None:
                self.on_tick(self)
            if root.status in (Status.SUCCESS, Status.FAILURE):
                break
        if root.status is Status.RUNNING or crash is not None or stopped or limit:
            try:
                root.stop(Status.INVALID)  # halts running skills: the arm freezes
            except Exception as exc:  # a skill that cannot even stop cleanly is still a failure, not a crash
                crash = crash or (self._culprit(exc, built), f"could not stop cleanly: {exc}")
        report = self._report(built, crash, bool(stopped), limit)
        report.ticks = self.ticks
        report.wall_seconds = time.perf_counter() - started
        report.sim_seconds = self.world.sim_seconds - sim0
        report.collisions = self.world.collisions - col0
        report.executed = list(self.executed)
        report.statuses = dict(self.statuses)
        return report

    def _record(self, behaviour, built: BuiltTree, active: set[str], visited_running: list[str]) -> None:
        node_id = built.ids.get(id(behaviour))
        if node_id is None:
            return
        status = behaviour.status
        self.statuses[node_id] = _STATUS_NAMES.get(status, "not ticked")
        node = self.model[node_id]
        if node.kind is Kind.ACTION and node_id not in active:
            self.executed.append(node.skill or "")
            active.add(node_id)
        if status is Status.RUNNING:
            visited_running.append(node_id)
        if status is Status.FAILURE and node.role in (Role.BEHAVIOUR, Role.ALTERNATIVE) and node_id not in self._attempts:
            self._attempts[node_id] = self._failure(node, built)

    # -- making sense of a failure ------------------------------------------------

    def _failed_leaf(self, node: Node, built: BuiltTree) -> Node:
        while node.kind in COMPOSITES:
            failed = [c for c in node.children if built.by_id[c.id].status is Status.FAILURE]
            if not failed:
                return node
            node = failed[-1] if node.kind is Kind.FALLBACK else failed[0]
        if node.kind is Kind.INVERTER and node.children[0].is_leaf:
            return node.children[0]
        return node

    def _address(self, node: Node) -> str:
        return self.names.get(node.id, f"node {node.id}")

    def _failure(self, start: Node, built: BuiltTree) -> dict[str, Any]:
        leaf = self._failed_leaf(start, built)
        behaviour = built.by_id[leaf.id]
        name = self.registry.name(leaf.skill) if leaf.skill else self._address(leaf)
        message = (getattr(behaviour, "feedback_message", "") or "").strip()
        if behaviour.status is Status.SUCCESS or leaf.kind is Kind.INVERTER:
            reason = f"'{name}' succeeded where the tree needed it not to."  # under an inverter
        elif message:
            reason = message
        elif leaf.kind is Kind.CONDITION:
            reason = f"'{name}' was not true."
        else:
            reason = f"'{name}' did not succeed."
        return {
            "behaviour": "main" if start.role is Role.BEHAVIOUR else self._address(start),
            "failed_skill": leaf.skill,
            "failed_node": self._address(leaf),
            "reason": reason,
        }

    def _culprit(self, exc: BaseException, built: BuiltTree) -> str | None:
        """The model id of the innermost leaf whose code raised `exc`."""
        found = None
        tb = exc.__traceback__
        while tb is not None:
            owner = tb.tb_frame.f_locals.get("self")
            node_id = built.ids.get(id(owner)) if owner is not None else None
            if node_id is not None and self.model[node_id].is_leaf:
                found = node_id
            tb = tb.tb_next
        return found

    def _report(self, built: BuiltTree, crash, stopped: bool, limit: str | None) -> RunReport:
        if crash is not None:
            node_id, what = crash
            leaf = self.model.get(node_id or "")
            name = self.registry.name(leaf.skill) if leaf is not None and leaf.skill else "A skill"
            if leaf is not None:
                self.statuses[leaf.id] = "failure"
            return RunReport(
                "failure",
                failed_skill=leaf.skill if leaf is not None else None,
                failed_node=self._address(leaf) if leaf is not None else None,
                reason=f"'{name}' {what}" if leaf is not None else f"A skill {what}",
            )
        if stopped or limit:
            running = [self.model[i] for i, s in self.statuses.items() if s == "running" and self.model[i].is_leaf]
            leaf = running[-1] if running else None
            return RunReport(
                "stopped" if stopped else "failure",
                failed_skill=None if stopped or leaf is None else leaf.skill,
                failed_node=None if stopped or leaf is None else self._address(leaf),
                reason="Stopped by the operator." if stopped else limit,
            )
        if not self._behaviours:  # an expert or imported tree: the root is the behaviour
            if built.root.status is Status.SUCCESS:
                return RunReport("success", behaviour="main")
            return RunReport("failure", **{k: v for k, v in self._failure(self.tree.root, built).items() if k != "behaviour"})
        for index, node in enumerate(self._behaviours):
            if built.by_id[node.id].status is Status.SUCCESS:
                label = "main" if index == 0 else f"alternative {index}"
                return RunReport("success", behaviour=label, attempts=list(self._attempts.values()))
        attempts = [self._attempts.get(n.id) or self._failure(n, built) for n in self._behaviours]
        first = attempts[0]
        return RunReport(
            "failure",
            failed_skill=first["failed_skill"],
            failed_node=first["failed_node"],
            reason=first["reason"],
            attempts=attempts,
        )
