"""The session journal survives a real kill -9 with every acknowledged edit."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap

from btuf import AddAction, History, Journal, new_tree

from .helpers import step_skills

CHILD = textwrap.dedent(
    """
    import sys
    from btuf import AddAction, History, Journal, new_tree
    from skills import load_registry

    registry = load_registry(plugins=False)
    history = History.recover(Journal.open(sys.argv[1]), new_tree("crash test"))
    skills = ["FreeArmFromUnderneathTable", "ReachObjectWithArm"]
    n = history.undo_depth
    while True:
        history.apply([AddAction(skills[n % 2])], registry)
        n += 1
        print("ACK", n, flush=True)  # acknowledged only once the journal has it
    """
)


def test_kill_minus_nine_keeps_every_acknowledged_edit(tmp_path):
    journal_path = tmp_path / "session.jsonl"
    child = subprocess.Popen([sys.executable, "-c", CHILD, str(journal_path)], stdout=subprocess.PIPE, text=True)
    acknowledged = 0
    try:
        for line in child.stdout:
            acknowledged = int(line.split()[1])
            if acknowledged >= 25:
                break
    finally:
        os.kill(child.pid, signal.SIGKILL)
        child.wait()
    assert child.returncode == -signal.SIGKILL
    history = History.recover(Journal.open(journal_path), new_tree("crash test"))
    # Every acknowledged edit is back; at most the one being written when killed is extra.
    assert acknowledged <= history.undo_depth <= acknowledged + 1
    assert len(step_skills(history.current)) == history.undo_depth


def test_torn_last_line_is_dropped_and_appending_continues(tmp_path, registry):
    path = tmp_path / "session.jsonl"
    history = History.recover(Journal.open(path), new_tree())
    history.apply([AddAction("FreeArmFromUnderneathTable")], registry)
    with open(path, "ab") as handle:
        handle.write(b'{"op": "commit", "tree": {"btuf_tr')  # crash mid-write
    again = History.recover(Journal.open(path), new_tree())
    assert step_skills(again.current) == ["FreeArmFromUnderneathTable"]
    again.apply([AddAction("ReachObjectWithArm")], registry)
    third = History.recover(Journal.open(path), new_tree())
    assert step_skills(third.current) == ["FreeArmFromUnderneathTable", "ReachObjectWithArm"]


def test_undo_and_redo_are_journaled(tmp_path, registry):
    path = tmp_path / "session.jsonl"
    history = History.recover(Journal.open(path), new_tree())
    history.apply([AddAction("FreeArmFromUnderneathTable")], registry)
    history.apply([AddAction("ReachObjectWithArm")], registry)
    history.undo()
    again = History.recover(Journal.open(path), new_tree())
    assert step_skills(again.current) == ["FreeArmFromUnderneathTable"]
    again.redo()
    assert step_skills(again.current) == ["FreeArmFromUnderneathTable", "ReachObjectWithArm"]
