"""Saving and loading: round trips, atomic saves, and hostile files."""

from __future__ import annotations

import json
import os
import pickle

import pytest

from btuf import TreeFileError, TreeStore, files, StoreError
from btuf.files import MAX_FILE_BYTES

from .helpers import step_skills


def test_yaml_and_json_round_trip(phase2, registry, tmp_path):
    for name in ("t.yaml", "t.json"):
        path = files.save(phase2, tmp_path / name)
        assert files.load(path, registry) == phase2


def test_saved_yaml_is_readable(phase1, tmp_path):
    text = files.dumps(phase1)
    assert text.startswith("# BTUF behaviour tree")
    assert "skill: ReachObjectWithArm" in text and "!!" not in text


def test_save_keeps_previous_version(phase1, phase2, tmp_path):
    path = tmp_path / "task.yaml"
    files.save(phase1, path)
    files.save(phase2, path)
    assert files.load(path) == phase2
    assert files.load(tmp_path / "task.yaml.bak") == phase1
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_failed_save_leaves_the_old_file(phase1, phase2, tmp_path, monkeypatch):
    path = files.save(phase1, tmp_path / "task.yaml")

    def broken_replace(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(TreeFileError, match="Could not save"):
        files.save(phase2, path)
    monkeypatch.undo()
    assert files.load(path) == phase1
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_published_schema_validates_a_saved_tree(phase2):
    import jsonschema

    jsonschema.Draft202012Validator(files.schema()).validate(files.tree_to_dict(phase2))


def _dict(tree):
    return files.tree_to_dict(tree)


HOSTILE = {
    "empty": (b"", "is empty"),
    "whitespace": (b"  \n\n", "is empty"),
    "binary": (bytes(range(256)) * 4, "binary file|not UTF-8"),
    "latin1": ("name: caf\xe9".encode("latin-1"), "not UTF-8"),
    "pickle": (pickle.dumps({"btuf_tree": 1}), "looks like a Python pickle"),
    "pickle-protocol-0": (pickle.dumps({"a": 1}, protocol=0), "looks like a Python pickle"),
    "python-tag": (b"!!python/object/apply:os.system ['echo owned']\n", "YAML tag"),
    "local-tag": (b"btuf_tree: !custom 1\n", "YAML tag"),
    "alias-bomb": (
        b'a: &a ["x","x","x","x","x","x","x","x","x"]\nb: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a]\n'
        b"c: &c [*b,*b,*b,*b,*b,*b,*b,*b,*b]\nd: &d [*c,*c,*c,*c,*c,*c,*c,*c,*c]\n",
        "anchors or aliases",
    ),
    "deep-yaml": (b"[" * 5000 + b"]" * 5000, "nested too deeply"),
    "deep-json": (b'{"a":' * 5000 + b"1" + b"}" * 5000, "nested too deeply"),
    "deep-block-yaml": (("root:\n" + "".join("  " * i + "- \n" for i in range(1, 400))).encode(), "nested too deeply|not valid YAML"),
    "truncated-json": (b'{"btuf_tree": 1, "name": "x", "root": {"kind": "fall', "not valid JSON"),
    "truncated-yaml": (b"btuf_tree: 1\nname: x\nroot:\n  kind: [sequence\n", "not valid YAML"),
    "list": (b"- 1\n- 2\n", "not a BTUF tree"),
    "scalar": (b"hello\n", "not a BTUF tree"),
    "two-documents": (b"a: 1\n---\nb: 2\n", "more than one YAML document"),
    "wrong-types": (b"btuf_tree: 1\nname: 5\nroot: {kind: action, id: n1, skill: Idler}\n", "should be of type string"),
    "missing-root": (b"btuf_tree: 1\nname: x\n", "'root' is missing"),
    "bad-kind": (b"btuf_tree: 1\nname: x\nroot: {kind: loop, id: n1}\n", "'loop' is not one of"),
    "newer-format": (b"btuf_tree: 7\nname: x\nroot: {kind: action, id: n1, skill: Idler}\n", "newer BTUF \\(format 7\\)"),
    "huge": (b"#" * (MAX_FILE_BYTES + 10), "too large"),
    "extra-field": (b"btuf_tree: 1\nname: x\nroot: {kind: action, id: n1, skill: Idler, code: 'import os'}\n", "Additional properties"),
    "duplicate-ids": (
        b"btuf_tree: 1\nname: x\nmode: expert\nroot: {kind: sequence, id: n1, children: [{kind: action, id: n1, skill: Idler}]}\n",
        "share the id n1",
    ),
    "inverter-two-children": (
        b"btuf_tree: 1\nname: x\nmode: expert\nroot: {kind: inverter, id: n1, children: "
        b"[{kind: action, id: n2, skill: Idler}, {kind: action, id: n3, skill: Idler}]}\n",
        "exactly one node",
    ),
    "not-guided": (b"btuf_tree: 1\nname: x\nroot: {kind: action, id: n1, skill: Idler}\n", "guided structure"),
    # Issue 15: each of these was accepted silently, crashed (exit 70), or named the wrong problem.
    "duplicate-yaml-key": (b"btuf_tree: 1\nname: x\nname: y\nroot: {kind: action, id: n1, skill: Idler}\n",
                           "has the key 'name' twice in one mapping.*line 3"),
    "duplicate-yaml-key-in-node": (b"btuf_tree: 1\nname: x\nroot: {kind: action, id: n1, id: n2, skill: Idler}\n",
                                   "has the key 'id' twice"),
    "duplicate-json-key": (b'{"btuf_tree": 1, "name": "x", "name": "y", "root": {}}', "has the key 'name' twice"),
    "huge-json-integer": (b'{"btuf_tree": 1, "name": "x", "next_id": ' + b"9" * 5000 + b', "root": {}}',
                          "number of 5,000 digits"),
    "huge-yaml-integer": (b"btuf_tree: 1\nname: x\nnext_id: " + b"9" * 5000 + b"\nroot: {}\n", "more than 18 digits"),
    "19-digit-integer": (b"btuf_tree: 1\nname: x\nnext_id: 1234567890123456789\nroot: {}\n", "more than 18 digits"),
    "lone-surrogate-json": (b'{"btuf_tree": 1, "name": "\\ud800", "root": {"kind": "action", "id": "n1", "skill": "Idler"}}',
                            "not text"),
    "lone-surrogate-label": (b'{"btuf_tree": 1, "name": "x", "mode": "expert", "root": {"kind": "sequence", "id": "n1", '
                             b'"label": "\\udfff", "children": [{"kind": "action", "id": "n2", "skill": "Idler"}]}}',
                             "label of node n1 holds characters that are not text"),
    "utf16-without-bom": ("btuf_tree: 1\nname: x\n".encode("utf-16-le"), "UTF-16 text without a byte-order mark"),
    "broken-utf16": (b"\xff\xfe" + "name: x".encode("utf-16-le") + b"\x00\xd8", "UTF-16 text with a broken character"),
}


@pytest.mark.parametrize("case", sorted(HOSTILE))
def test_hostile_input_gives_one_clear_error(case, registry):
    raw, pattern = HOSTILE[case]
    with pytest.raises(TreeFileError, match=pattern):
        files.loads(raw, registry)


def test_next_id_that_would_overflow_after_an_edit_is_refused(phase1, registry):
    # Issue 15: `next_id: 1000000000` passed check, and one edit later the session could not be reopened.
    data = _dict(phase1)
    data["next_id"] = 1_000_000_000
    with pytest.raises(TreeFileError, match="numbered up to 1,000,000"):
        files.loads(json.dumps(data), registry)
    data["next_id"] = 1_000_000
    assert files.loads(json.dumps(data), registry).next_id == 1_000_000


def test_a_node_id_numbered_past_the_bound_is_refused(phase1, registry):
    text = json.dumps(_dict(phase1)).replace('"id": "n1"', '"id": "n' + "9" * 60 + '"', 1)
    with pytest.raises(TreeFileError, match="node numbers go past"):
        files.loads(text, registry)


@pytest.mark.parametrize("codec", ["utf-16", "utf-16-be", "utf-32"])
def test_text_with_a_byte_order_mark_is_read(phase2, registry, codec):
    # Issue 15: UTF-16 was reported as "binary".
    raw = files.dumps(phase2).encode(codec)
    if codec == "utf-16-be":
        raw = b"\xfe\xff" + raw
    assert files.loads(raw, registry) == phase2


def test_check_and_check_json_agree_on_a_lone_surrogate(tmp_path, registry):
    # Issue 15: `check` crashed while `check --json` said ok; both call files.load, which now refuses it.
    path = tmp_path / "t.json"
    path.write_text('{"btuf_tree": 1, "name": "\\ud800", "root": {"kind": "action", "id": "n1", "skill": "Idler"}}')
    with pytest.raises(TreeFileError, match="not text"):
        files.load(path, registry)


def test_save_writes_only_regular_files(phase1, tmp_path):
    # Issue 15: `--out` onto a device node replaced the node; a symlink's target was overwritten.
    victim = tmp_path / "victim.yaml"
    victim.write_text("theirs")
    (tmp_path / "link.yaml").symlink_to(victim)
    with pytest.raises(TreeFileError, match="Could not save .*symbolic link"):
        files.save(phase1, tmp_path / "link.yaml")
    assert victim.read_text() == "theirs"
    os.mkfifo(tmp_path / "fifo.yaml")
    with pytest.raises(TreeFileError, match="FIFO"):
        files.save(phase1, tmp_path / "fifo.yaml")
    (tmp_path / "dir.yaml").mkdir()
    with pytest.raises(TreeFileError, match="a folder"):
        files.save(phase1, tmp_path / "dir.yaml")
    (tmp_path / "somefile").write_text("x")
    with pytest.raises(TreeFileError, match="is a file, not a folder"):
        files.save(phase1, tmp_path / "somefile" / "t.yaml")
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_save_never_backs_up_through_a_link(phase1, phase2, tmp_path):
    victim = tmp_path / "victim"
    victim.write_text("theirs")
    path = files.save(phase1, tmp_path / "task.yaml")
    (tmp_path / "task.yaml.bak").symlink_to(victim)
    with pytest.raises(TreeFileError, match="symbolic link"):
        files.save(phase2, path)
    assert victim.read_text() == "theirs" and files.load(path) == phase1


def test_a_full_disk_is_a_message(phase1, tmp_path, monkeypatch):
    def full(fd, data):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "write", full)
    with pytest.raises(TreeFileError, match="Could not save .*: no space left on the disk"):
        files.save(phase1, tmp_path / "t.yaml")


