"""Live view benchmark: how soon the page shows an edit, the camera's frame rate, and the cost of watching.

Run with `.venv/bin/python tests/benchmarks/bench_view.py [--json] [--screenshot docs/view.png]`.

* **DOM latency**: a headless Chromium keeps the page open; the tree is edited
  `--edits` times (a step added each time) and the page records, with a
  MutationObserver, when the new step is in its DOM. Both clocks are the
  machine's wall clock (Python's `time.time`, the page's `Date.now`), so the
  difference is the whole path: state, SSE, JSON, the page's redraw.
  Target (issue 18): p95 under 100 ms.
* **Camera frames a second** during a run paced to real time (the obstacle
  scenario's failing run of pick_inspect_place). Target: at least 5.
* **Real-time factor with --fast** while the view renders frames. Target: at least 50x.
* **Memory**: peak RSS of this process (view, simulator, runs) and of a
  `btuf replay phase2.txt --view --fast` session in a subprocess.

It asserts nothing: the machine is shared and its load is printed beside the
numbers. Without Chromium the DOM part is left out, with the reason.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from btuf import AddAction, Runner, apply, files  # noqa: E402
from btuf_cli.live import LiveView  # noqa: E402
from skills import load_registry  # noqa: E402
from skills.world import SimWorld  # noqa: E402

WATCH = """
window.__shown = {};
new MutationObserver(() => {
  for (const li of document.querySelectorAll('#tree li')) {
    const m = li.textContent.match(/^\\[(\\d+)\\./);
    if (m && !(m[1] in window.__shown)) window.__shown[m[1]] = Date.now();
  }
}).observe(document.getElementById('tree'), {childList: true});
"""


def browser(width: int = 1100, height: int = 820):
    try:
        from selenium import webdriver
    except ImportError:
        return None, "selenium is not installed"
    binary, driver = shutil.which("chromium") or shutil.which("chromium-browser"), shutil.which("chromedriver")
    if not binary or not driver:
        return None, "Chromium and chromedriver are not installed"
    options = webdriver.ChromeOptions()
    options.binary_location = binary
    for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", f"--window-size={width},{height}",
                 f"--user-data-dir={tempfile.mkdtemp(prefix='btuf-bench-')}"):
        options.add_argument(flag)
    return webdriver.Chrome(options=options, service=webdriver.ChromeService(executable_path=driver)), ""


def wait(driver, script: str, timeout: float = 10.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = driver.execute_script(script)
        if value:
            return value
        time.sleep(0.01)
    raise TimeoutError(script)


def dom_latency(driver, registry, edits: int) -> list[float]:
    """Milliseconds from each edit to the page's DOM showing its new step."""
    from btuf import new_tree

    live = LiveView(registry, paced=False).start()
    try:
        tree = new_tree("latency")
        live.tree_changed(tree)
        driver.get(live.url)
        wait(driver, "return document.getElementById('connection').textContent == 'live'")
        driver.execute_script(WATCH)
        latencies = []
        for number in range(1, edits + 1):
            tree = apply(tree, AddAction("ReachObjectWithArm"), registry).tree
            pushed = time.time() * 1000
            live.tree_changed(tree)
            shown = wait(driver, f"return window.__shown['{number}']")
            latencies.append(max(0.0, shown - pushed))
            time.sleep(0.02)
        return latencies
    finally:
        live.close()


def paced_run(registry, driver=None, screenshot: Path | None = None) -> dict:
    """The failing obstacle run, paced to real time, with the page open when there is a browser."""
    tree = files.load(ROOT / "trees" / "pick_inspect_place.yaml", registry)
    world = SimWorld("obstacle")
    live = LiveView(registry, paced=True, title=tree.name).start()
    try:
        live.tree_changed(tree)
        if driver is not None:
            driver.get(live.url)
            wait(driver, "return document.getElementById('connection').textContent == 'live'")
        live.heard("run it")
        runner = Runner(tree, registry, context=world, world=world, on_tick=live.run_ticked)
        started = time.perf_counter()
        live.run_started(runner)
        frames = live.frames
        report = runner.run()
        wall = time.perf_counter() - started
        run_frames = live.frames - frames
        live.run_ended(runner, report)
        live.replied([f"{report.failed_node.capitalize()} failed. {report.reason} How should I handle this?"])
        if driver is not None and screenshot is not None:
            wait(driver, "return !document.getElementById('failure').hidden && !document.getElementById('camera').hidden")
            time.sleep(0.5)  # the last camera frame
            screenshot.parent.mkdir(parents=True, exist_ok=True)
            driver.save_screenshot(str(screenshot))
        return {"sim_s": report.sim_seconds, "wall_s": wall, "frames": run_frames, "fps": run_frames / wall,
                "outcome": report.outcome}
    finally:
        live.close()
        world.close()


def fast_run(registry) -> dict:
    """The successful base run with --fast: as quick as the machine goes, frames still rendered."""
    tree = files.load(ROOT / "trees" / "pick_inspect_place.yaml", registry)
    world = SimWorld("base")
    live = LiveView(registry, paced=False).start()
    try:
        runner = Runner(tree, registry, context=world, world=world, on_tick=live.run_ticked)
        live.run_started(runner)
        report = runner.run()
        live.run_ended(runner, report)
        bare_world = SimWorld("base")
        try:
            bare = Runner(tree, registry, context=bare_world, world=bare_world).run()
        finally:
            bare_world.close()
        return {"sim_s": report.sim_seconds, "wall_s": report.wall_seconds, "rtf": report.sim_seconds / report.wall_seconds,
                "frames": live.frames, "rtf_without_view": bare.sim_seconds / bare.wall_seconds}
    finally:
        live.close()
        world.close()


def replay_memory() -> float:
    """Peak RSS (MiB) of `btuf replay phase2.txt --view --fast`, measured inside that process."""
    code = ("import resource, sys; from btuf_cli.main import main; main(sys.argv[1:]); "
            "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, file=sys.stderr)")
    with tempfile.TemporaryDirectory() as scratch:
        done = subprocess.run(
            [sys.executable, "-c", code, "replay", str(ROOT / "tests" / "transcripts" / "phase2.txt"), "--scenario", "obstacle",
             "--tree", str(ROOT / "trees" / "pick_inspect_place.yaml"), "--view", "--fast", "--json",
             "--session", os.path.join(scratch, "s"), "--store", os.path.join(scratch, "t")],
            cwd=ROOT, stdin=subprocess.DEVNULL, capture_output=True, text=True,
            env={**os.environ, "PYTHONPATH": str(ROOT)}, check=False, timeout=600)
    return int(done.stderr.strip().splitlines()[-1]) / 1024


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--edits", type=int, default=60)
    parser.add_argument("--screenshot", type=Path, help="save a screenshot of the page after the paced run")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    registry = load_registry()
    load = os.getloadavg()[0]
    driver, why = browser()
    results: dict = {"load_average": load, "cpus": os.cpu_count()}
    try:
        if driver is not None:
            latencies = sorted(dom_latency(driver, registry, args.edits))
            results["dom_ms"] = {"p50": statistics.median(latencies), "p95": latencies[int(0.95 * (len(latencies) - 1))],
                                 "max": latencies[-1], "edits": len(latencies)}
        else:
            results["dom_ms"] = {"skipped": why}
        results["paced"] = paced_run(registry, driver, args.screenshot)
    finally:
        if driver is not None:
            driver.quit()
    results["fast"] = fast_run(registry)
    results["peak_rss_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    results["replay_view_peak_rss_mib"] = replay_memory()
    if args.json:
        print(json.dumps(results))
        return
    dom = results["dom_ms"]
    print(f"load average {load:.1f} on {results['cpus']} CPUs")
    if "p95" in dom:
        print(f"edit -> DOM: p50 {dom['p50']:.0f} ms, p95 {dom['p95']:.0f} ms, max {dom['max']:.0f} ms over {dom['edits']} edits "
              "(target p95 < 100 ms)")
    else:
        print(f"edit -> DOM: skipped ({dom['skipped']})")
    paced, fast = results["paced"], results["fast"]
    print(f"paced run: {paced['frames']} camera frames in {paced['wall_s']:.1f} s = {paced['fps']:.1f} a second "
          f"({paced['sim_s']:.1f} s simulated; target >= 5)")
    print(f"--fast run: {fast['rtf']:.0f}x real time while rendering {fast['frames']} frames "
          f"({fast['rtf_without_view']:.0f}x without the view; target >= 50x)")
    print(f"memory: this process {results['peak_rss_mib']:.0f} MiB peak; "
          f"'btuf replay phase2 --view --fast' {results['replay_view_peak_rss_mib']:.0f} MiB peak")


if __name__ == "__main__":
    main()
