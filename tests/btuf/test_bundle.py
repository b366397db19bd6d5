"""Bundles: a round trip, and every hostile or mismatched bundle refused whole."""

from __future__ import annotations

import json
import pickle
import time

import pytest
import yaml
from hypothesis import given, strategies as st

from btuf import AddAction, apply
from btuf.bundle import (
    MAX_BUNDLE_BYTES, Bundle, BundleError, MissingSkills, Provenance, content_digest, make_bundle, read_bundle,
    read_bundle_file,
)
from btuf.registry import SkillRegistry
from skills.library import manifest_path

from ..conftest import phase2_tree
from .test_properties import edits, run_edits

MANIFEST = yaml.safe_load(manifest_path().read_text(encoding="utf-8"))["skills"]
PROVENANCE = Provenance("2025-03-01T10:00:00+00:00", "0.1.0", "monday", ("check if obstacle removed, otherwise remove obstacle",))


def registry_with(**changes) -> SkillRegistry:
    """The manifest with some entries changed (id -> dict of fields, or None to drop it)."""
    entries = []
    for entry in MANIFEST:
        change = changes.get(entry["id"], {})
        if change is not None:
            entries.append({**entry, **change})
    entries += [e for key, e in changes.items() if key.startswith("new_")]
    return SkillRegistry.from_manifest(entries)


LOCAL = registry_with()


def bundle_data(tree, registry=LOCAL) -> dict:
    return yaml.safe_load(make_bundle(tree, registry, PROVENANCE))


def sealed(data: dict, fmt: str = "yaml") -> str:
    """A bundle whose digest is right again after a test changed it: only the other checks can refuse it."""
    data = {**data, "sha256": content_digest(data)}
    return json.dumps(data) if fmt == "json" else yaml.safe_dump(data, sort_keys=False)


# -- the round trip --------------------------------------------------------------------


@pytest.mark.parametrize("fmt", ["yaml", "json"])
def test_round_trip(phase2, fmt):
    text = make_bundle(phase2, LOCAL, PROVENANCE, fmt=fmt)
    bundle = read_bundle(text, LOCAL)
    assert isinstance(bundle, Bundle)
    assert bundle.tree == phase2 and bundle.name == "pick inspect place"
    assert bundle.provenance == PROVENANCE and bundle.warnings == ()
    assert {s.id for s in bundle.skills} == {n.skill for n in phase2.nodes() if n.skill}
    assert bundle.digest == (json.loads(text) if fmt == "json" else yaml.safe_load(text))["sha256"]
    assert read_bundle(text.encode("utf-8"), LOCAL) == bundle


def test_the_skills_carry_their_manifest_entries(phase2):
    data = bundle_data(phase2)
    reach = next(s for s in data["skills"] if s["id"] == "ReachObjectWithArm")
    assert reach["kind"] == "action" and reach["name"] == "reach object"
    assert reach["needs"] == ["not ArmBlockedByTable", "ObstacleRemoved"] and reach["achieves"] == ["ObjectReachedWithArm"]
    assert "reach for the object" in reach["spoken"]
    assert data["provenance"]["session"] == "monday" and data["btuf_bundle"] == 1


def test_provenance_now_names_this_btuf():
    import btuf

    now = Provenance.now("tuesday", ["a change"])
    assert now.btuf_version == btuf.__version__ and now.created_at.endswith("+00:00") and now.history == ("a change",)


@given(st.lists(edits, max_size=15), st.sampled_from(["yaml", "json"]))
def test_any_tree_round_trips(sequence, fmt):
    tree = run_edits(sequence).current
    assert read_bundle(make_bundle(tree, LOCAL, PROVENANCE, fmt=fmt), LOCAL).tree == tree


def test_reading_runs_no_skill(phase2):
    built = []
    watched = registry_with()
    for spec in list(watched):
        watched.implement(spec.id, lambda *args: built.append(args), replace=True)
    read_bundle(make_bundle(phase2, watched, PROVENANCE), watched)
    assert built == []  # looked up, never built


def test_a_tree_with_a_path_for_a_name_is_not_bundled(phase2):
    with pytest.raises(BundleError, match="is a path"):
        make_bundle(phase2.renamed("../../x"), LOCAL, PROVENANCE)


# -- refused: the local robot differs --------------------------------------------------


WAVE = {"id": "WaveHello", "kind": "action", "spoken": ["wave hello"], "needs": ["not ArmBlockedByTable"]}


def test_a_missing_skill_is_named(phase2):
    theirs = registry_with(new_WaveHello=WAVE)
    waving = apply(phase2, AddAction("WaveHello"), theirs).tree
    with pytest.raises(MissingSkills, match="This tree needs 'wave hello', which this robot does not have.") as caught:
        read_bundle(make_bundle(waving, theirs, PROVENANCE), LOCAL)
    assert caught.value.skills == ("WaveHello",)


