"""Live view benchmark: how soon the page shows an edit, the camera's frame rate, and the cost of watching.

Run with `.venv/bin/python tests/benchmarks/bench_view.py [--json] [--repeat N] [--screenshot docs/view.png]`.

* **DOM latency**: a headless Chromium keeps the page open; the tree is edited
  `--edits` times (a step added each time) and the page records, with a
  MutationObserver, when the new step is in its DOM. Both clocks are the
  machine's wall clock (Python's `time.time`, the page's `Date.now`), so the
  difference is the whole path: state, SSE, JSON, the page's redraw. The
  benchmark waits for each step inside the page (one async script), so it
  does not load the machine it measures by polling. Beside it: this
  process's CPU time per edit for the state and its JSON (load-independent).
  Target (issue 18): p95 under 100 ms.
* **Camera frames a second** during a run paced to real time (the obstacle
  scenario's failing run of pick_inspect_place), with the page open.
  Target: at least 5. Beside it: CPU time per frame in the simulation's
  process (the pose handed over) and in the camera's process (render + PNG).
* **Real-time factor with --fast** while the view renders frames for a
  listening page, over `--fast-runs` runs (median), in wall time and in this
  process's CPU time, and the same without the view. Target: at least 50x.
* **Memory**: peak RSS of this process (view, simulator, runs), of its camera
  process, and of a `btuf replay phase2.txt --view --fast` session in a
  subprocess (and of its camera process).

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
import socket
import subprocess
import sys
import tempfile
import threading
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


SHOWN = """
const [number, done] = arguments;
const check = () => window.__shown[number] ? done(window.__shown[number]) : setTimeout(check, 2);
check();
"""


def dom_latency(driver, registry, edits: int) -> tuple[list[float], float]:
    """Milliseconds from each edit to the page's DOM showing its new step; and CPU ms per edit for state + JSON."""
    from btuf import new_tree

    live = LiveView(registry, paced=False).start()
    try:
        tree = new_tree("latency")
        live.tree_changed(tree)
        driver.get(live.url)
        driver.set_script_timeout(10)
        wait(driver, "return document.getElementById('connection').textContent == 'live'")
        driver.execute_script(WATCH)
        latencies, trees = [], []
        for number in range(1, edits + 1):
            tree = apply(tree, AddAction("ReachObjectWithArm"), registry).tree
            trees.append(tree)
            pushed = time.time() * 1000
            live.tree_changed(tree)
            shown = driver.execute_async_script(SHOWN, str(number))
            latencies.append(max(0.0, shown - pushed))
            time.sleep(0.02)
        started = time.process_time()
        for tree in trees:  # the server's own work per edit, again, without the browser
            live.state.show_tree(tree)
            live.state.encoded()
        return latencies, (time.process_time() - started) * 1000 / len(trees)
    finally:
        live.close()


class Listener:
    """A page's event stream on a raw socket, read and dropped in a thread: someone is watching."""

    def __init__(self, live: LiveView) -> None:
        self.sock = socket.create_connection(("127.0.0.1", live.server.port), timeout=30)
        self.sock.sendall(f"GET /{live.server.token}/events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n".encode())
        self.sock.recv(1)
        threading.Thread(target=self._drain, daemon=True).start()

    def _drain(self) -> None:
        try:
            while self.sock.recv(65536):
                pass
        except OSError:
            pass

    def close(self) -> None:
        self.sock.close()


