"""`btuf replay --view` end to end: the command serves the page, and a real headless Chromium follows the session.

The replay runs in a subprocess, as a user starts it. The test opens the
printed address, records every change of the step list from the DOM (a
MutationObserver on the list and its rows' status, so no state in between
is missed: the page redraws only what changed), presses Enter to start,
and reads what the page showed: the edit's steps, the run's colours tick by
tick, the failure beside its step, the conversation, the camera, and the
legend. Screenshots go to the test's tmp folder.
"""

from __future__ import annotations

import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

from .browser import chromium
from .test_browser import wait_for

ROOT = Path(__file__).resolve().parents[2]
TRANSCRIPT = """# replay: --scenario obstacle
add free arm and reach object
run it
add grasp object
"""
RECORD = """
window.__seen = [];
const record = () => window.__seen.push([...document.querySelectorAll('#tree li')].map(
    li => [li.dataset.id, li.firstChild.textContent, li.dataset.status, getComputedStyle(li).backgroundColor]));
new MutationObserver(record).observe(document.getElementById('tree'),
    {childList: true, subtree: true, attributes: true, attributeFilter: ['class', 'data-status']});
record();
"""
GREEN, RED, YELLOW = "rgb(183, 228, 199)", "rgb(244, 163, 163)", "rgb(255, 224, 138)"


def read_until(process: subprocess.Popen, pattern: str, timeout: float = 120.0) -> re.Match:
    """Lines of the command's output until one matches (the whole output so far is in the failure message)."""
    seen = []
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        line = process.stdout.readline()
        if not line:
            break
        seen.append(line)
        found = re.search(pattern, line)
        if found:
            return found
    raise AssertionError(f"no line matching {pattern!r} in:\n{''.join(seen)}")


@pytest.fixture()
def browser():
    driver = chromium()
    yield driver
    driver.quit()


def start_replay(tmp_path: Path, *extra: str) -> subprocess.Popen:
    transcript = tmp_path / "session.txt"
    transcript.write_text(TRANSCRIPT, encoding="utf-8")
    return subprocess.Popen(
        [sys.executable, "-m", "btuf_cli", "replay", str(transcript), "--scenario", "obstacle", "--view", *extra,
         "--session", str(tmp_path / "session"), "--store", str(tmp_path / "store")],
        cwd=ROOT, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1)


def test_the_page_follows_a_replay_edit_by_edit_and_tick_by_tick(browser, tmp_path):
    process = start_replay(tmp_path)
    try:
        url = read_until(process, r"View: (http://127\.0\.0\.1:\d+/\S+/)").group(1)
        browser.get(url)
        wait_for(browser, "return document.getElementById('connection').textContent == 'live'")
        legend = browser.find_element("id", "legend-panel").text
        assert "→" in legend and "?" in legend and "do these in order" in legend and "try these in order" in legend
        assert "done" in legend and "failed" in legend and "doing it now" in legend and "not reached" in legend
        browser.execute_script(RECORD)
        process.stdin.write("\n")  # start the replay
        process.stdin.flush()
        read_until(process, r"Press Enter to close the view")
        wait_for(browser, "return [...document.querySelectorAll('#tree li')].some(li => li.textContent.startsWith('[2. grasp object]'))")
        browser.save_screenshot(str(tmp_path / "after-replay.png"))
        seen = browser.execute_script("return window.__seen")

        def index(predicate) -> int:
            return next(i for i, rows in enumerate(seen) if predicate({text: (status, colour) for _, text, status, colour in rows}))

        edited = index(lambda rows: "[1. free arm]" in rows and "[2. reach object]" in rows)
        assert seen[edited][0][2] == ""  # an edit: nothing has run yet
        running = index(lambda rows: rows.get("[1. free arm]", ("",))[0] == "running")
        assert seen[running][[r[1] for r in seen[running]].index("[1. free arm]")][3] == YELLOW
        failed = index(lambda rows: rows.get("[2. reach object]", ("",))[0] == "failure")
        fixed = index(lambda rows: "[2. grasp object]" in rows)
        assert edited < running < failed < fixed
        ended = seen[fixed - 1]  # the run as it ended, just before the next edit
        rows = {text: colour for _, text, _, colour in ended}
        assert rows["[1. free arm]"] == GREEN and rows["[2. reach object]"] == RED
        assert ended[0][3] == RED  # the root follows the outcome: a failed run is never green at the top
        assert {status for _, _, status, _ in seen[fixed]} == {""}  # the edit after the run starts afresh

        page = browser.find_element("tag name", "body").text
        assert "an obstacle is in the way" in page  # the failure's reason, beside its step
        dialogue = browser.find_element("id", "dialogue").text
        assert "run it" in dialogue and "How should I handle this?" in dialogue and "Step 1: free arm." in dialogue
        assert browser.execute_script("return !document.getElementById('camera').hidden && "
                                      "document.getElementById('camera').naturalWidth == 320")
        process.stdin.write("\n")  # close the view: the session ends, and so does the server
        process.stdin.flush()
        assert process.wait(timeout=30) == 0
        wait_for(browser, "return document.getElementById('connection').textContent != 'live'")
    finally:
        if process.poll() is None:
            process.kill()
        process.wait(timeout=10)
