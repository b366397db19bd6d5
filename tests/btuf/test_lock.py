"""One writer per session, tested with two real processes."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap

import pytest

from btuf.errors import SessionError, SessionLocked
from btuf.lock import LOCK_NAME, lock_session

HOLDER = textwrap.dedent(
    """
    import sys
    from btuf.lock import lock_session

    lock = lock_session(sys.argv[1])
    print("LOCKED", flush=True)
    sys.stdin.readline()  # hold it until killed
    """
)


def test_a_second_process_is_refused_and_a_crash_releases_the_lock(tmp_path):
    # Issue 15: two `btuf chat --session S` at once were not refused, and their histories interleaved.
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    child = subprocess.Popen([sys.executable, "-c", HOLDER, str(tmp_path)], stdin=subprocess.PIPE,
                             stdout=subprocess.PIPE, text=True, env=env)
    try:
        assert child.stdout.readline().strip() == "LOCKED"
        with pytest.raises(SessionLocked, match=rf"open in another BTUF \(pid {child.pid}\)") as caught:
            lock_session(tmp_path)
        assert caught.value.pid == child.pid
    finally:
        os.kill(child.pid, signal.SIGKILL)  # a crash: the holder never releases anything itself
        child.wait()
    with lock_session(tmp_path) as lock:  # the OS dropped the lock with the process
        assert lock.held
        assert (tmp_path / LOCK_NAME).read_text().strip() == str(os.getpid())


def test_the_same_process_cannot_open_a_session_twice(tmp_path):
    with lock_session(tmp_path):
        with pytest.raises(SessionLocked, match=rf"pid {os.getpid()}"):
            lock_session(tmp_path)


def test_release_is_idempotent_and_frees_the_session(tmp_path):
    lock = lock_session(tmp_path)
    lock.release()
    lock.release()
    assert not lock.held
    with lock_session(tmp_path) as again:  # another open file: flock would refuse it if still held
        assert again.held
    assert (tmp_path / LOCK_NAME).read_text() == ""  # no stale pid left for the next reader


def test_a_symlinked_lock_file_is_refused(tmp_path):
    victim = tmp_path / "victim"
    victim.write_text("theirs")
    (tmp_path / "s").mkdir()
    (tmp_path / "s" / LOCK_NAME).symlink_to(victim)
    with pytest.raises(SessionError, match="symbolic link"):
        lock_session(tmp_path / "s")
    assert victim.read_text() == "theirs"
