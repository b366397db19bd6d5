"""BehaviorTree.CPP v4 XML without BT.CPP: the round trip, the mapping, foreign files, hostile files.

test_btcpp_runtime.py runs the same XML in BT.CPP itself (behaviortreepy).
"""

from __future__ import annotations

import re
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from hypothesis import given, strategies as st

from btuf import (
    BTUFError, InvalidTree, Kind, Mode, Node, Role, Runner, Tree, TreeFileError, XMLTreeError, files, from_xml,
    models_xml, new_tree, to_xml,
)
from btuf.btcpp import MAX_XML_BYTES, tree_id

from .random_trees import any_trees, guided_trees
from .scripted import F, ScriptedSkills
from .test_properties import REGISTRY, edits, run_edits

TREES = sorted((Path(__file__).resolve().parents[2] / "trees").glob("*.yaml"))


def doc(body: str, *, main: str | None = None, extra: str = "") -> str:
    """A BT.CPP v4 document holding one tree `T` with `body` (or `extra` trees)."""
    head = f' main_tree_to_execute="{main}"' if main else ""
    return f'<root BTCPP_format="4"{head}><BehaviorTree ID="T">{body}</BehaviorTree>{extra}</root>'


def tags(xml: str) -> list[tuple[str, str | None]]:
    """(tag, role) of every node under the <BehaviorTree>, parents first."""
    tree = ET.fromstring(xml).find("BehaviorTree")
    return [(e.tag, e.get("_btuf_role")) for e in tree.iter() if e is not tree]


# -- the round trip ------------------------------------------------------------


@given(guided_trees)
def test_random_guided_trees_come_back_identical(tree):
    assert from_xml(to_xml(tree, REGISTRY), REGISTRY) == tree


@given(any_trees())
def test_random_expert_trees_come_back_identical(tree):
    back = from_xml(to_xml(tree, REGISTRY), REGISTRY)
    assert back == tree
    assert back.mode is tree.mode and back.next_id == tree.next_id


@pytest.mark.parametrize("path", TREES, ids=lambda p: p.name)
def test_every_tree_in_trees_comes_back_identical(path):
    tree = files.load(path, REGISTRY)
    xml = to_xml(tree, REGISTRY)
    assert from_xml(xml, REGISTRY) == tree
    assert to_xml(from_xml(xml, REGISTRY), REGISTRY) == xml  # and the export is deterministic


def test_an_empty_new_tree_round_trips_through_always_success():
    tree = new_tree("fresh")
    xml = to_xml(tree, REGISTRY)
    assert '<AlwaysSuccess name="steps" _btuf_id="n1" _btuf_role="steps" _btuf_kind="sequence" />' in xml
    assert from_xml(xml, REGISTRY) == tree


def test_import_can_rename_the_tree(phase1):
    renamed = from_xml(to_xml(phase1, REGISTRY), REGISTRY, name="pick and place")
    assert renamed == phase1.renamed("pick and place")


def test_a_node_added_in_groot_without_an_id_gets_a_fresh_one(phase1):
    xml = to_xml(phase1, REGISTRY).replace(
        '<PlaceObjectOnTable name="6. place object" _btuf_id="n13" />',
        '<PlaceObjectOnTable name="6. place object" _btuf_id="n13" /><Idler name="added in Groot2" />',
    )
    tree = from_xml(xml, REGISTRY)
    added = tree.root.children[0].children[0].children[1].children[-1]
    assert (added.skill, added.id) == ("Idler", f"n{phase1.next_id}")
    assert tree.next_id == phase1.next_id + 1


# -- the mapping -----------------------------------------------------------------


def test_guided_composites_map_by_btuf_memory_rule(phase2):
    xml = to_xml(phase2, REGISTRY)
    assert tags(xml) == [
        ("Fallback", "root"),  # R0 has memory: a failed behaviour is not retried before its alternatives
        ("Sequence", "behaviour"),
        ("ReactiveFallback", "goal"),  # F0 re-checks the goal every tick
        ("ObjectPlacedOnTable", None),
        ("Sequence", "steps"),  # steps have memory
        ("FreeArmFromUnderneathTable", None),
        ("ReactiveFallback", "chain"),  # a chain re-checks its condition every tick
        ("ObstacleRemoved", None),
        ("RemoveObstacleWithGripper", None),
        ("ReachObjectWithArm", None),
        ("GraspObjectWithGripper", None),
        ("LiftObjectFromTableWithArm", None),
        ("InspectObjectWhileLiftedFromTable", None),
        ("PlaceObjectOnTable", None),
        ("Idler", "reset"),
        ("Idler", "reset"),
    ]
    assert '<ReachObjectWithArm name="3. reach object" _btuf_id="n9" />' in xml
    assert 'name="2. check obstacle removed"' in xml and 'name="goal 1: object placed"' in xml


