"""Owned folders: made fresh or marked, foreign folders refused, cleaning removes only BTUF's files."""

from __future__ import annotations

import os

import pytest

from btuf.errors import WriteRefused
from btuf.owned import MARKER, OwnedFolder


def _names(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def test_a_new_folder_is_made_with_a_marker_and_reused(tmp_path):
    folder = OwnedFolder.claim(tmp_path / "session")
    assert (tmp_path / "session" / MARKER).is_file()
    folder.file("journal.jsonl").write_text("x")
    again = OwnedFolder.claim(tmp_path / "session")
    assert again.recorded == {"journal.jsonl": "file"}


def test_an_empty_folder_is_taken(tmp_path):
    OwnedFolder.claim(tmp_path)
    assert (tmp_path / MARKER).exists()


def test_a_foreign_folder_is_refused_and_left_alone(tmp_path):
    # Issue 15: `btuf replay T --session DIR` deleted DIR and everything in it.
    (tmp_path / "thesis.tex").write_text("years of work")
    (tmp_path / "\x1b[2Jx").write_text("a name with an escape")
    with pytest.raises(WriteRefused, match=r"already holds files BTUF did not write \(x, thesis.tex\)"):
        OwnedFolder.claim(tmp_path)
    assert _names(tmp_path) == ["\x1b[2Jx", "thesis.tex"]


def test_a_folder_of_an_older_btuf_can_be_adopted_without_recording_its_files(tmp_path):
    (tmp_path / "journal.jsonl").write_text("old session")
    folder = OwnedFolder.claim(tmp_path, adopt={"journal.jsonl", "pictures", "session.lock"})
    assert folder.recorded == {}
    folder.clean()
    assert (tmp_path / "journal.jsonl").read_text() == "old session"


def test_links_and_files_are_refused_as_folders(tmp_path):
    (tmp_path / "real").mkdir()
    (tmp_path / "link").symlink_to(tmp_path / "real")
    with pytest.raises(WriteRefused, match="symbolic link"):
        OwnedFolder.claim(tmp_path / "link")
    (tmp_path / "file").write_text("x")
    with pytest.raises(WriteRefused, match="is a file"):
        OwnedFolder.claim(tmp_path / "file")
    with pytest.raises(WriteRefused, match="a part of that path is a file"):
        OwnedFolder.claim(tmp_path / "file" / "session")
    assert list((tmp_path / "real").iterdir()) == []


def test_cleaning_removes_only_recorded_files(tmp_path):
    folder = OwnedFolder.claim(tmp_path / "s")
    folder.file("journal.jsonl").write_text("j")
    folder.file("pictures/001-tree.png").write_text("p")
    (tmp_path / "s" / "mine.txt").write_text("placed there by the user")
    (tmp_path / "s" / "pictures" / "keep.png").write_text("the user's")
    removed = folder.clean()
    assert sorted(p.name for p in removed) == ["001-tree.png", "journal.jsonl"]
    assert _names(tmp_path / "s") == [MARKER, "mine.txt", "pictures", "pictures/keep.png"]
    # The folder is still BTUF's, and what it could not remove stays recorded.
    assert OwnedFolder.claim(tmp_path / "s").recorded == {"pictures": "dir"}


def test_cleaning_removes_the_folders_it_made_once_empty(tmp_path):
    folder = OwnedFolder.claim(tmp_path / "s")
    folder.file("pictures/a/001.png").write_text("p")
    folder.clean()
    assert _names(tmp_path / "s") == [MARKER]


def test_a_recorded_file_replaced_by_a_link_loses_only_the_link(tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("theirs")
    folder = OwnedFolder.claim(tmp_path / "s")
    path = folder.file("final.yaml")
    path.symlink_to(victim)
    folder.clean()
    assert victim.read_text() == "theirs" and not os.path.lexists(path)


def test_paths_outside_the_folder_are_refused(tmp_path):
    folder = OwnedFolder.claim(tmp_path / "s")
    for bad in ("../escape.txt", "/etc/passwd", "a/../../b", MARKER):
        with pytest.raises(WriteRefused):
            folder.file(bad)
    assert folder.file(tmp_path / "s" / "inside.txt") == tmp_path / "s" / "inside.txt"  # absolute, but inside


def test_a_link_inside_is_never_written_through(tmp_path):
    (tmp_path / "elsewhere").mkdir()
    folder = OwnedFolder.claim(tmp_path / "s")
    (tmp_path / "s" / "pictures").symlink_to(tmp_path / "elsewhere")
    with pytest.raises(WriteRefused, match="not a folder"):
        folder.file("pictures/001.png")


def test_a_demo_folder_keeps_unrelated_files_in_its_sessions_and_store(tmp_path):
    # Issue 15: `btuf demo --out DIR` deleted DIR/phase1, DIR/phase2 and DIR/store/*.yaml*, unrelated files too.
    out = OwnedFolder.claim(tmp_path / "demo")
    for phase in ("phase1", "phase2"):
        session = out.folder(phase)
        session.file("journal.jsonl").write_text("j")
    store = out.folder("store")
    store.file("pick-and-place.yaml").write_text("t")
    (tmp_path / "demo" / "phase1" / "notes.txt").write_text("mine")
    (tmp_path / "demo" / "store" / "my-tree.yaml").write_text("mine")
    (tmp_path / "demo" / "store" / "my-tree.yaml.bak").write_text("mine")
    out.clean()
    assert _names(tmp_path / "demo") == [
        MARKER, "phase1", f"phase1/{MARKER}", "phase1/notes.txt",
        "store", f"store/{MARKER}", "store/my-tree.yaml", "store/my-tree.yaml.bak",
    ]
    again = OwnedFolder.claim(tmp_path / "demo")  # and it can be used again at once
    again.folder("phase2").file("journal.jsonl").write_text("j")


def test_a_session_and_a_store_in_one_folder_keep_the_saved_trees(tmp_path):
    # Issue 15: with --session equal to --store, replay deleted the saved trees too.
    shared = OwnedFolder.claim(tmp_path / "both")
    shared.file("journal.jsonl").write_text("j")
    (tmp_path / "both" / "pick-and-place.yaml").write_text("saved by someone")
    shared.clean()
    assert (tmp_path / "both" / "pick-and-place.yaml").read_text() == "saved by someone"
