"""Bounded parsing (issue 15): a 10 KB line, the issue's long lines, the snapper, and fuzz lines.

Run with `.venv/bin/python tests/benchmarks/bench_parse_bounds.py [--repeat N]`. Each case runs in a
fresh process, so its peak resident memory (ru_maxrss) is its own: the process's size once BTUF is
imported, and the peak while the case ran. Times are CPU seconds of that process (process_time), the
median of --repeat runs, so other load on a shared machine inflates them less than wall time would.
Asserts nothing. Targets (issue 15): a 10 KB line < 1 s and < 200 MB; the parser linear in the line.
"""

from __future__ import annotations

import json
import random
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

TEN_KB = ("add reach object" + " and add grasp object" * 600)[:10240]
CASES = {
    "grammar: 10 KB line": lambda u: u.grammar.match(_tokens(TEN_KB)),
    "grammar: 'add reach object' + ' and add grasp object' x900 (was 16.6 s, 2.0 GB)":
        lambda u: u.grammar.parse(_tokens("add reach object" + " and add grasp object" * 900)),
    "grammar: ' and then add the grasp object step' x1000 (was a RecursionError)":
        lambda u: u.grammar.parse(_tokens("add reach object" + " and then add the grasp object step" * 1000)),
    "parse: 10 KB line (refused past 500 characters)": lambda u: u.parse(TEN_KB),
    "snap: 10 KB line to the grammar's sentences": lambda u: u.snap_index.closest(TEN_KB, 55),
    "snap: 1,000 short lines": lambda u: [u.snap_index.closest(line, 55) for line in _short_lines(u, 1000)],
    "parse: 1,000 fuzz lines (as the slow test's)": lambda u: [u.parse(line) for line in _fuzz(u, 1000)],
}


def _tokens(text: str) -> list[str]:
    from dialogue.language.text import normalise

    return normalise(text)


def _short_lines(understanding, count: int) -> list[str]:
    rng = random.Random(1)
    return [" ".join(rng.choice(understanding.vocabulary) for _ in range(rng.randint(1, 12))) for _ in range(count)]


def _fuzz(understanding, count: int) -> list[str]:
    from tests.cli.test_safety_bounds import fuzz_lines

    return fuzz_lines(understanding, count)


def worker(case: str) -> None:
    from dialogue.language.understanding import Understanding
    from skills import load_registry

    understanding = Understanding(load_registry(plugins=False), [])
    understanding.parse("add reach object")  # the grammar and its sentences built, as in a session
    understanding.snap_index
    ready = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    started = time.process_time()
    CASES[case](understanding)
    seconds = time.process_time() - started
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(json.dumps({"cpu_s": seconds, "ready_mib": ready, "peak_mib": peak}))


def main() -> None:
    repeat = int(sys.argv[sys.argv.index("--repeat") + 1]) if "--repeat" in sys.argv else 3
    print(f"{'case':<84} {'cpu s (median)':>14} {'MiB ready':>10} {'MiB peak':>9}")
    for case in CASES:
        runs = []
        for _ in range(repeat):
            out = subprocess.run([sys.executable, __file__, "--worker", case], capture_output=True, text=True,
                                 cwd=ROOT, check=True).stdout
            runs.append(json.loads(out.splitlines()[-1]))
        cpu = statistics.median(r["cpu_s"] for r in runs)
        print(f"{case:<84} {cpu:>14.4f} {max(r['ready_mib'] for r in runs):>10.0f} {max(r['peak_mib'] for r in runs):>9.0f}")


if __name__ == "__main__":
    if "--worker" in sys.argv:
        worker(sys.argv[sys.argv.index("--worker") + 1])
    else:
        main()