def test_parallel_inverter_and_empty_composites_map_as_the_table_says():
    leaf = lambda i, skill, kind=Kind.ACTION: Node(i, kind, skill=skill)  # noqa: E731
    root = Node("n1", Kind.SEQUENCE, children=(
        Node("n2", Kind.PARALLEL, policy="all", children=(leaf("n3", "Idler"), leaf("n4", "Idler"))),
        Node("n5", Kind.PARALLEL, policy="one", children=(leaf("n6", "Idler"),)),
        Node("n7", Kind.INVERTER, children=(leaf("n8", "ObstacleRemoved", Kind.CONDITION),)),
        Node("n9", Kind.FALLBACK, label="nothing"),
        Node("n10", Kind.PARALLEL, policy="one"),
    ))
    tree = Tree("shapes", root, Mode.EXPERT, next_id=11)
    xml = to_xml(tree, REGISTRY)
    model = ET.fromstring(xml).find("BehaviorTree/Sequence")
    seen = [(e.tag, {k: v for k, v in e.attrib.items() if k != "_btuf_id"}) for e in model]
    assert seen == [
        ("Parallel", {"success_count": "-1", "failure_count": "1"}),
        ("Parallel", {"success_count": "1", "failure_count": "1"}),
        ("Inverter", {}),
        ("AlwaysFailure", {"name": "nothing", "_btuf_kind": "fallback"}),  # an empty fallback fails
        ("AlwaysSuccess", {"_btuf_kind": "parallel", "_btuf_policy": "one"}),  # an empty parallel succeeds
    ]
    assert from_xml(xml, REGISTRY) == tree


def test_the_document_declares_every_skill_it_uses_with_its_description(phase2):
    root = ET.fromstring(to_xml(phase2, REGISTRY))
    assert root.attrib == {"BTCPP_format": "4", "main_tree_to_execute": "pick_inspect_place"}
    [tree] = root.findall("BehaviorTree")
    assert tree.get("ID") == "pick_inspect_place" and tree.get("_btuf_mode") == "guided"
    declared = {e.get("ID"): (e.tag, e.findtext("description")) for e in root.find("TreeNodesModel")}
    used = {n.skill for n in phase2.nodes() if n.is_leaf}
    assert set(declared) == used
    assert declared["ObstacleRemoved"] == ("Condition", REGISTRY.spec("ObstacleRemoved").description)
    assert declared["ReachObjectWithArm"] == ("Action", REGISTRY.spec("ReachObjectWithArm").description)


@pytest.mark.parametrize("name, ident", [
    ("pick inspect place", "pick_inspect_place"),
    ("3 steps: a/b.c", "tree_3_steps_a_b_c"),
    ('<a & "b" \'c\'>', "a_b_c"),
    ("Root", "Root_tree"),
    ("root", "root_tree"),
    ("café au lait", "cafe_au_lait"),
    ("  ", "BTUF_tree"),
    ("Idler", "Idler_tree"),  # a tree may not be named like a node type
    ("Sequence", "Sequence_tree"),
])
def test_tree_ids_are_valid_bt_cpp_names(name, ident):
    reserved = [spec.id for spec in REGISTRY]
    assert tree_id(name, reserved) == ident
    assert re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", ident)


def test_models_file_declares_every_skill_for_groot2():
    root = ET.fromstring(models_xml(REGISTRY))
    assert root.tag == "root" and root.get("BTCPP_format") == "4"
    entries = list(root.find("TreeNodesModel"))
    assert [(e.tag, e.get("ID")) for e in entries] == [
        ("Condition" if spec.kind.value == "condition" else "Action", spec.id) for spec in REGISTRY
    ]
    assert all(e.findtext("description") for e in entries)


def test_a_name_xml_cannot_hold_is_refused_on_export():
    tree = new_tree("bell\x07")
    with pytest.raises(XMLTreeError, match=r"control character U\+0007"):
        to_xml(tree, REGISTRY)


def test_a_tree_that_breaks_the_rules_is_not_exported():
    broken = Tree("broken", Node("n1", Kind.INVERTER, children=()), Mode.EXPERT, 2)
    with pytest.raises(InvalidTree):
        to_xml(broken, REGISTRY)


# -- foreign files -----------------------------------------------------------------

