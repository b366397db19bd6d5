"""`btuf history`: a session's teaching history from its journal, which it reads and never creates."""

from __future__ import annotations

import json
from pathlib import Path

from .test_check import btuf

HERE = Path(__file__).resolve().parent
TRANSCRIPTS = HERE.parent / "transcripts"
TREES = HERE.parents[1] / "trees"


def replayed(tmp_path) -> Path:
    session = tmp_path / "session"
    result = btuf("replay", TRANSCRIPTS / "phase2.txt", "--scenario", "obstacle", "--tree", TREES / "pick_inspect_place.yaml",
                  "--session", session, "--store", tmp_path / "store")
    assert result.returncode == 0, result.stderr
    return session


def test_the_history_lists_the_fix_against_the_failure(tmp_path):
    session = replayed(tmp_path)
    text = btuf("history", "--folder", session)
    assert text.returncode == 0, text.stderr
    assert text.stdout.splitlines() == [
        "1. 'check if obstacle removed, otherwise remove obstacle'",
        "   edit: check if obstacle removed, otherwise remove obstacle before reach object",
        "   added step 2: remove obstacle (check: obstacle removed)",
        "   after a run that failed at step 2: I could not reach the object: an obstacle is in the way of the object "
        "(the box at x -0.10 m, y +0.03 m): remove the obstacle first.",
        "   next run: succeeded from the start",
    ]
    data = json.loads(btuf("history", "--folder", session, "--json").stdout)
    [change] = data["changes"]
    assert change["fixed"] and change["via"] == "typed" and change["followed"]["failed_node"] == "step 2"
    assert data["runs_recorded"] and data["phrases_recorded"]


def test_a_picture_of_a_change_outlines_what_it_added(tmp_path):
    session = replayed(tmp_path)
    result = btuf("history", "--folder", session, "--picture", "1", "--out", tmp_path / "one.svg")
    assert result.returncode == 0, result.stderr
    assert "the nodes it added outlined" in result.stdout
    assert 'color="#1f5fbf", penwidth=3' in (tmp_path / "one.dot").read_text()
    missing = btuf("history", "--folder", session, "--picture", "5")
    assert missing.returncode == 1 and "There is no change 5: this session has 1 change, numbered 1 to 1." in missing.stderr


def test_a_session_that_does_not_exist_is_a_message_and_is_not_created(tmp_path):
    result = btuf("history", "--folder", tmp_path / "nothing")
    assert result.returncode == 1 and "There is no session in" in result.stderr
    assert not (tmp_path / "nothing").exists()
    path = btuf("history", "--session", "../../x")
    assert path.returncode == 1 and "is a path" in path.stderr
