"""Issue 15 at the command line: lose nothing, delete nothing, follow no link, and every input a clean answer."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from btuf import TreeStore, files, new_tree

from .test_check import BTUF, btuf

ROOT = Path(__file__).resolve().parents[2]
SHORT = ROOT / "tests" / "transcripts" / "crash" / "before.txt"


def transcript(tmp_path, *lines) -> Path:
    path = tmp_path / "t.txt"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def one_line_refusal(result) -> str:
    assert result.returncode == 1, result.stdout + result.stderr
    assert "Traceback" not in result.stderr and len(result.stderr.strip().splitlines()) == 1, result.stderr
    return result.stderr


# -- never delete what BTUF did not create --------------------------------------------------------------


def test_replay_refuses_a_foreign_session_folder_and_deletes_nothing(tmp_path):
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "thesis.tex").write_text("years of work")
    result = btuf("replay", transcript(tmp_path, "add reach object"), "--session", folder, "--store", tmp_path / "store")
    assert "did not write" in one_line_refusal(result)
    assert (folder / "thesis.tex").read_text() == "years of work"


def test_replay_with_session_equal_to_store_never_deletes_trees(tmp_path):
    store = tmp_path / "trees"
    TreeStore(store).save(new_tree("pick place"))
    result = btuf("replay", transcript(tmp_path, "add reach object"), "--session", store, "--store", store)
    one_line_refusal(result)
    assert (store / "pick-place.yaml").exists()


def test_a_fresh_replay_cleans_only_its_own_files(tmp_path):
    session = tmp_path / "s"
    lines = transcript(tmp_path, "add reach object")
    first = btuf("replay", lines, "--session", session, "--store", tmp_path / "store")
    assert first.returncode == 0, first.stderr
    (session / "notes.txt").write_text("mine")
    again = btuf("replay", lines, "--session", session, "--store", tmp_path / "store", "--json")
    assert again.returncode == 0, again.stderr
    assert (session / "notes.txt").read_text() == "mine"
    assert json.loads(again.stdout)["ac"] == 1  # started afresh: the old journal was BTUF's and went


def test_demo_refuses_a_foreign_out_folder(tmp_path):
    (tmp_path / "store").mkdir()
    (tmp_path / "store" / "keep.yaml").write_text("not BTUF's")
    (tmp_path / "phase1").mkdir()
    result = btuf("demo", "--out", tmp_path)
    assert "did not write" in one_line_refusal(result)
    assert (tmp_path / "store" / "keep.yaml").read_text() == "not BTUF's"


# -- one writer per session -----------------------------------------------------------------------------


def chat(tmp_path, *args):
    return subprocess.Popen([*BTUF, "chat", "--quiet", "--store", str(tmp_path / "store"), *args],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def wait_for(process, text, timeout=60):
    seen, deadline = "", time.time() + timeout
    while text not in seen and time.time() < deadline:
        line = process.stdout.readline()
        if not line:
            break
        seen += line
    return seen


def test_a_second_chat_on_one_session_is_refused_and_may_look_read_only(tmp_path):
    first = chat(tmp_path, "--session", "monday")
    try:
        first.stdin.write("add reach object\n")
        first.stdin.flush()
        assert "Added 'reach object'" in wait_for(first, "Added 'reach object'")
        second = subprocess.run([*BTUF, "chat", "--quiet", "--store", str(tmp_path / "store"), "--session", "monday"],
                                input="add grasp object\nquit\n", capture_output=True, text=True, timeout=120)
        assert f"this session is open in another btuf (pid {first.pid})" in one_line_refusal(second).lower()
        look = subprocess.run([*BTUF, "chat", "--quiet", "--store", str(tmp_path / "store"), "--session", "monday",
                               "--read-only"], input="show the tree\nadd grasp object\nquit\n",
                              capture_output=True, text=True, timeout=120)
        assert look.returncode == 0, look.stderr
        assert "reach object" in look.stdout and "read-only" in look.stdout
        first.stdin.write("add lift object\nquit\n")
        first.stdin.flush()
        out, _ = first.communicate(timeout=120)
    finally:
        first.kill()
    assert "Added 'lift object' as step 2." in out  # A's edits are A's alone: the read-only look changed nothing
    journal = (tmp_path / "store" / "sessions" / "monday" / "journal.jsonl").read_text()
    assert "grasp" not in journal


def test_sessions_live_beside_the_store_or_in_sessions_dir(tmp_path):
    done = subprocess.run([*BTUF, "chat", "--quiet", "--store", str(tmp_path / "store"), "--session", "a"],
                          input="add reach object\nquit\n", capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "store" / "sessions" / "a" / "journal.jsonl").exists()
    done = subprocess.run([*BTUF, "chat", "--quiet", "--store", str(tmp_path / "store"), "--session", "b",
                           "--sessions", str(tmp_path / "elsewhere")], input="quit\n", capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0 and (tmp_path / "elsewhere" / "b" / "journal.jsonl").exists()


@pytest.mark.parametrize("name", ["../../x", "/etc", "", "a" * 300, "a/b", ".."])
def test_session_names_are_names_not_paths(tmp_path, name):
    result = subprocess.run([*BTUF, "chat", "--quiet", "--store", str(tmp_path / "store"), "--session", name],
                            input="quit\n", capture_output=True, text=True, timeout=60)
    one_line_refusal(result)
    assert not (tmp_path / "x").exists()


def test_a_piped_chat_that_says_quit_while_stdin_stays_open_exits_cleanly(tmp_path):
    process = chat(tmp_path, "--session", "q")
    try:
        process.stdin.write("add reach object\nquit\n")
        process.stdin.flush()  # and stdin stays open: the reader thread is still blocked reading it
        process.wait(timeout=120)
        out, err = process.stdout.read(), process.stderr.read()
    finally:
        process.kill()
    assert process.returncode == 0, err
    assert "Fatal Python error" not in err and "Goodbye." in out


# -- the journal ---------------------------------------------------------------------------------------


def test_a_damaged_line_stops_the_reopen_and_session_repair_keeps_every_intact_record(tmp_path):
    done = subprocess.run([*BTUF, "chat", "--quiet", "--store", str(tmp_path / "store"), "--session", "s"],
                          input="add reach object\nadd grasp object\nadd lift object\nquit\n",
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    journal = tmp_path / "store" / "sessions" / "s" / "journal.jsonl"
    lines = journal.read_bytes().splitlines(keepends=True)
    lines[2] = lines[2].replace(b"grasp", b"grisp")  # damaged in the middle: its checksum no longer matches
    journal.write_bytes(b"".join(lines))
    reopened = subprocess.run([*BTUF, "chat", "--quiet", "--store", str(tmp_path / "store"), "--session", "s"],
                              input="quit\n", capture_output=True, text=True, timeout=120)
    message = one_line_refusal(reopened)
    assert "line 3" in message and f"btuf session repair s --store {tmp_path / 'store'}" in message
    assert journal.read_bytes() == b"".join(lines)  # nothing truncated
    repaired = btuf("session", "repair", "s", "--store", tmp_path / "store")
    assert repaired.returncode == 0, repaired.stderr
    assert "kept 3 intact records" in repaired.stdout and "line 3" in repaired.stdout
    assert (journal.parent / "journal.jsonl.damaged-1").read_bytes() == b"".join(lines)
    again = subprocess.run([*BTUF, "chat", "--quiet", "--store", str(tmp_path / "store"), "--session", "s"],
                           input="show the tree\nquit\n", capture_output=True, text=True, timeout=120)
    assert again.returncode == 0 and "lift object" in again.stdout


def test_a_symlinked_journal_is_refused(tmp_path):
    target = tmp_path / "victim.txt"
    target.write_text("precious")
    folder = tmp_path / "store" / "sessions" / "s"
    folder.mkdir(parents=True)
    (folder / "journal.jsonl").symlink_to(target)
    result = subprocess.run([*BTUF, "chat", "--quiet", "--store", str(tmp_path / "store"), "--session", "s"],
                            input="add reach object\nquit\n", capture_output=True, text=True, timeout=60)
    assert "symbolic link" in one_line_refusal(result)
    assert target.read_text() == "precious"


# -- writes where they should go -----------------------------------------------------------------------


def test_the_crash_log_is_per_user_and_never_a_shared_fixed_name(tmp_path, monkeypatch, capsys):
    from btuf_cli import main as cli

    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "state"))
    monkeypatch.setenv("TMPDIR", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()

    def boom(args):
        raise RuntimeError("a bug")

    parser = cli.build_parser
    monkeypatch.setattr(cli, "build_parser", lambda: _with_func(parser(), boom))
    assert cli.main(["check", "x.yaml"]) == 70
    err = capsys.readouterr().err
    logs = list((tmp_path / "state" / "btuf").glob("crash-*.txt"))
    assert len(logs) == 1 and str(logs[0]) in err and "RuntimeError: a bug" in logs[0].read_text()
    assert oct(logs[0].stat().st_mode & 0o777) == "0o600"
    assert not list((tmp_path / "tmp").iterdir())


def _with_func(parser, func):
    real = parser.parse_args
    parser.parse_args = lambda argv=None: _set(real(argv), func)
    return parser


def _set(args, func):
    args.func = func
    return args


def test_out_onto_a_fifo_or_a_folder_is_refused_before_the_replay(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    for target in (fifo, tmp_path):
        result = btuf("replay", transcript(tmp_path, "add reach object"), "--session", tmp_path / "s",
                      "--store", tmp_path / "store", "--out", target)
        one_line_refusal(result)
    assert Path(fifo).is_fifo()


def test_out_dev_null_is_left_alone():
    before = os.stat("/dev/null")
    result = btuf("replay", SHORT, "--session", "/tmp/w15-nonexistent-session-for-test", "--out", "/dev/null")
    assert "a device" in one_line_refusal(result)
    after = os.stat("/dev/null")
    assert (before.st_ino, before.st_rdev) == (after.st_ino, after.st_rdev)


# -- inputs ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("make", ["fifo", "dev-zero", "folder"])
def test_replay_reads_regular_files_only_and_at_once(tmp_path, make):
    path = {"dev-zero": Path("/dev/zero"), "folder": tmp_path}.get(make, tmp_path / "fifo")
    if make == "fifo":
        os.mkfifo(path)
    started = time.time()
    result = btuf("replay", path, "--session", tmp_path / "s", "--store", tmp_path / "store")
    assert "not a regular file" in one_line_refusal(result)
    assert time.time() - started < 30


def test_a_missing_wav_is_one_failed_turn_and_the_replay_goes_on(tmp_path):
    lines = transcript(tmp_path, "@missing.wav", "add reach object")
    result = btuf("replay", lines, "--session", tmp_path / "s", "--store", tmp_path / "store", "--json")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert "There is no audio file" in report["dialogue"][0]["reply"] and report["ac"] == 1


# -- saving ---------------------------------------------------------------------------------------------


def test_saving_over_a_saved_tree_asks_and_the_previous_version_loads(tmp_path):
    store = tmp_path / "store"
    first = btuf("replay", transcript(tmp_path, "add reach object", "add grasp object", "add lift object",
                                      "save as Pick & Place"), "--session", tmp_path / "a", "--store", store)
    assert first.returncode == 0, first.stderr
    lines = transcript(tmp_path, "add free arm", "save as pick place",
                       "< /'pick place' is already saved \\(3 steps, .*pick-place.yaml\\); replace it\\?/",
                       "no", "save as PICK-PLACE!!", "< already saved", "yes", "< Saved as", "load the previous pick place",
                       "< Loaded the version of 'pick place' saved before the last")
    second = btuf("replay", lines, "--session", tmp_path / "b", "--store", store, "--check")
    assert second.returncode == 0, second.stdout
    assert TreeStore(store).versions("pick place") == [1]
    forced = btuf("replay", transcript(tmp_path, "add free arm", "save as pick place"), "--session", tmp_path / "c",
                  "--store", store, "--force", "--json")
    assert "Saved as 'pick place'" in json.loads(forced.stdout)["dialogue"][-1]["reply"]


# -- check -----------------------------------------------------------------------------------------------


def test_check_warns_about_no_steps_and_a_goal_already_met(tmp_path, registry):
    from btuf import AddAction, AddCondition, apply_all

    empty = files.save(new_tree("nothing"), tmp_path / "empty.yaml")
    met = files.save(apply_all(new_tree("met"), [AddCondition("ObstacleRemoved"), AddAction("ReachObjectWithArm")],
                               registry).tree, tmp_path / "met.yaml")
    assert "warning: The tree has no steps" in btuf("check", empty).stdout
    base = btuf("check", met, "--json")
    assert base.returncode == 0 and "already holds at the start" in json.loads(base.stdout)["warnings"][0]
    assert json.loads(btuf("check", met, "--json", "--scenario", "obstacle").stdout)["warnings"] == []


def test_a_read_only_look_exports_nothing(tmp_path):
    store = tmp_path / "store"
    made = subprocess.run([*BTUF, "chat", "--quiet", "--store", str(store), "--session", "tuesday"],
                          input="add reach object\nquit\n", capture_output=True, text=True, timeout=120)
    assert made.returncode == 0, made.stderr
    look = subprocess.run([*BTUF, "chat", "--quiet", "--store", str(store), "--session", "tuesday", "--read-only"],
                          input="export the tree\nquit\n", capture_output=True, text=True, timeout=120)
    assert look.returncode == 0, look.stderr
    assert "read-only" in look.stdout and "Exported" not in look.stdout and "Traceback" not in look.stderr
    assert not (store / "sessions" / "tuesday" / "export").exists()