GROOT2_FILE = """<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="PickAndPlace">
  <BehaviorTree ID="PickAndPlace" _fullpath="">
    <ReactiveFallback name="done or do it">
      <ObjectPlacedOnTable/>
      <Sequence name="pick and place">
        <ReactiveSequence name="arm free">
          <Inverter>
            <ArmBlockedByTable/>
          </Inverter>
          <SubTree ID="ClearPath" _autoremap="true"/>
        </ReactiveSequence>
        <Action ID="ReachObjectWithArm" name="reach" _uid="7"/>
        <GraspObjectWithGripper/>
        <PlaceObjectOnTable _description="put it back"/>
      </Sequence>
    </ReactiveFallback>
  </BehaviorTree>

  <BehaviorTree ID="ClearPath">
    <ReactiveFallback>
      <Condition ID="ObstacleRemoved"/>
      <RemoveObstacleWithGripper/>
    </ReactiveFallback>
  </BehaviorTree>

  <!-- Description of Node Models (used by Groot) -->
  <TreeNodesModel>
    <Condition ID="ArmBlockedByTable" editable="true"/>
    <Action ID="GraspObjectWithGripper" editable="true"/>
    <Condition ID="ObjectPlacedOnTable" editable="true"/>
    <Condition ID="ObstacleRemoved" editable="true"/>
    <Action ID="PlaceObjectOnTable" editable="true"/>
    <Action ID="ReachObjectWithArm" editable="true"/>
    <Action ID="RemoveObstacleWithGripper" editable="true"/>
  </TreeNodesModel>
</root>
"""


def shape(node: Node):
    """(kind, skill or label, children) without ids."""
    return (node.kind.value, node.skill or node.label, [shape(c) for c in node.children])


def test_a_groot2_file_loads_as_an_expert_tree():
    tree = from_xml(GROOT2_FILE, REGISTRY)
    assert (tree.name, tree.mode) == ("PickAndPlace", Mode.EXPERT)
    assert shape(tree.root) == ("fallback", "done or do it", [
        ("condition", "ObjectPlacedOnTable", []),
        ("sequence", "pick and place", [
            ("sequence", "arm free", [
                ("inverter", "", [("condition", "ArmBlockedByTable", [])]),
                ("fallback", "", [("condition", "ObstacleRemoved", []), ("action", "RemoveObstacleWithGripper", [])]),
            ]),
            ("action", "ReachObjectWithArm", []),
            ("action", "GraspObjectWithGripper", []),
            ("action", "PlaceObjectOnTable", []),
        ]),
    ])
    assert [n.id for n in tree.nodes()] == [f"n{i}" for i in range(1, 13)] and tree.next_id == 13
    assert all(n.role is None for n in tree.nodes())


def test_a_foreign_tree_runs_in_btuf_and_exports_back_to_the_same_tree():
    tree = from_xml(GROOT2_FILE, REGISTRY)
    skills = ScriptedSkills(scripts={k: [F] for k in ("ObjectPlacedOnTable", "ArmBlockedByTable", "ObstacleRemoved")})
    report = Runner(tree, skills.registry()).run()
    assert report.outcome == "success"
    assert report.executed == [
        "RemoveObstacleWithGripper", "ReachObjectWithArm", "GraspObjectWithGripper", "PlaceObjectOnTable",
    ]
    assert from_xml(to_xml(tree, REGISTRY), REGISTRY) == tree


def test_foreign_always_success_and_failure_are_empty_composites():
    tree = from_xml(doc('<Fallback><AlwaysFailure name="never"/><AlwaysSuccess/></Fallback>'), REGISTRY)
    assert shape(tree.root) == ("fallback", "", [("fallback", "never", []), ("sequence", "", [])])


def test_a_composite_whose_memory_cannot_show_is_accepted_either_way():
    # Only the first child can be RUNNING, so re-ticking or not makes no difference.
    tree = from_xml(doc("<ReactiveSequence><FreeArmFromUnderneathTable/><ObstacleRemoved/></ReactiveSequence>"), REGISTRY)
    assert shape(tree.root)[0] == "sequence"
    tree = from_xml(doc("<Sequence><ObstacleRemoved/><ArmBlockedByTable/></Sequence>"), REGISTRY)
    assert shape(tree.root)[0] == "sequence"


def test_a_parallel_with_every_child_needed_reads_as_policy_all():
    tree = from_xml(doc('<Parallel success_count="2"><Idler/><Idler/></Parallel>'), REGISTRY)
    assert tree.root.policy == "all"
    assert from_xml(doc("<Parallel><Idler/></Parallel>"), REGISTRY).root.policy == "all"  # BT.CPP's defaults


# -- hostile and broken files: all refused, one line each ------------------------------

