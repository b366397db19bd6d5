"""`btuf export` and `btuf import`: every tree out to BehaviorTree.CPP and back unchanged; hostile files refused.

The round trip goes through BT.CPP's own parser (behaviortreepy) between
export and import, for every tree in trees/ and every tree the transcripts
build, edit by edit. Hostile files are given to the command itself, which must
exit 1 with one line and leave the store as it was.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from btuf import TreeStore, files, make_bundle, to_xml
from btuf_cli.main import main
from dialogue.session import SessionOptions, open_session
from dialogue.transcript import read_transcript, replay

from ..btuf.test_btcpp import HOSTILE as HOSTILE_XML
from ..btuf.test_bundle import HOSTILE as HOSTILE_BUNDLES
from ..transcripts.test_transcripts import ROOT, TRANSCRIPTS, options
from .test_check import btuf

TREES = sorted((ROOT / "trees").glob("*.yaml"))


def store_contents(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.glob("*"))} if folder.is_dir() else {}


def run(capsys, *args) -> tuple[int, str, str]:
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def bt_cpp_loads(xml: str) -> None:
    """BehaviorTree.CPP's real parser builds the tree (skills registered as plain nodes)."""
    from ..btuf.test_btcpp_runtime import Trace, bt_cpp_factory

    bt_cpp_factory({}, Trace()).create_tree_from_text(xml)


@pytest.fixture(scope="module")
def transcript_trees(registry, tmp_path_factory):
    """Every distinct tree the transcripts build, after every input, by (transcript, line)."""
    pytest.importorskip("pybullet")
    found: dict[str, object] = {}
    for path in TRANSCRIPTS:
        lines = read_transcript(path)
        if any(line.kind == "audio" for line in lines):
            continue
        opts = options(path)
        base = tmp_path_factory.mktemp(path.stem)
        start = files.load(ROOT / opts["tree"], registry) if "tree" in opts else None
        manager = open_session(SessionOptions(base / "session", scenario=opts.get("scenario", "base"),
                                              seed=int(opts.get("seed", 0)), store=TreeStore(base / "store"),
                                              start=start, registry=registry))
        manager.pictures = False
        seen = {}

        def keep(line, turn, manager=manager, seen=seen, stem=path.stem) -> None:
            if manager.tree not in seen.values():
                seen[f"{stem}:{line.number}"] = manager.tree

        try:
            replay(manager, lines, on_turn=keep)
        finally:
            manager.close()
        found.update(seen)
    return found


def round_trip(tree, registry, tmp_path: Path, capsys) -> None:
    source = files.save(tree, tmp_path / "tree.yaml")
    xml_path = tmp_path / "tree.xml"
    code, _, err = run(capsys, "export", source, "--format", "btcpp", "-o", xml_path)
    assert code == 0, err
    xml = xml_path.read_text(encoding="utf-8")
    assert ET.fromstring(xml).get("BTCPP_format") == "4"
    bt_cpp_loads(xml)
    store = tmp_path / "store"
    code, out, err = run(capsys, "import", xml_path, "--store", store, "--as", "imported", "--force")
    assert code == 0, err
    assert TreeStore(store).load("imported", registry) == tree.renamed("imported")


@pytest.mark.parametrize("path", TREES, ids=lambda p: p.name)
def test_every_tree_in_trees_goes_through_bt_cpp_unchanged(path, registry, tmp_path, capsys):
    pytest.importorskip("behaviortreepy")
    round_trip(files.load(path, registry), registry, tmp_path, capsys)


def test_every_tree_the_transcripts_build_goes_through_bt_cpp_unchanged(transcript_trees, registry, tmp_path, capsys):
    pytest.importorskip("behaviortreepy")
    assert len(transcript_trees) >= 20  # each transcript's trees, edit by edit
    for number, (where, tree) in enumerate(transcript_trees.items()):
        folder = tmp_path / str(number)
        folder.mkdir()
        round_trip(tree, registry, folder, capsys)


def test_export_prints_by_saved_name_and_writes_a_bundle(phase2, registry, tmp_path, capsys):
    store = tmp_path / "store"
    TreeStore(store).save(phase2, "pick and place")
    code, out, _ = run(capsys, "export", "pick and place", "--store", store)
    assert code == 0 and out.startswith("<?xml") and 'main_tree_to_execute="pick_and_place"' in out
    bundle = tmp_path / "share.yaml"
    code, _, err = run(capsys, "export", "pick and place", "--store", store, "--bundle", bundle)
    assert code == 0, err
    other = tmp_path / "other"
    code, out, err = run(capsys, "import", bundle, "--store", other)
    assert code == 0, err
    assert "Imported 'pick and place'" in out
    assert TreeStore(other).load("pick and place", registry) == phase2.renamed("pick and place")


def test_a_name_already_saved_is_refused_without_force_and_replaced_with_it(phase1, phase2, registry, tmp_path, capsys):
    store = tmp_path / "store"
    TreeStore(store).save(phase1, "task")
    xml = tmp_path / "task.xml"
    xml.write_text(to_xml(phase2.renamed("task"), registry), encoding="utf-8")
    before = store_contents(store)
    code, _, err = run(capsys, "import", xml, "--store", store)  # pytest's stdin is no terminal: nobody to ask
    assert code == 1 and "already saved" in err and "--force" in err
    assert store_contents(store) == before
    code, _, err = run(capsys, "import", xml, "--store", store, "--force")
    assert code == 0, err
    assert TreeStore(store).load("task", registry) == phase2.renamed("task")


