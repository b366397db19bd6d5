"""How BTUF reads caregivers' own words: the corpora of tests/language, per category.

Run with `make bench` (or `.venv/bin/python tests/benchmarks/bench_language.py [--failures] [CORPUS ...]`;
naming corpora measures only those, e.g. `caregivers caregivers_more` while tuning). The caregivers and
caregivers_more corpora were used to build the tolerant reading; heldout and heldout_more were not, and their
failures are never printed: only their tables, so that they stay a measure of what nobody tuned for.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from skills import load_registry  # noqa: E402
from tests.language.corpus import CORPORA, measure  # noqa: E402


def main() -> None:
    registry = load_registry(plugins=False)
    named = [a for a in sys.argv[1:] if not a.startswith("--")]
    for name in named or CORPORA:
        started = time.perf_counter()
        result = measure(name, registry)
        per_line = (time.perf_counter() - started) / max(1, len(result.lines)) * 1000
        kind = "held out: never tuned on" if name.startswith("heldout") else "tuned on"
        print(f"\n== {name} ({kind}): {len(result.lines)} lines, {per_line:.1f} ms a line")
        print(result.table())
        if "--failures" in sys.argv and not name.startswith("heldout"):
            print("\n".join(result.failures("missed") + result.failures("wrong")))


if __name__ == "__main__":
    main()
