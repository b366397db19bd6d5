"""The check from a fresh scene in its own process (issue 17): the same run as in this process, stoppable, and a
worker that dies is no proof, never a traceback."""

from __future__ import annotations

from pathlib import Path

import pytest

from btuf import Runner, files
from dialogue.runs import FreshCheck, SimWorlds
from skills.world import SimWorld

ROOT = Path(__file__).resolve().parents[2]


def _here(tree, registry, scenario):
    with SimWorld(scenario, seed=0) as world:
        return Runner(tree, registry, context=world, world=world).run()


@pytest.mark.parametrize("tree_file", ["pick_inspect_place.yaml", "pick_inspect_place_obstacle.yaml"])
def test_a_check_in_the_worker_process_is_the_same_run_as_here(registry, tree_file):
    tree = files.load(ROOT / "trees" / tree_file, registry)
    check = FreshCheck(SimWorlds("obstacle", 0), registry)
    try:
        first = check.start(tree).result(timeout=120)
        again = check.start(tree).result(timeout=120)  # after the world was put back to the start
    finally:
        check.close()
    here = _here(tree, registry, "obstacle")
    for report in (first, again):  # same seed, same skills, same collision accounting
        assert (report.outcome, report.failed_node, report.reason) == (here.outcome, here.failed_node, here.reason)
        assert (report.ticks, report.collisions, report.sim_seconds) == (here.ticks, here.collisions, here.sim_seconds)


def test_a_stopped_check_ends_between_ticks(registry):
    tree = files.load(ROOT / "trees" / "pick_inspect_place_obstacle.yaml", registry)
    check = FreshCheck(SimWorlds("obstacle", 0), registry)
    try:
        check.start(tree).result(timeout=120)  # the worker is up and its world built
        future = check.start(tree)
        check.stop()
        report = future.result(timeout=120)
        assert report.outcome == "stopped"
        assert check.start(tree).result(timeout=120).outcome != "stopped"  # a later check is not stopped by it
    finally:
        check.close()


def test_a_worker_that_died_gives_no_proof_and_no_traceback(registry):
    tree = files.load(ROOT / "trees" / "pick_inspect_place.yaml", registry)
    check = FreshCheck(SimWorlds("obstacle", 0), registry)
    check.warm()
    check._worker._process.kill()
    check._worker._process.wait()
    try:
        future = check.start(tree)
        with pytest.raises(Exception):
            future.result(timeout=60)
    finally:
        check.close()  # and closing it does not raise either


def test_a_later_session_takes_the_worker_process_of_an_earlier_one(registry):
    tree = files.load(ROOT / "trees" / "pick_inspect_place_obstacle.yaml", registry)
    first = FreshCheck(SimWorlds("obstacle", 0), registry)
    first.start(tree).result(timeout=120)
    first.stop()  # stops nothing of a later session's
    first.close()
    second = FreshCheck(SimWorlds("obstacle", 0), registry)
    try:
        report = second.start(tree).result(timeout=120)
        assert second._worker is first._worker  # started once, and its world built once
        here = _here(tree, registry, "obstacle")
        assert (report.outcome, report.ticks, report.collisions) == (here.outcome, here.ticks, here.collisions)
    finally:
        second.close()


def test_a_worker_that_cannot_start_gives_no_proof_and_no_traceback(registry, monkeypatch):
    import dialogue.fresh_worker as fresh_worker

    def refused(*args, **kwargs):
        raise OSError(24, "Too many open files")

    monkeypatch.setattr(fresh_worker.subprocess, "Popen", refused)
    tree = files.load(ROOT / "trees" / "pick_inspect_place.yaml", registry)
    check = FreshCheck(SimWorlds("obstacle", 7), registry)  # a seed no earlier test kept a worker for
    try:
        check.warm()  # the session still opens
        with pytest.raises(OSError):
            check.start(tree).result(timeout=10)
    finally:
        check.close()
