"""The tree store: one name per file, asking before replacing, five versions, no link followed."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from btuf import AddAction, StoreError, TreeStore, apply_all, files, new_tree
from btuf.errors import InvalidName, NameTaken
from btuf.owned import OwnedFolder
from btuf.store import VERSIONS

from .helpers import step_skills


@pytest.mark.parametrize("again", ["pick place", "Pick & Place", "PICK-PLACE!!"])
def test_names_that_reduce_to_one_file_are_one_name(phase1, tmp_path, again):
    # Issue 15: saving under a name that reduces to the same file silently overwrote it.
    store = TreeStore(tmp_path)
    path = store.save(phase1, "pick place")
    with pytest.raises(NameTaken, match=r"'pick place' .*6 steps, in .*pick-place\.yaml.*Replace it") as caught:
        store.save(new_tree("other"), again)
    taken = caught.value
    assert (taken.name, taken.existing, taken.steps, taken.path) == (again, "pick place", 6, path)
    assert step_skills(files.load(path)) == step_skills(phase1)  # untouched


def test_long_names_agreeing_on_their_first_80_characters_are_one_name(phase1, tmp_path):
    store = TreeStore(tmp_path)
    store.save(phase1, "a" * 80 + " first")
    with pytest.raises(NameTaken, match="first 80 letters and digits"):
        store.save(new_tree(), "a" * 80 + " second")


def test_replace_overwrites_and_keeps_the_old_version(phase1, phase2, tmp_path, registry):
    store = TreeStore(tmp_path)
    store.save(phase1, "pick place")
    store.save(phase2, "Pick & Place", replace=True)
    assert store.load("pick place", registry).tbtn == phase2.tbtn
    assert store.load_previous("pick place", 1, registry).tbtn == phase1.tbtn


def test_five_versions_are_kept_newest_first(tmp_path, registry):
    store = TreeStore(tmp_path)
    for steps in range(8):  # version k has k steps
        tree = apply_all(new_tree(), [AddAction("FreeArmFromUnderneathTable")] * steps, registry).tree
        store.save(tree, "task", replace=True)
    assert store.versions("task") == list(range(1, VERSIONS + 1))
    assert not (tmp_path / "task.yaml.6").exists()
    for n in range(1, VERSIONS + 1):
        assert len(step_skills(store.load_previous("task", n, registry))) == 7 - n
    with pytest.raises(StoreError, match="numbered 1 \\(newest\\) to 5"):
        store.load_previous("task", 6)


def test_a_missing_version_is_a_message(phase1, tmp_path):
    store = TreeStore(tmp_path)
    store.save(phase1, "task")
    with pytest.raises(StoreError, match="no earlier version of it"):
        store.load_previous("task")
    store.save(phase1, "task", replace=True)
    with pytest.raises(StoreError, match="only 1 earlier version"):
        store.load_previous("task", 2)


def test_a_name_over_the_limit_is_refused_when_saving(phase1, tmp_path):
    # Issue 15: a name over 200 characters was "saved" but could never be loaded.
    with pytest.raises(InvalidName, match="at most 100"):
        TreeStore(tmp_path).save(phase1, "n" * 201)
    assert list(tmp_path.iterdir()) == []


def test_a_store_path_that_is_a_file_is_a_message(tmp_path):
    # Issue 15: a store path that was a regular file crashed (exit 70).
    (tmp_path / "trees").write_text("not a folder")
    with pytest.raises(StoreError, match="is a file, not a folder"):
        TreeStore(tmp_path / "trees")


def test_saving_never_follows_a_link(phase1, tmp_path):
    victim = tmp_path / "victim.yaml"
    victim.write_text("theirs")
    store = TreeStore(tmp_path / "store")
    (tmp_path / "store").mkdir()
    (tmp_path / "store" / "task.yaml").symlink_to(victim)
    with pytest.raises(StoreError, match="symbolic link"):
        store.save(phase1, "task", replace=True)
    store.save(phase1, "other")
    (tmp_path / "store" / "other.yaml.1").symlink_to(victim)
    with pytest.raises(StoreError, match="symbolic link"):
        store.save(phase1, "other", replace=True)
    assert victim.read_text() == "theirs"
    assert not [p for p in (tmp_path / "store").iterdir() if p.name.endswith(".tmp")]


def test_temp_files_of_interrupted_saves_are_cleaned_on_opening(tmp_path):
    # Issue 15: temp files of interrupted saves were left behind.
    dead = int(subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                              capture_output=True, text=True).stdout)
    left = [tmp_path / f".task.yaml.{dead}.tmp", tmp_path / f".task.yaml.{dead}.0a1b2c3d.tmp"]
    theirs = [tmp_path / f".notes.txt.{dead}.tmp", tmp_path / "draft.tmp"]
    for path in left + theirs:
        path.write_text("x")
    TreeStore(tmp_path)
    assert [p.exists() for p in left] == [False, False]
    assert all(p.exists() for p in theirs)


def test_an_owned_store_records_what_it_writes(phase1, tmp_path):
    owned = OwnedFolder.claim(tmp_path / "demo-store")
    store = TreeStore(owned.path, owned=owned)
    store.save(phase1, "pick and place")
    store.save(phase1, "pick and place", replace=True)
    (tmp_path / "demo-store" / "mine.yaml").write_text("someone else's")
    owned.clean()
    assert sorted(os.listdir(tmp_path / "demo-store")) == [".btuf-owned", "mine.yaml"]
