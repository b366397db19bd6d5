"""Arm benchmark: the phase-2 tree in the obstacle scenario on the PyBullet arm.

Run with `make bench` (or `.venv/bin/python tests/benchmarks/bench_skills.py`).
For each seed: wall time, simulated time and their ratio (the real-time
factor, headless), ticks and collisions; then the median and spread over
seeds, and the process's peak memory. It asserts nothing (shared, noisy
machines). Target (issue 3): at least 100x real time headless.
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from btuf import Runner, files  # noqa: E402
from skills import load_registry  # noqa: E402
from skills.world import PHYSICS_HZ, TICK_SECONDS, SimWorld  # noqa: E402


def peak_rss_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # Linux reports KiB


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()

    registry = load_registry(plugins=False)
    tree = files.load(ROOT / "trees" / "pick_inspect_place_obstacle.yaml", registry)
    before = peak_rss_mib()
    rows = []
    for seed in range(args.seeds):
        world = SimWorld("obstacle", seed=seed)
        started = time.perf_counter()
        report = Runner(tree, registry, context=world, world=world).run()
        wall = time.perf_counter() - started
        rows.append({"seed": seed, "outcome": report.outcome, "ticks": report.ticks, "sim_s": report.sim_seconds,
                     "wall_s": wall, "rtf": report.sim_seconds / wall, "collisions": report.collisions})
        world.close()
    rtf = sorted(r["rtf"] for r in rows)
    summary = {
        "physics_hz": PHYSICS_HZ, "tick_s": TICK_SECONDS, "runs": len(rows),
        "successes": sum(r["outcome"] == "success" for r in rows),
        "collisions": sum(r["collisions"] for r in rows),
        "sim_s_median": statistics.median(r["sim_s"] for r in rows),
        "wall_s_median": statistics.median(r["wall_s"] for r in rows),
        "rtf_median": statistics.median(rtf), "rtf_min": rtf[0], "rtf_max": rtf[-1],
        "peak_rss_mib": peak_rss_mib(), "rss_growth_mib": peak_rss_mib() - before,
    }
    if args.json:
        print(json.dumps({"runs": rows, "summary": summary}))
        return
    print("Phase-2 tree, obstacle scenario, headless PyBullet "
          f"({PHYSICS_HZ} Hz physics, {1 / TICK_SECONDS:.0f} Hz ticks):")
    print(f"{'seed':>4} {'outcome':>8} {'ticks':>6} {'sim s':>7} {'wall s':>7} {'RTF':>6} {'coll':>5}")
    for r in rows:
        print(f"{r['seed']:>4} {r['outcome']:>8} {r['ticks']:>6} {r['sim_s']:>7.2f} {r['wall_s']:>7.3f} {r['rtf']:>6.0f} {r['collisions']:>5}")
    print(f"\n{summary['successes']}/{summary['runs']} succeeded, {summary['collisions']} collisions. "
          f"Real-time factor: median {summary['rtf_median']:.0f}x (min {summary['rtf_min']:.0f}x, max {summary['rtf_max']:.0f}x; "
          f"target >= 100x). Simulated {summary['sim_s_median']:.1f} s in {summary['wall_s_median']:.3f} s (medians).")
    print(f"Peak memory: {summary['peak_rss_mib']:.0f} MiB resident ({summary['rss_growth_mib']:.0f} MiB for the runs).")


if __name__ == "__main__":
    main()
