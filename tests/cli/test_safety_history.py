"""Issue 15: "Chat sessions and `chat_history` always go under $XDG_DATA_HOME/btuf, ignoring --store."

`test_safety` checks where the sessions go; this checks the typing history too, and that nothing at
all is written to the data folder when --store (or --sessions) says where.
"""

from __future__ import annotations

import os
import subprocess

import pytest

from .test_check import BTUF


@pytest.mark.parametrize("where", ["store", "sessions"])
def test_chat_history_and_sessions_stay_where_the_options_say(tmp_path, where):
    data = tmp_path / "data"
    env = dict(os.environ, XDG_DATA_HOME=str(data), HOME=str(tmp_path / "home"))
    options = ["--store", str(tmp_path / "store")]
    if where == "sessions":
        options += ["--sessions", str(tmp_path / "elsewhere")]
    done = subprocess.run([*BTUF, "chat", "--quiet", *options, "--session", "a"], input="add reach object\nquit\n",
                          capture_output=True, text=True, timeout=120, env=env)
    assert done.returncode == 0, done.stderr
    home = tmp_path / ("store" if where == "store" else "elsewhere")
    assert (home / "chat_history").is_file()
    assert (home / ("sessions/a" if where == "store" else "a") / "journal.jsonl").is_file()
    assert not data.exists() or not any(data.rglob("*")), sorted(data.rglob("*"))