def paced_run(registry, driver=None, screenshot: Path | None = None) -> dict:
    """The failing obstacle run, paced to real time, with the page open when there is a browser."""
    tree = files.load(ROOT / "trees" / "pick_inspect_place.yaml", registry)
    world = SimWorld("obstacle")
    live = LiveView(registry, paced=True, title=tree.name).start()
    try:
        live.tree_changed(tree)
        listener = None
        if driver is not None:
            driver.get(live.url)
            wait(driver, "return document.getElementById('connection').textContent == 'live'")
        else:
            listener = Listener(live)
        live.show_world(world)  # the session's first frame; the camera's process has started by the run
        live.settle()
        live.heard("run it")
        runner = Runner(tree, registry, context=world, world=world, on_tick=live.run_ticked)
        started = time.perf_counter()
        live.run_started(runner)
        frames, cpu, child = live.frames, live.frame_cpu_seconds, live.renderer.child_cpu_seconds
        report = runner.run()
        wall = time.perf_counter() - started
        live.settle()
        run_frames = live.frames - frames
        live.run_ended(runner, report)
        live.replied([f"{report.failed_node.capitalize()} failed. {report.reason} How should I handle this?"])
        if driver is not None and screenshot is not None:
            wait(driver, "return !document.getElementById('failure').hidden && !document.getElementById('camera').hidden")
            time.sleep(0.5)  # the last camera frame
            screenshot.parent.mkdir(parents=True, exist_ok=True)
            driver.save_screenshot(str(screenshot))
        if listener is not None:
            listener.close()
        return {"sim_s": report.sim_seconds, "wall_s": wall, "frames": run_frames, "fps": run_frames / wall,
                "outcome": report.outcome, "apart": live.rendering_apart,
                "sim_cpu_ms_per_frame": (live.frame_cpu_seconds - cpu) * 1000 / max(1, run_frames),
                "camera_cpu_ms_per_frame": (live.renderer.child_cpu_seconds - child) * 1000 / max(1, run_frames)}
    finally:
        live.close()
        world.close()


def fast_run(registry, runs: int) -> dict:
    """The successful base run with --fast, `runs` times: as quick as the machine goes, frames rendered for a page."""
    tree = files.load(ROOT / "trees" / "pick_inspect_place.yaml", registry)
    live = LiveView(registry, paced=False).start()
    listener = Listener(live)
    viewed, bare, frames = [], [], []
    try:
        for _ in range(runs):
            world = SimWorld("base")
            try:
                live.show_world(world)
                live.settle()
                shown = live.frames
                runner = Runner(tree, registry, context=world, world=world, on_tick=live.run_ticked)
                cpu = time.process_time()
                live.run_started(runner)
                report = runner.run()
                live.run_ended(runner, report)
                cpu = time.process_time() - cpu
                live.settle()
                viewed.append((report.sim_seconds / report.wall_seconds, report.sim_seconds / cpu))
                frames.append(live.frames - shown)
            finally:
                world.close()
            bare_world = SimWorld("base")
            try:
                cpu = time.process_time()
                report = Runner(tree, registry, context=bare_world, world=bare_world).run()
                bare.append((report.sim_seconds / report.wall_seconds, report.sim_seconds / (time.process_time() - cpu)))
            finally:
                bare_world.close()
        median = lambda pairs, i: statistics.median(p[i] for p in pairs)  # noqa: E731
        return {"sim_s": report.sim_seconds, "runs": runs, "rtf": median(viewed, 0), "rtf_cpu": median(viewed, 1),
                "rtf_each": [round(v[0]) for v in viewed], "frames": statistics.median(frames),
                "rtf_without_view": median(bare, 0), "rtf_cpu_without_view": median(bare, 1), "apart": live.rendering_apart,
                "camera_peak_rss_mib": live.renderer.peak_rss_mib() if live.renderer is not None else None}
    finally:
        listener.close()
        live.close()


def replay_memory() -> tuple[float, float | None]:
    """Peak RSS (MiB) of `btuf replay phase2.txt --view --fast`, measured inside that process, and of its camera process."""
    code = ("import resource, sys\n"
            "import skills.camera as camera\n"
            "close = camera.CameraProcess.close\n"
            "def closing(self):\n"
            "    close(self)\n"
            "    print('camera', self.last_peak_rss_mib, file=sys.stderr)\n"
            "camera.CameraProcess.close = closing\n"
            "from btuf_cli.main import main\n"
            "main(sys.argv[1:])\n"
            "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, file=sys.stderr)\n")
    with tempfile.TemporaryDirectory() as scratch:
        done = subprocess.run(
            [sys.executable, "-c", code, "replay", str(ROOT / "tests" / "transcripts" / "phase2.txt"), "--scenario", "obstacle",
             "--tree", str(ROOT / "trees" / "pick_inspect_place.yaml"), "--view", "--fast", "--json",
             "--session", os.path.join(scratch, "s"), "--store", os.path.join(scratch, "t")],
            cwd=ROOT, stdin=subprocess.DEVNULL, capture_output=True, text=True,
            env={**os.environ, "PYTHONPATH": str(ROOT)}, check=False, timeout=600)
    lines = done.stderr.strip().splitlines()
    cameras = [float(line.split()[1]) for line in lines if line.startswith("camera ") and line.split()[1] != "None"]
    return int(lines[-1]) / 1024, max(cameras, default=None)


