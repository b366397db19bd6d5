"""Opening a session folder: owned, locked, cleaned only of BTUF's files, journaled."""

from __future__ import annotations

import pytest

from btuf import AddAction, History, new_tree
from btuf.errors import SessionLocked, WriteRefused
from btuf.session import JOURNAL_NAME, open_session

from .helpers import step_skills


def _teach(session, registry, skill="FreeArmFromUnderneathTable"):
    history = History.recover(session.journal, new_tree("t"))
    history.apply([AddAction(skill)], registry)
    return history


def test_a_fresh_replay_removes_only_its_own_earlier_files(tmp_path, registry):
    # Issue 15: `replay --session DIR` deleted DIR and everything in it, then exited 0.
    folder = tmp_path / "replay"
    with open_session(folder, fresh=True) as session:
        _teach(session, registry)
        picture = session.picture_path("001-tree")
        picture.write_bytes(b"png")
        picture.with_suffix(".dot").write_text("digraph {}")
    (folder / "notes.txt").write_text("the operator's notes")
    with open_session(folder, fresh=True) as session:
        assert History.recover(session.journal, new_tree("t")).undo_depth == 0  # started from nothing
    assert (folder / "notes.txt").read_text() == "the operator's notes"
    assert not (folder / "pictures").exists()


def test_a_foreign_folder_is_refused(tmp_path):
    (tmp_path / "trees").mkdir()
    (tmp_path / "trees" / "pick-and-place.yaml").write_text("saved")
    with pytest.raises(WriteRefused, match="did not write"):
        open_session(tmp_path / "trees", fresh=True)
    assert (tmp_path / "trees" / "pick-and-place.yaml").read_text() == "saved"


def test_a_second_writer_is_refused_but_may_look(tmp_path, registry):
    with open_session(tmp_path / "s") as first:
        _teach(first, registry)
        with pytest.raises(SessionLocked, match="open in another BTUF"):
            open_session(tmp_path / "s")
        with open_session(tmp_path / "s", read_only=True) as look:
            assert look.read_only
            assert step_skills(History.recover(look.journal, new_tree("t")).current) == ["FreeArmFromUnderneathTable"]
    with open_session(tmp_path / "s") as again:  # closed: free again, and resumed
        assert step_skills(History.recover(again.journal, new_tree("t")).current) == ["FreeArmFromUnderneathTable"]


def test_a_session_of_an_older_btuf_resumes_but_never_restarts(tmp_path, registry):
    old = tmp_path / "monday"
    with open_session(old) as session:
        _teach(session, registry)
    (old / ".btuf-owned").unlink()  # as an older BTUF left it: no marker
    with open_session(old) as session:
        assert History.recover(session.journal, new_tree("t")).undo_depth == 1
    (old / ".btuf-owned").unlink()
    with pytest.raises(WriteRefused):
        open_session(old, fresh=True)  # its journal is not recorded as BTUF's, so it is not removed
    assert (old / JOURNAL_NAME).exists()


def test_read_only_creates_nothing(tmp_path):
    with open_session(tmp_path / "none", read_only=True) as session:
        assert session.journal.records == []
    assert not (tmp_path / "none").exists()


def test_a_read_only_session_refuses_to_write_in_words(tmp_path, registry):
    from btuf.errors import SessionError

    with open_session(tmp_path / "s") as first:
        _teach(first, registry)
    with open_session(tmp_path / "s", read_only=True) as look:
        with pytest.raises(SessionError, match="read-only"):
            look.picture_path("001-tree")