def test_several_missing_skills_are_named_together(phase2):
    theirs = registry_with(new_WaveHello=WAVE, new_Bow={**WAVE, "id": "Bow", "spoken": ["bow"]})
    tree = apply(apply(phase2, AddAction("WaveHello"), theirs).tree, AddAction("Bow"), theirs).tree
    with pytest.raises(MissingSkills, match="needs 'bow' and 'wave hello', which"):
        read_bundle(make_bundle(tree, theirs, PROVENANCE), LOCAL)


def test_changed_needs_are_a_warning_to_ask_about(phase2):
    theirs = registry_with(ReachObjectWithArm={"needs": ["not ArmBlockedByTable"]})
    bundle = read_bundle(make_bundle(phase2, theirs, PROVENANCE), LOCAL)
    assert bundle.warnings == ("'reach object' needs 'not ArmBlockedByTable' and 'ObstacleRemoved' on this robot, "
                               "but 'not ArmBlockedByTable' where the tree was taught.",)


def test_changed_achieves_are_a_warning_too(phase2):
    theirs = registry_with(FreeArmFromUnderneathTable={"achieves": []})
    (warning,) = read_bundle(make_bundle(phase2, theirs, PROVENANCE), LOCAL).warnings
    assert "'free arm' achieves 'not ArmBlockedByTable' on this robot, but nothing where" in warning


def test_a_skill_of_another_kind_is_refused(phase2):
    data = bundle_data(phase2)
    next(s for s in data["skills"] if s["id"] == "ObstacleRemoved")["kind"] = "action"
    with pytest.raises(BundleError, match="uses 'obstacle removed' as action, but here it is condition"):
        read_bundle(sealed(data), LOCAL)


# -- refused: hostile or broken bundles ----------------------------------------------------


