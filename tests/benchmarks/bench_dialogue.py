"""Dialogue benchmark: the transcripts of tests/transcripts through the dialogue manager.

Run with `make bench` (or `.venv/bin/python tests/benchmarks/bench_dialogue.py`).
Reports, for every typed line that did not run the arm, the time from the
line to its reply with the tree's picture rendered (p50, p95, max), and the
teaching effort of the thesis's phases (AC, turns, TBTN), and what the
check from a fresh scene adds to the reply of phase 2's "try again" (the
same transcript with and without the second world). Asserts nothing.
Targets (issue 4): p95 < 150 ms; phase 1 in <= 2 AC, phase 2 in 1 AC;
TBTN <= 13 and <= 17. Issue 17: the fresh check adds <= 0.5 s for the phase-2 tree.
"""

from __future__ import annotations

import os
import shlex
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from btuf import TreeStore, files  # noqa: E402
from dialogue.manager import DialogueManager  # noqa: E402
from dialogue.session import SessionOptions, open_session, world_factory  # noqa: E402
from dialogue.transcript import read_transcript, replay  # noqa: E402
from skills import load_registry  # noqa: E402

TRANSCRIPTS = ROOT / "tests" / "transcripts"


def percentile(values: list[float], p: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(p / 100 * (len(ordered) - 1)))]


def main() -> None:
    registry = load_registry(plugins=False)
    latencies: list[float] = []
    drawn: list[float] = []  # turns that rendered a picture
    phases = {}
    with tempfile.TemporaryDirectory() as scratch:
        for round_ in range(3):
            for path in sorted(TRANSCRIPTS.glob("*.txt")):
                words = shlex.split(path.read_text().splitlines()[0].removeprefix("# replay:"))
                opts = {words[i].lstrip("-"): words[i + 1] for i in range(0, len(words), 2)}
                start = files.load(ROOT / opts["tree"], registry) if "tree" in opts else None
                folder = Path(scratch) / f"{round_}-{path.stem}"
                manager = open_session(SessionOptions(folder / "session", scenario=opts.get("scenario", "base"),
                                                      store=TreeStore(folder / "store"), start=start, registry=registry))
                timed = []
                original = manager.handle

                def handle(said, original=original, timed=timed):
                    started = time.perf_counter()
                    turn = original(said)
                    if not turn.run_reports:
                        timed.append(time.perf_counter() - started)
                        if turn.picture:
                            drawn.append(timed[-1])
                    return turn

                manager.handle = handle
                replay(manager, read_transcript(path))
                manager.close()
                latencies.extend(timed)
                if path.stem in ("phase1", "phase2"):
                    phases[path.stem] = manager.summary()
    ms = [v * 1000 for v in latencies]
    print(f"Typed line -> reply and updated picture, {len(ms)} turns without a run (3 rounds of {len(list(TRANSCRIPTS.glob('*.txt')))} transcripts):")
    print(f"  p50 {percentile(ms, 50):.1f} ms, p95 {percentile(ms, 95):.1f} ms, max {max(ms):.1f} ms, "
          f"mean {statistics.mean(ms):.1f} ms (target p95 < 150 ms)")
    pictured = [v * 1000 for v in drawn]
    print(f"  of which {len(pictured)} redrew the tree: p50 {percentile(pictured, 50):.1f} ms, "
          f"p95 {percentile(pictured, 95):.1f} ms, max {max(pictured):.1f} ms")
    for name, target_ac, target_tbtn in (("phase1", 2, 13), ("phase2", 1, 17)):
        s = phases[name]
        print(f"  {name}: AC {s['ac']} (target <= {target_ac}; thesis BTUF {9.3 if name == 'phase1' else 1.8}), "
              f"turns {s['turns']}, TBTN {s['tbtn']} (target <= {target_tbtn}), runs {s['runs']}, last run {s['outcome']}")


def fresh_check_cost(rounds: int = 3, pause: float = 0.0) -> None:
    """Phase 2's "try again" (a success from a world the failed run changed) with and without the fresh check.

    `pause` is the time between the fix's reply and "try again": 0 for lines back to back from the session's
    start (the worst case, as in a replay), a few seconds for a person reading the reply and typing. Also
    printed: what starting the check's worker with the session costs the first run's reply ("run it"), the
    added time as a share of the check's own simulated seconds, and the machine's load (other people's work
    inflates every wall-clock number here).
    """
    registry = load_registry(plugins=False)
    path = TRANSCRIPTS / "phase2.txt"
    start = files.load(ROOT / "trees" / "pick_inspect_place.yaml", registry)
    timings: dict[bool, list[float]] = {True: [], False: []}
    first: dict[bool, list[float]] = {True: [], False: []}  # the first run's reply
    runs: list[float] = []
    checks: list[float] = []  # the check's simulated seconds
    load = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as scratch:
        for round_ in range(rounds):
            for checked in (False, True):
                folder = Path(scratch) / f"{round_}-{checked}"
                manager = DialogueManager(registry, folder / "session", store=TreeStore(folder / "store"), start=start,
                                          world_factory=world_factory("obstacle", 0, False), pictures=True,
                                          fresh_world_factory=world_factory("obstacle", 0, False) if checked else None)
                for line in read_transcript(path):
                    if line.kind != "say":
                        continue
                    if line.text == "try again":
                        time.sleep(pause)
                    started = time.perf_counter()
                    turn = manager.handle(line.text)
                    if line.text == "run it":
                        first[checked].append(time.perf_counter() - started)
                    if line.text == "try again":
                        timings[checked].append(time.perf_counter() - started)
                        assert (turn.run_reports[0].fresh_outcome == "success") is checked
                        if checked:
                            runs.append(turn.run_reports[0].sim_seconds)
                            checks.append(manager.scene.known(manager.tree).sim_seconds)
                manager.close()
    without, with_ = statistics.median(timings[False]), statistics.median(timings[True])
    added = with_ - without
    check = statistics.median(checks)
    print(f"Fresh-scene check, phase 2's 'try again' {pause:.0f} s after the fix's reply ({rounds} rounds; visible run "
          f"{statistics.median(runs):.1f} s simulated, check {check:.1f} s simulated; load {load:.1f} -> "
          f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores):")
    print(f"  reply without the check {without * 1000:.0f} ms, with it {with_ * 1000:.0f} ms: "
          f"adds {added * 1000:.0f} ms (median; target <= 500 ms), {added / check:.3f} s per simulated second of the check")
    print(f"  each round, added: {', '.join(f'{(b - a) * 1000:.0f} ms' for a, b in zip(timings[False], timings[True]))}")
    print(f"  the first run's reply without the check's worker {statistics.median(first[False]) * 1000:.0f} ms, "
          f"with it starting beside {statistics.median(first[True]) * 1000:.0f} ms (median)")


if __name__ == "__main__":
    main()
    fresh_check_cost(pause=0.0)
    fresh_check_cost(pause=3.0)
