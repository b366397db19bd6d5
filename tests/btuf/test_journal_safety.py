"""The journal never loses an acknowledged record: checksums, damage, repair, links, old journals."""

from __future__ import annotations

import dataclasses
import errno
import json
import os
import tempfile
from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st

from btuf import AddAction, History, Journal, new_tree
from btuf.errors import InvalidTree, JournalDamaged, SessionError, SessionLocked, WriteFailed
from btuf.files import tree_to_dict
from btuf.journal import repair
from btuf.lock import lock_session
from skills import load_registry

from .helpers import step_skills

REGISTRY = load_registry(plugins=False)
SKILLS = ["FreeArmFromUnderneathTable", "ReachObjectWithArm", "GraspObjectWithGripper"]


def _session(path, n=3):
    """A journal of a start record and `n` edits; returns the trees after each."""
    with Journal.open(path) as journal:
        history = History.recover(journal, new_tree("t"))
        for skill in SKILLS[:n]:
            history.apply([AddAction(skill)], REGISTRY)
        return history.current


def _legacy_line(record) -> bytes:
    """A record exactly as BTUF wrote it before checksums."""
    return json.dumps(record, ensure_ascii=False, separators=(",", ":")).encode("utf-8") + b"\n"


def _reopen(path):
    """The session again, its journal open for more edits."""
    return History.recover(Journal.open(path), new_tree("t"))


def test_a_damaged_middle_line_stops_the_reopen_and_changes_nothing(tmp_path):
    # Issue 15: one damaged line silently dropped every later record, and the journal was truncated.
    path = tmp_path / "journal.jsonl"
    _session(path)
    lines = path.read_bytes().splitlines(keepends=True)
    lines[2] = lines[2].replace(b"ReachObjectWithArm", b"ReachObjectWithArn")  # bit rot in line 3
    path.write_bytes(b"".join(lines))
    before = path.read_bytes()
    with pytest.raises(JournalDamaged, match=r"damaged at line 3: its checksum does not match.*btuf session repair") as caught:
        Journal.open(path)
    assert caught.value.line == 3
    assert path.read_bytes() == before  # never truncated, never rewritten


@pytest.mark.parametrize("record, why", [
    ({"op": "commit"}, "the commit record holds no tree"),
    ({"op": "undo", "steps": "two"}, "steps should be a whole number from 1 to 1,000,000, not 'two'"),
    ({"op": "redo", "steps": 1e400}, "not valid JSON|not inf"),
    ({"op": "undo", "steps": True}, "not True"),
    ({"op": "undo", "steps": 0}, "not 0"),
    ({"op": "start", "tree": "x"}, "holds no tree"),
    ({"op": "commit", "tree": {}, "label": 5}, "label is not text"),
    ({"op": "explode"}, "no known operation"),
    (["op", "commit"], "not a record"),
])
def test_records_of_the_wrong_shape_are_refused_with_a_message(tmp_path, record, why):
    # Issue 15: lines such as {"op":"commit"}, {"steps":"two"}, {"steps":1e400} crashed the reopen (exit 70).
    path = tmp_path / "journal.jsonl"
    text = json.dumps(record).replace("Infinity", "1e400")  # as a person would type it
    path.write_bytes(_legacy_line({"op": "start", "tree": tree_to_dict(new_tree("t"))}) + text.encode() + b"\n")
    with pytest.raises(JournalDamaged, match=why) as caught:
        Journal.open(path)
    assert caught.value.line == 2


def test_a_record_whose_tree_does_not_load_names_its_line(tmp_path):
    path = tmp_path / "journal.jsonl"
    bad = tree_to_dict(new_tree("t"))
    bad["root"]["kind"] = "loop"
    path.write_bytes(_legacy_line({"op": "start", "tree": tree_to_dict(new_tree("t"))})
                     + _legacy_line({"op": "commit", "label": "x", "tree": bad}))
    with pytest.raises(JournalDamaged, match="damaged at line 2: the tree: at root.kind: 'loop' is not one of"):
        _reopen(path)


def test_a_symlinked_journal_is_refused_and_its_target_untouched(tmp_path):
    # Issue 15: if journal.jsonl was a symlink, its target was overwritten.
    victim = tmp_path / "victim.txt"
    victim.write_text("not a journal\n")
    link = tmp_path / "journal.jsonl"
    link.symlink_to(victim)
    for read_only in (False, True):
        with pytest.raises(SessionError, match="symbolic link"):
            Journal.open(link, read_only=read_only)
    assert victim.read_text() == "not a journal\n"