BILLION_LAUGHS = (
    '<?xml version="1.0"?><!DOCTYPE lolz [<!ENTITY lol "lol">'
    + "".join(f'<!ENTITY lol{i} "{("&lol" + str(i - 1) + ";") * 10 if i > 1 else "&lol;" * 10}">' for i in range(1, 10))
    + ']><root BTCPP_format="4">&lol9;</root>'
)
QUADRATIC = f'<!DOCTYPE r [<!ENTITY a "{"x" * 50_000}">]><root BTCPP_format="4">{"&a;" * 20}</root>'
# Each tree uses the next ten times: 10**6 leaves if inlined without a bound.
SUBTREE_BOMB = (
    '<root BTCPP_format="4" main_tree_to_execute="T0">'
    + "".join(f'<BehaviorTree ID="T{i}"><Sequence>' + f'<SubTree ID="T{i + 1}"/>' * 10 + "</Sequence></BehaviorTree>"
              for i in range(6))
    + '<BehaviorTree ID="T6"><Idler/></BehaviorTree></root>'
)
HOSTILE = {
    "billion laughs": (BILLION_LAUGHS, r"declares a DTD"),
    "quadratic blowup": (QUADRATIC, r"declares a DTD"),
    "external entity": ('<!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/passwd">]><root BTCPP_format="4">&x;</root>', r"DTD"),
    "external DTD": ('<!DOCTYPE root SYSTEM "http://127.0.0.1:9/evil.dtd"><root BTCPP_format="4"/>', r"DTD"),
    "bare DTD": ("<!DOCTYPE root><root BTCPP_format='4'/>", r"DTD"),
    "undefined entity": (doc("&passwd;"), r"not well-formed XML \(line 1, column \d+\): undefined entity"),
    "depth 300": ('<root BTCPP_format="4">' + "<Sequence>" * 300 + "</Sequence>" * 300 + "</root>", r"more than 256 levels"),
    "2 MB": (doc("<Idler/>" + " " * 2_000_000), r"too large \(2,000,\d+ bytes"),
    "malformed": (doc("<Sequence><Idler></Sequence>"), r"not well-formed XML \(line 1"),
    "truncated": ('<root BTCPP_format="4"><BehaviorTree ID="T">', r"no element found"),
    "empty": ("  \n ", r"is empty"),
    "binary": (b"\x89PNG\r\n\x1a\n\x00\x00", r"not well-formed"),
    "unknown node type": (doc("<Sequence><ReachObjctWithArm/><Idler/></Sequence>"),
                          r"at T/Sequence/ReachObjctWithArm \(line 1\): BTUF knows no node type ReachObjctWithArm\. "
                          r"Did you mean ReachObjectWithArm\?"),
    "script node": (doc('<Sequence><Script code="done:=true"/><Idler/></Sequence>'),
                    r"at T/Sequence/Script .*cannot run BehaviorTree\.CPP's Script nodes"),
    "script attribute": (doc('<Idler _skipIf="done"/>'), r"script attribute _skipIf"),
    "wrong root": ('<BehaviorTree ID="T"><Idler/></BehaviorTree>', r"top element is <BehaviorTree>, not <root>"),
    "html": ("<html><body>hi</body></html>", r"top element is <html>"),
    "missing BTCPP_format": ('<root><BehaviorTree ID="T"><Idler/></BehaviorTree></root>', r'no BTCPP_format="4"'),
    "format 3": ('<root BTCPP_format="3"><BehaviorTree ID="T"><Idler/></BehaviorTree></root>', r"format 3"),
    "include": ('<root BTCPP_format="4"><include path="/etc/passwd"/></root>', r"<include>"),
    "xinclude": (doc('<xi:include xmlns:xi="http://www.w3.org/2001/XInclude" href="file:///etc/passwd"/>'),
                 r"knows no node type \{http://www\.w3\.org/2001/XInclude\}include"),
    "port on a skill": (doc('<ReachObjectWithArm target="{goal}"/>'), r"ReachObjectWithArm has no port 'target'"),
    "action as condition": (doc('<Condition ID="ReachObjectWithArm"/>'), r"is an action in BTUF's skills, not a condition"),
    "model disagrees": (doc("<Idler/>") .replace("</root>", '<TreeNodesModel><Condition ID="Idler"/></TreeNodesModel></root>'),
                        r"declares Idler as a condition"),
    "memory that would differ": (doc("<Sequence><ObstacleRemoved/><ReachObjectWithArm/></Sequence>"),
                                 r"at T/Sequence .*Write ReactiveSequence here"),
    "reactive that would differ": (doc("<ReactiveSequence><FreeArmFromUnderneathTable/><ReachObjectWithArm/></ReactiveSequence>"),
                                   r"Write Sequence here"),
    "parallel threshold": (doc('<Parallel success_count="2"><Idler/><Idler/><Idler/></Parallel>'), r"not 2"),
    "parallel failure count": (doc('<Parallel failure_count="2"><Idler/><Idler/></Parallel>'), r"failure_count must be 1"),
    "inverter of two": (doc("<Inverter><Idler/><Idler/></Inverter>"), r"exactly one node, not 2"),
    "empty control": (doc("<Sequence/>"), r"needs at least one child"),
    "skill with children": (doc("<Idler><Idler/></Idler>"), r"cannot hold other nodes"),
    "subtree cycle": (doc('<SubTree ID="U"/>', main="T", extra='<BehaviorTree ID="U"><SubTree ID="T"/></BehaviorTree>'),
                      r"uses itself \(T -> U -> T\)"),
    "subtree bomb": (SUBTREE_BOMB, r"more than 5000 nodes"),
    "missing subtree": (doc('<SubTree ID="Clearpath"/>', extra='<BehaviorTree ID="ClearPath"><Idler/></BehaviorTree>', main="T"),
                        r"holds no <BehaviorTree ID=\"Clearpath\">\. Did you mean ClearPath\?"),
    "two trees, no main": (doc("<Idler/>", extra='<BehaviorTree ID="U"><Idler/></BehaviorTree>'), r"names none"),
    "main missing": (doc("<Idler/>", main="Main"), r"names Main in main_tree_to_execute"),
    "two root nodes": (doc("<Idler/><Idler/>"), r"exactly one root node, not 2"),
    "newer BTUF": (doc('<Idler _btuf_id="n1"/>').replace('ID="T"', 'ID="T" _btuf_format="2"'), r"newer BTUF \(format 2\)"),
    "broken guided structure": (doc('<Idler _btuf_id="n1" _btuf_role="reset"/>').replace('ID="T"', 'ID="T" _btuf_format="1"'),
                                r"guided structure"),
    "duplicate ids": (doc('<Sequence _btuf_id="n1"><Idler _btuf_id="n1"/></Sequence>')
                      .replace('ID="T"', 'ID="T" _btuf_format="1" _btuf_mode="expert"'), r"share the id n1"),
}