def test_unknown_skill_is_named_with_a_suggestion(phase1, registry):
    data = _dict(phase1)
    text = json.dumps(data).replace("ReachObjectWithArm", "ReachObjektWithArm")
    with pytest.raises(TreeFileError, match="Step 2 uses the unknown skill 'ReachObjektWithArm'. Did you mean ReachObjectWithArm"):
        files.loads(text, registry)


def test_skill_used_as_the_wrong_kind(phase1, registry):
    text = json.dumps(_dict(phase1)).replace("ObjectPlacedOnTable", "PlaceObjectOnTable")
    with pytest.raises(TreeFileError, match="Goal 1 uses 'place object' as a condition, but it is an action"):
        files.loads(text, registry)


def test_folder_missing_and_special_files(tmp_path):
    with pytest.raises(TreeFileError, match="is a folder"):
        files.load(tmp_path)
    with pytest.raises(TreeFileError, match="There is no file"):
        files.load(tmp_path / "nope.yaml")
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(TreeFileError, match="not a regular file"):
        files.load(fifo)  # must not hang waiting for a writer


class TestStore:
    def test_save_and_fuzzy_load(self, phase1, registry, tmp_path):
        store = TreeStore(tmp_path)
        store.save(phase1, "pick and place")
        assert store.names() == ["pick and place"]
        assert store.load("Pick and Place", registry).name == "pick and place"
        assert step_skills(store.load("pick n place", registry)) == step_skills(phase1)
        assert store.load("pick and plaice", registry).name == "pick and place"

    def test_unsure_name_asks(self, phase1, tmp_path):
        store = TreeStore(tmp_path)
        store.save(phase1, "pick and place")
        with pytest.raises(StoreError, match="Did you mean 'pick and place'|Saved trees"):
            store.load("pack a plate")
        with pytest.raises(StoreError, match="Saved trees: 'pick and place'"):
            store.load("zebra")

    def test_empty_store(self, tmp_path):
        with pytest.raises(StoreError, match="no saved trees yet"):
            TreeStore(tmp_path / "none").load("x")