def test_a_fifo_journal_is_refused_without_hanging(tmp_path):
    os.mkfifo(tmp_path / "journal.jsonl")
    with pytest.raises(SessionError, match="not a regular file"):
        Journal.open(tmp_path / "journal.jsonl", read_only=True)


def test_a_torn_last_record_is_dropped_and_reported(tmp_path):
    path = tmp_path / "journal.jsonl"
    _session(path, 2)
    with open(path, "ab") as handle:
        handle.write(b'{"crc32":"0000')  # killed mid-write
    with Journal.open(path) as journal:
        assert "cut off while it was being written" in journal.dropped
        assert len(journal.records) == 3
    assert step_skills(_reopen(path).current) == SKILLS[:2]


def test_a_whole_last_record_that_lost_only_its_newline_is_kept(tmp_path):
    path = tmp_path / "journal.jsonl"
    _session(path, 2)
    path.write_bytes(path.read_bytes()[:-1])
    history = _reopen(path)
    assert step_skills(history.current) == SKILLS[:2]
    history.apply([AddAction(SKILLS[2])], REGISTRY)
    assert step_skills(_reopen(path).current) == SKILLS


def test_journals_written_before_checksums_still_open_and_grow(tmp_path):
    path = tmp_path / "journal.jsonl"
    start, one = new_tree("t"), None
    from btuf import apply

    one = apply(start, AddAction(SKILLS[0]), REGISTRY).tree
    path.write_bytes(_legacy_line({"op": "start", "tree": tree_to_dict(start)})
                     + _legacy_line({"op": "commit", "label": "add", "tree": tree_to_dict(one)})
                     + _legacy_line({"op": "undo", "steps": 1})
                     + _legacy_line({"op": "redo", "steps": 1}))
    history = _reopen(path)
    assert step_skills(history.current) == SKILLS[:1]
    history.apply([AddAction(SKILLS[1])], REGISTRY)
    assert path.read_bytes().splitlines()[-1].startswith(b'{"crc32":')
    assert step_skills(_reopen(path).current) == SKILLS[:2]


def test_an_unchecked_line_after_checked_ones_is_damage(tmp_path):
    path = tmp_path / "journal.jsonl"
    _session(path, 1)
    with open(path, "ab") as handle:
        handle.write(_legacy_line({"op": "undo", "steps": 1}))
        handle.write(_legacy_line({"op": "redo", "steps": 1}))
    with pytest.raises(JournalDamaged, match="line 3: it has no checksum"):
        Journal.open(path)


def test_repair_keeps_every_intact_record_and_moves_the_original_aside(tmp_path):
    path = tmp_path / "journal.jsonl"
    _session(path, 3)
    lines = path.read_bytes().splitlines(keepends=True)
    lines[2] = b"garbage\n"
    path.write_bytes(b"".join(lines) + b'{"crc32":"12')  # and a torn tail
    damaged = path.read_bytes()
    report = repair(path)
    assert report.kept == 3 and [n for n, _ in report.dropped] == [3] and report.torn
    assert report.aside == tmp_path / "journal.jsonl.damaged-1"
    assert report.aside.read_bytes() == damaged
    history = _reopen(path)
    # Records carry whole trees, so the edit after the lost one still holds all three steps.
    assert step_skills(history.current) == SKILLS and history.undo_depth == 2


def test_repair_never_overwrites_an_earlier_copy(tmp_path):
    path = tmp_path / "journal.jsonl"
    for n in (1, 2):
        _session(path, 1)
        with open(path, "ab") as handle:
            handle.write(b"damage\n" + _legacy_line({"op": "undo", "steps": 1}))
        copy = path.read_bytes()
        assert repair(path).aside == tmp_path / f"journal.jsonl.damaged-{n}"
        assert (tmp_path / f"journal.jsonl.damaged-{n}").read_bytes() == copy
    assert repair(path).aside is None  # nothing left to mend


def test_repair_refuses_a_session_open_elsewhere(tmp_path):
    path = tmp_path / "journal.jsonl"
    _session(path, 1)
    path.write_bytes(path.read_bytes() + b"damage\n")
    with lock_session(tmp_path):
        with pytest.raises(SessionLocked):
            repair(path)


def test_read_only_changes_nothing(tmp_path):
    path = tmp_path / "journal.jsonl"
    assert Journal.open(path, read_only=True).records == [] and not path.exists()
    _session(path, 1)
    with open(path, "ab") as handle:
        handle.write(b'{"crc32":')
    before = path.read_bytes()
    journal = Journal.open(path, read_only=True)
    history = History.recover(journal, new_tree("t"))
    assert step_skills(history.current) == SKILLS[:1]
    with pytest.raises(SessionError, match="read-only"):
        history.apply([AddAction(SKILLS[1])], REGISTRY)
    assert step_skills(history.current) == SKILLS[:1] and path.read_bytes() == before


