"""Running the tree for the dialogue: the narrated run, what the robot says after it, and where to teach.

The dialogue manager owns when to run and what state follows; this module
owns how a run is watched (each action announced once as it starts, a stop
asked for between ticks) and the words of its outcome, so both can be read
and tested without a session.
"""

from __future__ import annotations

from typing import Any, Callable

from btuf import RunReport, Runner
from btuf.guided import addresses, all_steps, behaviours, plural
from btuf.model import Kind, Tree, find_path
from btuf.registry import SkillRegistry

__all__ = ["narrated_runner", "outcome_reply", "step_to_teach_before"]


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
    """What the robot says when a run ends; a failure asks for help."""
    timing = f"{report.sim_seconds:.1f} s on the arm, {plural(report.collisions, 'collision')}"
    if report.outcome == "success":
        via = "" if report.behaviour in (None, "main") else f", through {report.behaviour}"
        ran = [s for s in report.executed if s != "Idler"]
        if not ran:
            return f"Done: the task was already done{via}, so only the reset ran ({timing})."
        return f"Done: the task succeeded{via} ({plural(len(ran), 'step')} ran, {timing})."
    if report.outcome == "stopped":
        return "Stopped. The arm is holding still."
    where = f"{report.failed_node.capitalize()} failed. " if report.failed_node else ""
    return f"{where}{report.reason} How should I handle this?"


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
