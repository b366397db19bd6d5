"""Core benchmark: edit latency, picture time, and tick cost against plain py_trees.

Run with `make bench` (or `.venv/bin/python tests/benchmarks/bench_core.py`).
Prints medians and p95s, and ratios; it asserts nothing, because the machines
are shared and noisy. Targets (issue 2): edit + rebuild p95 < 20 ms at 20
nodes; tick-cost ratio <= 1.1.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import py_trees

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from btuf import AddAction, AddChain, AddCondition, Remove, Runner, Step, apply, build, new_tree, render, text_tree  # noqa: E402
from btuf.execution import is_reactive  # noqa: E402
from btuf.model import Kind  # noqa: E402
from skills import load_registry  # noqa: E402

ACTIONS = ["FreeArmFromUnderneathTable", "ReachObjectWithArm", "GraspObjectWithGripper", "LiftObjectFromTableWithArm"]


def leaf(spec_id, kind):
    """Conditions fail and actions succeed, so a tick visits every node (goal unmet, every chain acts)."""
    return py_trees.behaviours.Failure(spec_id) if kind == "condition" else py_trees.behaviours.Success(spec_id)


def registry_with_scripted_leaves():
    registry = load_registry(plugins=False)
    for spec in list(registry):
        registry.implement(spec.id, lambda node_id, spec, context: leaf(spec.id, spec.kind.value), replace=True)
    return registry


def tree_of_size(target: int, registry):
    """A guided tree of about `target` nodes: a goal, actions and chains."""
    tree = apply(new_tree("bench"), AddCondition("ObjectPlacedOnTable"), registry).tree
    i = 0
    while tree.tbtn < target:
        if i % 3 == 2 and tree.tbtn <= target - 3:
            edit = AddChain("ObstacleRemoved", (ACTIONS[i % 4],))
        else:
            edit = AddAction(ACTIONS[i % 4])
        tree = apply(tree, edit, registry).tree
        i += 1
    return tree


def percentile(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(round(q / 100 * (len(values) - 1))))]


def summary_ms(samples):
    return {"median_ms": round(statistics.median(samples) * 1000, 3), "p95_ms": round(percentile(samples, 95) * 1000, 3)}


def bench_edit(tree, registry, repeats):
    """One operator edit as the session does it: apply, rebuild py_trees, render text."""
    samples = []
    for n in range(repeats):
        start = time.perf_counter()
        edit = AddAction("Idler") if n % 2 == 0 else Remove(Step(1))
        changed = apply(tree, edit, registry).tree
        build(changed, registry)
        text_tree(changed, registry)
        samples.append(time.perf_counter() - start)
    return summary_ms(samples)


def bench_png(tree, registry, repeats, folder):
    samples = []
    for n in range(repeats):
        start = time.perf_counter()
        render(tree, Path(folder) / f"bench{n}.png", registry)
        samples.append(time.perf_counter() - start)
    return summary_ms(samples)


def hand_built(node):
    """The same shape written directly against py_trees, as a person would."""
    if node.is_leaf:
        return leaf(node.skill, node.kind.value)
    kids = [hand_built(c) for c in node.children]
    if node.kind is Kind.SEQUENCE:
        return py_trees.composites.Sequence(node.label or "seq", memory=not is_reactive(node), children=kids)
    if node.kind is Kind.FALLBACK:
        return py_trees.composites.Selector(node.label or "sel", memory=not is_reactive(node), children=kids)
    raise ValueError(node.kind)


def time_ticks(root, ticks):
    root.tick_once()  # warm up
    start = time.perf_counter()
    for _ in range(ticks):
        root.tick_once()
    return (time.perf_counter() - start) / ticks


def bench_ticks(tree, registry, ticks, rounds=15):
    """Interleaved rounds so machine noise hits both sides alike; ratio of the
    fastest rounds (noise only ever adds time, so the minimum is the steadiest)."""
    ours, theirs = [], []
    for _ in range(rounds):
        ours.append(time_ticks(build(tree, registry).root, ticks))
        theirs.append(time_ticks(hand_built(tree.root), ticks))
    built_us, hand_us = min(ours) * 1e6, min(theirs) * 1e6
    start = time.perf_counter()
    for _ in range(ticks // 10 or 1):
        Runner(tree, registry).run()
    run_us = (time.perf_counter() - start) / (ticks // 10 or 1) * 1e6
    return {"built_tick_us": round(built_us, 2), "hand_built_tick_us": round(hand_us, 2),
            "tick_cost_ratio": round(built_us / hand_us, 3), "full_run_us": round(run_us, 1)}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=200, help="edits measured per tree size")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args(argv)
    registry = registry_with_scripted_leaves()
    results = {}
    with tempfile.TemporaryDirectory() as folder:
        for size in (20, 500):
            tree = tree_of_size(size, registry)
            results[f"{tree.tbtn}_nodes"] = {
                "edit_rebuild_text": bench_edit(tree, registry, args.repeats if size == 20 else max(20, args.repeats // 4)),
                "png_render": bench_png(tree, registry, 20 if size == 20 else 5, folder),
                "ticks": bench_ticks(tree, registry, 2000 if size == 20 else 200),
            }
    if args.json:
        print(json.dumps(results, indent=2))
        return
    for name, r in results.items():
        e, p, t = r["edit_rebuild_text"], r["png_render"], r["ticks"]
        print(f"{name:>10}: edit+rebuild+text median {e['median_ms']} ms, p95 {e['p95_ms']} ms | "
              f"PNG median {p['median_ms']} ms, p95 {p['p95_ms']} ms | tick {t['built_tick_us']} us vs "
              f"hand-built {t['hand_built_tick_us']} us, ratio {t['tick_cost_ratio']} | whole run {t['full_run_us']} us")


if __name__ == "__main__":
    main()