def test_a_full_disk_keeps_nothing_half_written(tmp_path, monkeypatch):
    path = tmp_path / "journal.jsonl"
    with Journal.open(path) as journal:
        history = History.recover(journal, new_tree("t"))
        real_write = os.write

        def half_then_full(fd, data):
            real_write(fd, bytes(data[: len(data) // 2]))
            raise OSError(errno.ENOSPC, "No space left on device")

        monkeypatch.setattr(os, "write", half_then_full)
        with pytest.raises(WriteFailed, match="no space left on the disk; the change was not kept"):
            history.apply([AddAction(SKILLS[0])], REGISTRY)
        monkeypatch.undo()
        assert step_skills(history.current) == []
        history.apply([AddAction(SKILLS[1])], REGISTRY)
    assert step_skills(_reopen(path).current) == SKILLS[1:2]


def test_a_tree_that_could_not_be_read_back_is_never_journaled(tmp_path):
    path = tmp_path / "journal.jsonl"
    with Journal.open(path) as journal:
        history = History.recover(journal, new_tree("t"))
        for bad in (dataclasses.replace(new_tree("t"), name="x" * 201),
                    dataclasses.replace(new_tree("t"), next_id=10**9 + 1),
                    dataclasses.replace(new_tree("t"), name="\ud800")):
            with pytest.raises(InvalidTree, match="cannot be kept"):
                history.commit(bad)
    assert len(Journal.open(path, read_only=True).records) == 1


def test_a_phrase_with_an_undecodable_byte_is_still_kept(tmp_path):
    path = tmp_path / "journal.jsonl"
    history = History.recover(Journal.open(path), new_tree("t"))
    history.apply([AddAction(SKILLS[0])], REGISTRY, "add free arm \udcff")  # stdin's surrogateescape
    history.close()
    assert step_skills(_reopen(path).current) == SKILLS[:1]


# -- the property: a kill at any byte loses no record that was written whole ---------------------


ops = st.lists(st.one_of(st.sampled_from(SKILLS), st.just("undo"), st.just("redo")), max_size=12)


@settings(max_examples=40, deadline=None)
@given(ops, st.floats(0, 1))
def test_a_journal_killed_at_any_byte_reopens_with_every_whole_record(sequence, where):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "journal.jsonl"
        ends, states = [], []  # byte offset after each record, and the tree it left
        with Journal.open(path) as journal:
            history = History.recover(journal, new_tree("t"))
            ends.append(path.stat().st_size)
            states.append(history.current)
            for op in sequence:
                try:
                    if op == "undo":
                        history.undo()
                    elif op == "redo":
                        history.redo()
                    else:
                        history.apply([AddAction(op)], REGISTRY)
                except Exception:
                    continue  # nothing to undo/redo: nothing written
                ends.append(path.stat().st_size)
                states.append(history.current)
        cut = round(where * ends[-1])
        os.truncate(path, cut)  # the kill
        whole = sum(1 for end in ends if end - 1 <= cut)  # a record missing only its newline is whole too
        with Journal.open(path) as journal:
            assert len(journal.records) == whole
            reopened = History.recover(journal, new_tree("t"))
            assert reopened.current == (states[whole - 1] if whole else new_tree("t"))
            reopened.apply([AddAction(SKILLS[0])], REGISTRY)  # and it goes on cleanly
        assert len(Journal.open(path, read_only=True).records) == max(whole, 1) + 1


damage = st.one_of(st.binary(max_size=60), st.sampled_from([b'{"op":"commit"}', b'{"op":"undo","steps":1e400}',
                                                            b'{"crc32":"00000000","record":{}}', b"[" * 3000]))


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 6), damage), max_size=4))
def test_any_damage_is_refused_in_words_and_repair_always_reopens(damages):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "journal.jsonl"
        _session(path, 3)
        lines = path.read_bytes().splitlines(keepends=True)
        for at, junk in damages:
            lines.insert(min(at, len(lines)), junk + b"\n")
        path.write_bytes(b"".join(lines))
        try:
            _reopen(path).close()
        except JournalDamaged:
            pass  # a message naming the line, never another exception
        repair(path)
        history = _reopen(path)
        history.close()
        assert step_skills(history.current) == SKILLS  # the last intact record still holds every step