def measure(registry, args) -> dict:
    load = os.getloadavg()
    driver, why = browser()
    results: dict = {"load_average": load[0], "load_before": load, "cpus": os.cpu_count()}
    try:
        if driver is not None:
            latencies, cpu = dom_latency(driver, registry, args.edits)
            latencies.sort()
            results["dom_ms"] = {"p50": statistics.median(latencies), "p95": latencies[int(0.95 * (len(latencies) - 1))],
                                 "max": latencies[-1], "edits": len(latencies), "server_cpu_ms_per_edit": cpu}
        else:
            results["dom_ms"] = {"skipped": why}
        results["paced"] = paced_run(registry, driver, args.screenshot)
    finally:
        if driver is not None:
            driver.quit()
    results["fast"] = fast_run(registry, args.fast_runs)
    results["peak_rss_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    results["replay_view_peak_rss_mib"], results["replay_camera_peak_rss_mib"] = replay_memory()
    results["load_after"] = os.getloadavg()
    return results


def report(results: dict) -> None:
    dom, paced, fast = results["dom_ms"], results["paced"], results["fast"]
    before, after = results["load_before"], results["load_after"]
    print(f"load average {before[0]:.1f} before, {after[0]:.1f} after, on {results['cpus']} CPUs")
    if "p95" in dom:
        verdict = "met" if dom["p95"] < 100 else "MISSED"
        print(f"  edit -> DOM: p95 {dom['p95']:.0f} ms, p50 {dom['p50']:.0f} ms, max {dom['max']:.0f} ms over {dom['edits']} "
              f"edits (target p95 < 100 ms: {verdict}); state + JSON {dom['server_cpu_ms_per_edit']:.2f} ms CPU an edit")
    else:
        print(f"  edit -> DOM: skipped ({dom['skipped']})")
    where = "its own process" if paced["apart"] else "the run loop"
    print(f"  paced run: {paced['fps']:.2f} camera frames a second ({paced['frames']} in {paced['wall_s']:.1f} s, "
          f"{paced['sim_s']:.1f} s simulated; target >= 5: {'met' if paced['fps'] >= 5 else 'MISSED'}); "
          f"CPU a frame: {paced['sim_cpu_ms_per_frame']:.2f} ms in the simulation, "
          f"{paced['camera_cpu_ms_per_frame']:.1f} ms rendering in {where}")
    print(f"  --fast run: {fast['rtf']:.0f}x real time while rendering {fast['frames']:.0f} frames a run "
          f"(median of {fast['runs']}: {fast['rtf_each']}; target >= 50x: {'met' if fast['rtf'] >= 50 else 'MISSED'}); "
          f"{fast['rtf_cpu']:.0f}x by this process's CPU time; without the view {fast['rtf_without_view']:.0f}x, "
          f"{fast['rtf_cpu_without_view']:.0f}x by CPU")
    camera = fast["camera_peak_rss_mib"]
    replay_camera = results["replay_camera_peak_rss_mib"]
    print(f"  memory (peak RSS): this process {results['peak_rss_mib']:.0f} MiB + its camera process "
          f"{camera or 0:.0f} MiB; 'btuf replay phase2 --view --fast' {results['replay_view_peak_rss_mib']:.0f} MiB "
          f"+ its camera process {replay_camera or 0:.0f} MiB")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--edits", type=int, default=60)
    parser.add_argument("--fast-runs", type=int, default=5)
    parser.add_argument("--repeat", type=int, default=1, help="measure it all N times (the machine is shared)")
    parser.add_argument("--screenshot", type=Path, help="save a screenshot of the page after the paced run")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    registry = load_registry()
    for _ in range(args.repeat):
        results = measure(registry, args)
        if args.json:
            print(json.dumps(results), flush=True)
        else:
            report(results)
            sys.stdout.flush()


if __name__ == "__main__":
    main()
