"""Whole sessions, replayed through the dialogue manager on the simulated arm.

Each transcript here says how to replay it in its first line
(``# replay: --scenario obstacle --tree trees/subtask1.yaml``, paths from the
repository root), and its ``<`` lines are the replies it must get.
"""

from __future__ import annotations

import shlex
from pathlib import Path

import pytest

from btuf import TreeStore, files
from dialogue.session import SessionOptions, run_transcript

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
TRANSCRIPTS = sorted(HERE.glob("*.txt"))


def options(path: Path) -> dict[str, str]:
    first = path.read_text(encoding="utf-8").splitlines()[0]
    assert first.startswith("# replay:"), f"{path.name} must start with '# replay: ...'"
    words = shlex.split(first.removeprefix("# replay:"))
    return {words[i].lstrip("-"): words[i + 1] for i in range(0, len(words), 2)}


def replay_file(path: Path, tmp_path: Path, registry, store=None):
    opts = options(path)
    start = files.load(ROOT / opts["tree"], registry) if "tree" in opts else None
    return run_transcript(path, SessionOptions(tmp_path / "session", scenario=opts.get("scenario", "base"),
                                               seed=int(opts.get("seed", 0)), store=store or TreeStore(tmp_path / "store"),
                                               start=start, registry=registry))


@pytest.mark.parametrize("path", TRANSCRIPTS, ids=[p.stem for p in TRANSCRIPTS])
def test_transcript(path, tmp_path, registry):
    manager, result = replay_file(path, tmp_path, registry)
    assert result.checked > 0
    assert not result.failures, "\n".join(f"line {f['line']}: expected {f['expected']!r}, got {f['reply']!r}"
                                          for f in result.failures)


def test_phase_targets(tmp_path, registry):
    """Issue 4's targets: phase 1 in at most 2 AC and 13 nodes, phase 2 in 1 AC and 17 nodes or fewer."""
    phase1, _ = replay_file(HERE / "phase1.txt", tmp_path / "1", registry)
    phase2, _ = replay_file(HERE / "phase2.txt", tmp_path / "2", registry)
    assert phase1.ac <= 2 and phase1.tree.tbtn <= 13
    assert phase2.ac == 1 and phase2.tree.tbtn <= 17
    assert phase2.run_reports[-1].outcome == "success" and phase2.run_reports[-1].collisions == 0


def test_stop_halts_the_run_within_a_tick(tmp_path, registry):
    manager, result = replay_file(HERE / "stop.txt", tmp_path, registry)
    stopped = manager.run_reports[0]
    assert stopped.outcome == "stopped" and stopped.ticks <= 1
    assert [line.text for line, _turn in result.turns][:2] == ["run it", "stop"]


def test_crash_and_recovery(tmp_path):
    """A replay killed with SIGKILL after its last acknowledged edit, then resumed in the same session."""
    import os
    import signal
    import subprocess
    import sys
    import time

    common = ["--session", str(tmp_path / "session"), "--store", str(tmp_path / "store")]
    command = [sys.executable, "-m", "btuf_cli", "replay"]
    process = subprocess.Popen([*command, str(HERE / "crash" / "before.txt"), *common], stdout=subprocess.PIPE, text=True)
    seen, deadline = "", time.time() + 60
    while "Added 'lift object' as step 4." not in seen and time.time() < deadline:
        seen += process.stdout.readline()
    os.kill(process.pid, signal.SIGKILL)
    process.wait(timeout=30)
    assert "Added 'lift object' as step 4." in seen
    resumed = subprocess.run([*command, str(HERE / "crash" / "after.txt"), *common, "--resume", "--check"],
                             capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stdout + resumed.stderr
    assert "Checked 4 expected replies: all matched." in resumed.stdout
