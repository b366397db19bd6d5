"""`btuf chat` as a person sees it (issue 14's chat polish): the prompt after the reply, a goodbye on leaving, and a
run's narration in order, with no reset said before the failure."""

from __future__ import annotations

import os
import pty
import select
import shutil
import subprocess
import time
from pathlib import Path

from .test_check import BTUF

ROOT = Path(__file__).resolve().parents[2]


def _env(tmp_path: Path) -> dict[str, str]:
    return dict(os.environ, XDG_DATA_HOME=str(tmp_path / "data"), HOME=str(tmp_path))


def _store_with_phase1_tree(tmp_path: Path) -> Path:
    store = tmp_path / "store"
    store.mkdir()
    shutil.copy(ROOT / "trees" / "pick_inspect_place.yaml", store / "pick-inspect-place.yaml")
    return store


def _chat(tmp_path: Path, typed: str) -> subprocess.CompletedProcess:
    store = _store_with_phase1_tree(tmp_path)
    return subprocess.run([*BTUF, "chat", "--quiet", "--no-video", "--scenario", "obstacle", "--store", str(store)],
                          input=typed, capture_output=True, text=True, env=_env(tmp_path), timeout=300)


def _said(process: subprocess.CompletedProcess) -> list[str]:
    return [line.strip() for line in process.stdout.splitlines() if line.startswith("  ") and not line.startswith("  (")]


def test_piped_chat_narrates_in_order_and_says_goodbye_at_the_end(tmp_path):
    # The input ends after "run it": the chat lets the run finish, then leaves. (A "quit" piped in after "run it"
    # arrives while the arm moves, and a stop word then stops the arm first.)
    process = _chat(tmp_path, "load pick inspect place\nrun it\n")
    assert process.returncode == 0, process.stderr
    said = _said(process)
    failed = next(i for i, line in enumerate(said) if line.startswith("Step 2 failed."))
    assert said[failed - 2:failed] == ["Step 1: free arm.", "Step 2: reach object."]
    assert not any("reset" in line.lower() for line in said[:failed])  # "Final reset: reset." is not said
    assert said[-1] == "Goodbye."
    assert "Traceback" not in process.stdout + process.stderr


def test_quit_said_with_punctuation_leaves_with_a_goodbye(tmp_path):
    process = _chat(tmp_path, "load pick inspect place\nQuit.\n")
    assert process.returncode == 0, process.stderr
    said = _said(process)
    assert said[-1] == "Goodbye."
    assert not any("did not understand" in line for line in said)  # "Quit." leaves; it is not a phrase to the robot
    assert "Traceback" not in process.stdout + process.stderr


def _read_until(fd: int, wanted: bytes, count: int, limit: float = 120.0) -> bytes:
    """What the terminal shows until `wanted` has appeared `count` times (or the limit, so a hang fails, not waits)."""
    seen = b""
    end = time.monotonic() + limit
    while seen.count(wanted) < count and time.monotonic() < end:
        ready, _, _ = select.select([fd], [], [], 0.5)
        if ready:
            try:
                chunk = os.read(fd, 65536)
            except OSError:
                break
            if not chunk:
                break
            seen += chunk
    return seen


def test_at_a_terminal_the_prompt_comes_after_the_reply(tmp_path):
    main, child = pty.openpty()
    process = subprocess.Popen([*BTUF, "chat", "--quiet", "--no-video", "--store", str(tmp_path / "store")],
                               stdin=child, stdout=child, stderr=child, env=_env(tmp_path), close_fds=True)
    os.close(child)
    try:
        shown = _read_until(main, b"you> ", 1)
        os.write(main, b"add free arm\n")
        shown += _read_until(main, b"you> ", 1)
        os.write(main, b"quit\n")
        shown += _read_until(main, b"Goodbye.", 1)
        process.wait(timeout=60)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
        os.close(main)
    text = shown.decode("utf-8", "replace")
    reply = text.index("Added 'free arm' as step 1.")
    assert text.count("you> ") == 2 and text.index("you> ") < reply < text.rindex("you> ")
    assert text.rindex("you> ") > text.index("(picture:")  # after the whole reply, tree and picture included
    assert "Goodbye." in text and "Traceback" not in text
