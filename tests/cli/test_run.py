"""`btuf run` as a user runs it: the run report of DESIGN.md §6, and a readable account."""

from __future__ import annotations

import json
from pathlib import Path

from .test_check import btuf

TREES = Path(__file__).resolve().parents[2] / "trees"
REPORT_KEYS = {"outcome", "failed_skill", "failed_node", "reason", "executed", "ticks", "sim_seconds", "wall_seconds",
               "collisions"}


def test_json_report_of_a_failing_run():
    result = btuf("run", TREES / "pick_inspect_place.yaml", "--scenario", "obstacle", "--json")
    assert result.returncode == 2, result.stderr
    report = json.loads(result.stdout)
    assert REPORT_KEYS <= report.keys()
    assert report["outcome"] == "failure" and report["failed_skill"] == "ReachObjectWithArm"
    assert report["failed_node"] == "step 2" and "obstacle" in report["reason"] and report["collisions"] == 0


def test_several_runs_keep_the_world(tmp_path):
    result = btuf("run", TREES / "pick_inspect_place_obstacle.yaml", "--scenario", "obstacle", "--runs", "2",
                  "--seed", "4", "--json")
    assert result.returncode == 0, result.stderr
    first, second = json.loads(result.stdout)
    assert first["outcome"] == second["outcome"] == "success"
    assert "RemoveObstacleWithGripper" in first["executed"] and second["executed"] == ["Idler"]


def test_readable_account_and_coloured_picture(tmp_path):
    picture = tmp_path / "run.png"
    result = btuf("run", TREES / "pick_inspect_place.yaml", "--picture", picture)
    assert result.returncode == 0, result.stderr
    assert "step 5       inspect object" in result.stdout and "The task succeeded." in result.stdout
    assert "0 collisions" in result.stdout
    assert picture.exists() or picture.with_suffix(".dot").exists()
    assert result.stderr == ""  # not even PyBullet's build banner


def test_bad_tree_and_bad_options_are_messages(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("btuf_tree: 1\nname: x\n")
    result = btuf("run", bad)
    assert result.returncode == 1 and "Traceback" not in result.stderr
    result = btuf("run", TREES / "subtask1.yaml", "--runs", "0")
    assert result.returncode == 1 and result.stderr.strip() == "btuf: --runs must be at least 1"


def test_gui_without_a_display_is_a_message(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    result = btuf("run", TREES / "subtask1.yaml", "--gui")
    assert result.returncode == 1
    assert result.stderr.strip() == "btuf: There is no display to show the arm on (DISPLAY is not set); run without --gui."


def test_fresh_checks_a_run_from_a_changed_world_from_the_start():
    result = btuf("run", TREES / "pick_inspect_place.yaml", "--runs", "2", "--fresh", "--json")
    assert result.returncode == 0, result.stderr
    first, second = json.loads(result.stdout)
    assert first["fresh_outcome"] is None  # it started from the start: it is its own check
    assert second["outcome"] == "success" and second["executed"] == ["Idler"] and second["fresh_outcome"] == "success"
    plain = json.loads(btuf("run", TREES / "pick_inspect_place.yaml", "--json", "--no-picture").stdout)
    assert plain["fresh_outcome"] is None