@pytest.mark.parametrize("name", list(HOSTILE))
def test_hostile_and_broken_files_are_refused_in_one_line(name):
    text, pattern = HOSTILE[name]
    started = time.process_time()  # CPU time: the machine may be busy
    with pytest.raises(XMLTreeError) as caught:
        from_xml(text, REGISTRY, source="tree.xml")
    message = str(caught.value)
    assert isinstance(caught.value, TreeFileError) and isinstance(caught.value, BTUFError)
    assert "\n" not in message and message.startswith("tree.xml")
    assert re.search(pattern, message), message
    assert time.process_time() - started < 2


def test_an_unknown_node_is_named_with_its_path_and_suggestion():
    with pytest.raises(XMLTreeError) as caught:
        from_xml(doc('<Sequence name="main"><Scrpt/><Action ID="GraspTheObject"/></Sequence>'), REGISTRY)
    error = caught.value
    assert error.node_path == "T/Sequence[main]/Scrpt"
    assert "The file also uses GraspTheObject" in error.message


def test_a_selector_from_py_trees_is_pointed_to_fallback():
    with pytest.raises(XMLTreeError, match=r"Did you mean Fallback\?") as caught:
        from_xml(doc("<Selector><Idler/></Selector>"), REGISTRY)
    assert caught.value.suggestions == ("Fallback",)


@given(st.binary(max_size=600))
def test_random_bytes_raise_only_xml_tree_errors(raw):
    try:
        from_xml(raw, REGISTRY)
    except XMLTreeError as exc:
        assert "\n" not in exc.message


@given(st.lists(edits, max_size=12), st.integers(0, 4000), st.integers(0, 255))
def test_damaged_exports_raise_only_xml_tree_errors(sequence, cut, byte):
    xml = to_xml(run_edits(sequence).current, REGISTRY).encode()
    for damaged in (xml[:cut], xml[:cut] + bytes([byte]) + xml[cut + 1:]):
        try:
            from_xml(damaged, REGISTRY)
        except XMLTreeError as exc:
            assert "\n" not in exc.message


def test_the_size_limit_is_checked_before_parsing():
    text = "<" * (MAX_XML_BYTES + 1)  # would be a parse error, but the size is refused first
    with pytest.raises(XMLTreeError, match="too large"):
        from_xml(text, REGISTRY)