def _tampered(phase2):
    """name -> (bundle text or bytes, what the refusal says)."""
    text = make_bundle(phase2, LOCAL, PROVENANCE)
    data = yaml.safe_load(text)

    def change(edit):
        copy = json.loads(json.dumps(data))
        edit(copy)
        return sealed(copy)

    deep = {"btuf_bundle": 1}
    for _ in range(200):
        deep = {"x": deep}
    return {
        "truncated": (text[: len(text) // 2], "is not a valid bundle|not valid YAML"),
        "truncated-json": (make_bundle(phase2, LOCAL, PROVENANCE, fmt="json")[:3000], "not valid JSON"),
        "digest-changed": (text.replace(data["sha256"], "f" * 64), "SHA-256 does not match"),
        "content-changed": (text.replace("name: pick inspect place", "name: pick and run", 1), "SHA-256 does not match"),
        "no-digest": (yaml.safe_dump({k: v for k, v in data.items() if k != "sha256"}), "'sha256' is missing"),
        "python-tag": (b"!!python/object/apply:os.system ['echo owned']\n", "YAML tag"),
        "tag-inside": (text.replace("session: monday", "session: !!python/name:os.system ''"), "YAML tag"),
        "alias-bomb": (
            b'a: &a ["x","x","x","x","x","x","x","x","x"]\nb: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a]\n'
            b"c: &c [*b,*b,*b,*b,*b,*b,*b,*b,*b]\nd: &d [*c,*c,*c,*c,*c,*c,*c,*c,*c]\n",
            "anchors or aliases",
        ),
        "path-name": (change(lambda d: d["tree"].update(name="../../x")), "is a path"),
        "absolute-path-name": (change(lambda d: d["tree"].update(name="/etc/passwd")), "is a path"),
        "hidden-name": (change(lambda d: d["tree"].update(name=".bashrc")), "is a path"),
        "control-name": (change(lambda d: d["tree"].update(name="x\x1b[2Jy")), "control characters"),
        "newer-version": (change(lambda d: d.update(btuf_bundle=2)), r"newer BTUF \(bundle format 2\)"),
        "wrong-version": (change(lambda d: d.update(btuf_bundle="one")), "btuf_bundle"),
        "no-version": (change(lambda d: d.pop("btuf_bundle")), "not a BTUF bundle"),
        "missing-provenance": (change(lambda d: d.pop("provenance")), "'provenance' is missing"),
        "missing-skill-kind": (change(lambda d: d["skills"][0].pop("kind")), "'kind' is missing"),
        "wrong-type-skills": (change(lambda d: d.update(skills="all of them")), "should be of type array"),
        "wrong-type-tree": (change(lambda d: d.update(tree=["a tree"])), "should be of type object"),
        "extra-field": (change(lambda d: d.update(run="import os")), "Additional properties"),
        "undescribed-skill": (change(lambda d: d["skills"].pop()), "does not describe the skill"),
        "extra-skill": (change(lambda d: d["skills"].append({"id": "Idle", "kind": "action", "name": "idle"})),
                        "does not use"),
        "skill-twice": (change(lambda d: d["skills"].append(json.loads(json.dumps(d["skills"][0])))), "describes a skill twice"),
        "bad-statement": (change(lambda d: d["skills"][0].update(needs=["__import__('os')"])), "does not match"),
        "tree-not-guided": (change(lambda d: d["tree"]["root"]["children"].pop(0)), "cannot be opened.*guided structure"),
        "tree-bad-node": (change(lambda d: d["tree"]["root"].update(kind="loop")), "cannot be opened.*'loop' is not one of"),
        "tree-code": (change(lambda d: d["tree"]["root"].update(code="import os")), "cannot be opened.*Additional"),
        "binary-junk": (bytes(range(256)) * 40, "binary file"),
        "pickle": (pickle.dumps(data), "binary file|pickle"),
        "latin1": ("btuf_bundle: 1\nname: caf\xe9".encode("latin-1"), "not UTF-8"),
        "empty": (b"   \n", "is empty"),
        "a-tree-file": (yaml.safe_dump(data["tree"]), "not a BTUF bundle"),
        "a-list": (b"[1, 2, 3]", "not a BTUF bundle"),
        "deep-json": (json.dumps(deep), "nested too deeply"),
        "deep-yaml": (b"[" * 5000 + b"]" * 5000, "nested too deeply"),
        "json-duplicate-keys": ('{"btuf_bundle": 1, "btuf_bundle": 1, "tree": {}}', "'btuf_bundle' twice"),
        "json-duplicate-inside": (sealed(data, "json").replace('"session": "monday"', '"session": "monday", "session": "x"'),
                                  "'session' twice"),
        "yaml-duplicate-keys": (text.replace("session: monday", "session: monday\n  session: tuesday"), "'session' twice"),
        "json-nan": (sealed(data, "json").replace('"session": "monday"', '"session": NaN'), "NaN|nan should be of type"),
        "yaml-date": (change(lambda d: None).replace("'2025-03-01T10:00:00+00:00'", "2025-03-01T10:00:00+00:00"),
                      "should be of type string"),
        "huge-list": (json.dumps({**data, "skills": [{"id": "x"}] * 20000}), "is not a valid bundle: at skills: .{200}"),
        "two-documents": (text + "---\nbtuf_bundle: 1\n", "more than one YAML document"),
        "too-large": (text + "#" * MAX_BUNDLE_BYTES, "too large"),
    }


HOSTILE = _tampered(phase2_tree(LOCAL))  # built once, at collection, so each case is its own test


@pytest.mark.parametrize("case", sorted(HOSTILE))
def test_hostile_bundles_are_refused_whole(case):
    raw, pattern = HOSTILE[case]
    with pytest.raises(BundleError, match=pattern):
        read_bundle(raw, LOCAL)


def test_there_are_at_least_fifteen_hostile_cases():
    assert len(HOSTILE) >= 15


def test_a_refusal_quotes_little_of_a_huge_value():
    with pytest.raises(BundleError) as caught:
        read_bundle(HOSTILE["huge-list"][0], LOCAL)
    assert len(caught.value.message) < 400


def test_a_50_megabyte_file_is_refused_before_it_is_read(tmp_path):
    path = tmp_path / "huge.yaml"
    with open(path, "wb") as handle:
        handle.write(b"btuf_bundle: 1\n")
        handle.truncate(50 * 1024 * 1024)  # sparse: 50 MB on paper, no disk used
    started = time.perf_counter()
    with pytest.raises(BundleError, match="too large"):
        read_bundle_file(path, LOCAL)
    assert time.perf_counter() - started < 1.0


def test_files_that_are_not_bundles(tmp_path, phase2):
    with pytest.raises(BundleError, match="There is no file"):
        read_bundle_file(tmp_path / "missing.yaml", LOCAL)
    with pytest.raises(BundleError, match="not a regular file"):
        read_bundle_file(tmp_path, LOCAL)
    good = tmp_path / "good.yaml"
    good.write_text(make_bundle(phase2, LOCAL, PROVENANCE), encoding="utf-8")
    assert read_bundle_file(good, LOCAL).tree == phase2


@given(st.binary(max_size=2000))
def test_random_bytes_raise_only_bundle_errors(raw):
    try:
        read_bundle(raw, LOCAL)
    except BundleError:
        pass


@given(st.integers(0, 6000))
def test_truncated_bundles_raise_only_bundle_errors(cut):
    text = HOSTILE["digest-changed"][0]
    try:
        read_bundle(text[:cut], LOCAL)
    except BundleError:
        pass