def test_a_terminal_is_asked_before_replacing(phase1, phase2, registry, tmp_path, monkeypatch):
    from btuf_cli.sharing import import_tree

    store = TreeStore(tmp_path / "store")
    store.save(phase1, "task")
    xml = tmp_path / "task.xml"
    xml.write_text(to_xml(phase2.renamed("task"), registry), encoding="utf-8")
    asked = []
    with pytest.raises(Exception, match="Nothing was imported"):
        import_tree(xml, store, registry, ask=lambda q: asked.append(q) or False)
    assert "already saved" in asked[0] and store.load("task", registry) == phase1.renamed("task")
    import_tree(xml, store, registry, ask=lambda q: True)
    assert store.load("task", registry) == phase2.renamed("task")


def test_a_bundle_warning_is_refused_without_force(phase2, registry, tmp_path, capsys):
    text = make_bundle(phase2, registry)
    data = __import__("yaml").safe_load(text)
    reach = next(s for s in data["skills"] if s["id"] == "ReachObjectWithArm")
    reach["needs"] = ["ObstacleRemoved"]  # taught where reaching needed a clear path
    from btuf.bundle import content_digest

    data["sha256"] = content_digest(data)
    path = tmp_path / "needs.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    store = tmp_path / "store"
    code, _, err = run(capsys, "import", path, "--store", store)
    assert code == 1 and "needs" in err and "--force" in err and store_contents(store) == {}
    code, _, err = run(capsys, "import", path, "--store", store, "--force")
    assert code == 0, err


@pytest.mark.parametrize("name", list(HOSTILE_XML))
def test_hostile_xml_is_refused_by_the_command_and_the_store_is_unchanged(name, phase1, tmp_path, capsys):
    store = tmp_path / "store"
    TreeStore(store).save(phase1, "T")  # a tree already there, which nothing may touch
    before = store_contents(store)
    text, _pattern = HOSTILE_XML[name]
    path = tmp_path / "hostile.xml"
    path.write_bytes(text if isinstance(text, bytes) else text.encode("utf-8"))
    code, out, err = run(capsys, "import", path, "--store", store, "--force")
    assert code == 1, out
    assert err.startswith("btuf: ") and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert store_contents(store) == before


def test_hostile_bundles_are_refused_by_the_command(tmp_path, capsys):
    store = tmp_path / "store"
    assert len(HOSTILE_BUNDLES) >= 15
    for name, (raw, _pattern) in sorted(HOSTILE_BUNDLES.items()):
        path = tmp_path / f"{name}.bundle"
        path.write_bytes(raw if isinstance(raw, bytes) else raw.encode("utf-8"))
        code, out, err = run(capsys, "import", path, "--store", store, "--force")
        assert code == 1, f"{name}: {out}"
        assert len(err.strip().splitlines()) == 1, name
    assert store_contents(store) == {}


def test_a_hostile_file_through_the_real_command_line(tmp_path):
    text, _ = HOSTILE_XML["billion laughs"]
    path = tmp_path / "lol.xml"
    path.write_text(text, encoding="utf-8")
    result = btuf("import", path, "--store", tmp_path / "store")
    assert result.returncode == 1 and "DTD" in result.stderr and "Traceback" not in result.stderr
    assert not (tmp_path / "store").exists() or store_contents(tmp_path / "store") == {}


def test_skills_btcpp_models_is_a_models_file_groot2_imports(registry, tmp_path, capsys):
    out_file = tmp_path / "models.xml"
    code, _, err = run(capsys, "skills", "--btcpp-models", "-o", out_file)
    assert code == 0, err
    root = ET.fromstring(out_file.read_text(encoding="utf-8"))
    assert root.tag == "root" and root.get("BTCPP_format") == "4"
    declared = {e.get("ID") for e in root.find("TreeNodesModel")}
    assert declared == {spec.id for spec in registry}
    code, out, _ = run(capsys, "skills", "--btcpp-models")
    assert code == 0 and ET.fromstring(out).get("BTCPP_format") == "4"


def test_export_the_tree_by_phrase_writes_xml_bt_cpp_loads(registry, tmp_path):
    from btuf import from_xml
    from dialogue.manager import DialogueManager

    manager = DialogueManager(registry, tmp_path / "session", store=TreeStore(tmp_path / "store"), pictures=False)
    manager.handle("the task is done when the object is placed on the table")
    manager.handle("add free arm, reach object and grasp object")
    turn = manager.handle("export the tree")
    assert "BehaviorTree.CPP XML" in turn.reply and not turn.changed
    path = Path(turn.reply.rsplit(": ", 1)[1].rstrip("."))
    xml = path.read_text(encoding="utf-8")
    assert from_xml(xml, registry) == manager.tree
    if __import__("importlib").util.find_spec("behaviortreepy"):
        bt_cpp_loads(xml)
