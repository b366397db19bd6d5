"""Safe writes: regular files only, no link followed, no temp file left; private crash logs."""

from __future__ import annotations

import errno
import os
import re
import stat
import subprocess
import sys

import pytest

from btuf.errors import BTUFError, WriteFailed, WriteRefused
from btuf.safe_files import (
    check_writable, clean_temp_files, crash_log_path, temp_name, write_crash_log, write_regular_file,
)


def _leftovers(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


def test_writes_and_replaces_a_regular_file_keeping_its_permissions(tmp_path):
    target = tmp_path / "out" / "final.yaml"  # missing folders are made
    write_regular_file(target, b"one\n")
    os.chmod(target, 0o640)
    write_regular_file(target, b"two\n")
    assert target.read_bytes() == b"two\n"
    assert stat.S_IMODE(target.stat().st_mode) == 0o640
    assert _leftovers(target.parent) == []


def test_a_symlink_is_refused_and_its_target_untouched(tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("theirs")
    link = tmp_path / "out.yaml"
    link.symlink_to(victim)
    with pytest.raises(WriteRefused, match="symbolic link"):
        write_regular_file(link, b"ours")
    assert victim.read_text() == "theirs" and link.is_symlink()
    assert _leftovers(tmp_path) == []


def test_a_fifo_is_refused_without_hanging(tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(WriteRefused, match="FIFO"):
        write_regular_file(fifo, b"x")
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)


def test_a_folder_is_refused(tmp_path):
    (tmp_path / "dir").mkdir()
    with pytest.raises(WriteRefused, match="a folder"):
        write_regular_file(tmp_path / "dir", b"x")


def test_a_device_node_is_refused_not_replaced(tmp_path):
    # Issue 15: as root, `--out /dev/null` replaced /dev/null. A private node stands in for it.
    node = tmp_path / "null"
    try:
        os.mknod(node, stat.S_IFCHR | 0o666, os.makedev(1, 3))
    except (PermissionError, AttributeError):
        pytest.skip("making a device node needs root")
    with pytest.raises(WriteRefused, match="a device"):
        write_regular_file(node, b"x")
    assert stat.S_ISCHR(os.lstat(node).st_mode)


def test_dev_null_is_refused_by_the_check(tmp_path):
    with pytest.raises(WriteRefused, match="a device"):
        check_writable("/dev/null")


def test_a_parent_that_is_a_file_is_a_message(tmp_path):
    (tmp_path / "somefile").write_text("x")
    with pytest.raises(WriteRefused, match="is a file, not a folder"):
        write_regular_file(tmp_path / "somefile" / "x.yaml", b"x")


def test_a_failed_write_removes_its_temp_file_and_keeps_the_old_one(tmp_path, monkeypatch):
    target = tmp_path / "t.yaml"
    target.write_bytes(b"old")

    def full(fd, data):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "write", full)
    with pytest.raises(WriteFailed, match="no space left on the disk") as caught:
        write_regular_file(target, b"new")
    monkeypatch.undo()
    assert caught.value.errno == errno.ENOSPC
    assert target.read_bytes() == b"old" and _leftovers(tmp_path) == []


def test_an_interrupt_mid_write_removes_the_temp_file(tmp_path):
    def interrupted(path):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_regular_file(tmp_path / "t.yaml", b"new", before_replace=interrupted)
    assert list(tmp_path.iterdir()) == []


def test_temp_files_of_dead_writers_are_cleaned_and_nothing_else(tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    dead_pid = int(dead.stdout)
    stale = tmp_path / f".pick.yaml.{dead_pid}.0badf00d.tmp"
    old_style = tmp_path / f".pick.yaml.{dead_pid}.tmp"  # the name BTUF used before
    live = tmp_path / ".pick.yaml.1.0badf00d.tmp"  # pid 1 is alive: a save in progress
    mine = tmp_path / temp_name("pick.yaml")
    foreign = [tmp_path / "notes.tmp", tmp_path / f".notes.txt.{dead_pid}.tmp", tmp_path / "pick.yaml"]
    for path in (stale, old_style, live, mine, *foreign):
        path.write_text("x")
    removed = clean_temp_files(tmp_path)
    assert sorted(removed) == sorted([stale, old_style])
    assert all(p.exists() for p in (live, mine, *foreign))


def test_crash_logs_are_private_and_never_overwrite(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "state"))
    first = write_crash_log("Traceback one")
    second = write_crash_log("Traceback two")
    assert first != second
    assert re.fullmatch(rf"crash-\d{{8}}-\d{{6}}-{os.getpid()}(-\d+)?\.txt", first.name)
    assert first.parent == tmp_path / "state" / "btuf"
    assert stat.S_IMODE(first.stat().st_mode) == 0o600
    assert stat.S_IMODE(first.parent.stat().st_mode) == 0o700
    assert first.read_text() == "Traceback one" and second.read_text() == "Traceback two"


def test_a_crash_log_never_writes_through_a_planted_link(tmp_path, monkeypatch):
    # Issue 15: the crash log was a fixed name in $TMPDIR, written through symlinks.
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "state"))
    victim = tmp_path / "victim"
    victim.write_text("theirs")
    planned = crash_log_path()
    planned.parent.mkdir(parents=True, mode=0o700)
    planned.symlink_to(victim)
    written = write_crash_log("boom")
    assert victim.read_text() == "theirs" and written != planned and planned.is_symlink()


def test_a_crash_log_folder_that_is_a_link_is_refused(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "state"))
    (tmp_path / "elsewhere").mkdir()
    (tmp_path / "state").mkdir()
    (tmp_path / "state" / "btuf").symlink_to(tmp_path / "elsewhere")
    with pytest.raises(BTUFError, match="crash logs"):
        write_crash_log("boom")
    assert list((tmp_path / "elsewhere").iterdir()) == []


def test_a_relative_xdg_state_home_is_ignored(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_STATE_HOME", "relative/state")
    monkeypatch.setenv("HOME", str(tmp_path))
    assert crash_log_path().parent == tmp_path / ".local" / "state" / "btuf"
