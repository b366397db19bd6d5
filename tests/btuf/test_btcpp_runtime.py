"""BehaviorTree.CPP itself loads and runs BTUF's exports, tick for tick like BTUF's py_trees build.

Every skill is registered with BT.CPP as a scripted action (stateful, so it can
be RUNNING) or condition; py_trees gets the same scripts through the registry's
factories. A script is a string of statuses, one per tick of that node
("RRS": running, running, success); the last one repeats. A trace is, per
tick, the root's status, the leaves ticked in order with what they returned,
and the running leaves that were halted.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import py_trees
import pytest
from hypothesis import given, strategies as st
from py_trees.common import Status

from btuf import Kind, Mode, Node, Runner, Tree, XMLTreeError, build, files, from_xml, models_xml, to_xml
from btuf.registry import SkillKind
from skills import load_registry

from .random_trees import any_trees
from .test_properties import ACTIONS, CONDITIONS, REGISTRY

bt = pytest.importorskip("behaviortreepy", reason="behaviortreepy (BT.CPP v4 bindings, a dev dependency) is not installed")

TREES = sorted((Path(__file__).resolve().parents[2] / "trees").glob("*.yaml"))
PY_TREES = {"S": Status.SUCCESS, "F": Status.FAILURE, "R": Status.RUNNING}
BT_CPP = {"S": bt.NodeStatus.SUCCESS, "F": bt.NodeStatus.FAILURE, "R": bt.NodeStatus.RUNNING}
LETTERS = {**{v: k for k, v in PY_TREES.items()}, **{v.name: k for k, v in BT_CPP.items()}}
KINDS = {spec.id: spec.kind for spec in REGISTRY}


@dataclass
class Trace:
    ticks: list[tuple[str, tuple[tuple[str, str], ...], tuple[str, ...]]] = field(default_factory=list)
    started: list[str] = field(default_factory=list)  # actions, each time one starts
    ticked: list[tuple[str, str]] = field(default_factory=list)  # this tick's leaves
    halted: list[str] = field(default_factory=list)  # this tick's halted leaves

    def play(self, skill: str, scripts: dict[str, str], position: int) -> str:
        script = scripts.get(skill, "S")
        letter = script[min(position, len(script) - 1)]
        self.ticked.append((skill, letter))
        return letter

    def end_tick(self, root_status: str) -> None:
        self.ticks.append((root_status, tuple(self.ticked), tuple(sorted(self.halted))))
        self.ticked, self.halted = [], []


class Played(py_trees.behaviour.Behaviour):
    """A py_trees leaf that plays its script, one status per tick, and reports into a Trace."""

    def __init__(self, skill: str, scripts: dict[str, str], trace: Trace) -> None:
        super().__init__(skill)
        self.skill, self.scripts, self.trace, self.position = skill, scripts, trace, 0

    def initialise(self) -> None:
        if KINDS[self.skill] is SkillKind.ACTION:
            self.trace.started.append(self.skill)

    def update(self) -> Status:
        self.position += 1
        return PY_TREES[self.trace.play(self.skill, self.scripts, self.position - 1)]

    def terminate(self, new_status: Status) -> None:
        if new_status is Status.INVALID and self.status is Status.RUNNING:
            self.trace.halted.append(self.skill)


def played_registry(scripts: dict[str, str], trace: Trace):
    registry = load_registry(plugins=False)
    for spec in list(registry):
        registry.implement(spec.id, lambda node_id, spec, context: Played(spec.id, scripts, trace), replace=True)
    return registry


def py_trees_trace(tree: Tree, scripts: dict[str, str], limit: int = 60) -> Trace:
    """BTUF's own build of the tree, ticked until it finishes (or `limit` ticks)."""
    trace = Trace()
    root = build(tree, played_registry(scripts, trace)).root
    for _ in range(limit):
        root.tick_once()
        trace.end_tick(LETTERS[root.status])
        if root.status is not Status.RUNNING:
            break
    return trace


def bt_cpp_factory(scripts: dict[str, str], trace: Trace, skip: str | None = None):
    """A BT.CPP factory with every skill (but `skip`) registered to play its script."""
    factory = bt.BehaviorTreeFactory()
    positions: dict[int, int] = {}

    def player(skill: str, start: bool = False):
        def tick(node):
            if start:
                trace.started.append(skill)
            position = positions.get(node.uid(), 0)
            positions[node.uid()] = position + 1
            return BT_CPP[trace.play(skill, scripts, position)]
        return tick

    for spec in REGISTRY:
        if spec.id == skip:
            continue
        if spec.kind is SkillKind.CONDITION:
            factory.register_simple_condition(spec.id, player(spec.id))
        else:
            halted = lambda node, skill=spec.id: trace.halted.append(skill)  # noqa: E731
            factory.register_simple_stateful_action(spec.id, player(spec.id, start=True), player(spec.id), halted)
    return factory


def bt_cpp_trace(xml: str, scripts: dict[str, str], limit: int = 60) -> Trace:
    """BT.CPP's own parser and engine on the exported text."""
    trace = Trace()
    factory = bt_cpp_factory(scripts, trace)
    tree = factory.create_tree_from_text(xml)
    for _ in range(limit):
        status = tree.tick_exactly_once()
        trace.end_tick(LETTERS[status.name])
        if status != bt.NodeStatus.RUNNING:
            break
    tree.halt_tree()
    return trace


def same_run(tree: Tree, scripts: dict[str, str]) -> Trace:
    """Both engines on the same tree and scripts; they must agree tick by tick."""
    ours, theirs = py_trees_trace(tree, scripts), bt_cpp_trace(to_xml(tree, REGISTRY), scripts)
    assert theirs.ticks == ours.ticks
    assert theirs.started == ours.started
    return ours


# -- the thesis's trees --------------------------------------------------------------

SCRIPTS = {
    "everything succeeds at once": {},
    "slow actions, goal not met": {**{a: "RRS" for a in ACTIONS}, **{c: "F" for c in CONDITIONS}},
    "the reach fails": {**{a: "RS" for a in ACTIONS}, "ReachObjectWithArm": "RF", **{c: "F" for c in CONDITIONS}},
    "the goal comes true mid-run": {**{a: "RRRS" for a in ACTIONS}, "ObjectPlacedOnTable": "FFFFFS"},
    "the obstacle is gone mid-removal": {**{a: "RS" for a in ACTIONS}, "RemoveObstacleWithGripper": "RRRRS",
                                         "ObjectPlacedOnTable": "F", "ObstacleRemoved": "FFS"},
}


@pytest.mark.parametrize("scripts", list(SCRIPTS))
@pytest.mark.parametrize("path", TREES, ids=lambda p: p.name)
def test_every_tree_in_trees_runs_in_bt_cpp_as_in_btuf(path, scripts):
    tree = files.load(path, REGISTRY)
    trace = same_run(tree, SCRIPTS[scripts])
    assert trace.ticks[-1][0] in "SF"  # it finished
    report = Runner(tree, played_registry(SCRIPTS[scripts], Trace())).run()
    assert report.executed == trace.started  # BTUF's run report lists what BT.CPP started
    assert from_xml(to_xml(tree, REGISTRY), REGISTRY) == tree


scripts_strategy = st.fixed_dictionaries({
    **{a: st.text("SFR", min_size=1, max_size=4) for a in ACTIONS},
    **{c: st.text("SF", min_size=1, max_size=4) for c in CONDITIONS},  # BT.CPP conditions never run
})


@given(any_trees(kinds=(Kind.SEQUENCE, Kind.FALLBACK)), scripts_strategy)
def test_random_trees_run_in_bt_cpp_as_in_btuf(tree, scripts):
    same_run(tree, scripts)


@given(any_trees())
def test_random_exports_with_parallels_load_in_bt_cpp(tree):
    trace = Trace()
    bt_cpp_factory({}, trace).create_tree_from_text(to_xml(tree, REGISTRY))


# -- each composite, tick by tick, with RUNNING children -------------------------------

FREE, REACH, PLACE = "FreeArmFromUnderneathTable", "ReachObjectWithArm", "PlaceObjectOnTable"
CLEAR, PLACED = "ObstacleRemoved", "ObjectPlacedOnTable"


def expert(kind: Kind, *skills: str, policy: str | None = None) -> Tree:
    leaves = tuple(Node(f"n{i}", Kind(KINDS[s].value), skill=s) for i, s in enumerate(skills, start=2))
    return Tree("composite", Node("n1", kind, children=leaves, policy=policy), Mode.EXPERT, len(skills) + 2)


def tag(tree: Tree) -> str:
    """The BT.CPP tag the tree's root is exported as."""
    return ET.fromstring(to_xml(tree, REGISTRY)).find("BehaviorTree")[0].tag


def test_memory_sequence_does_not_re_tick_finished_children():
    tree = expert(Kind.SEQUENCE, FREE, REACH)
    assert tag(tree) == "Sequence"
    assert same_run(tree, {FREE: "RS", REACH: "RRS"}).ticks == [
        ("R", ((FREE, "R"),), ()),  # 1: the arm starts to move
        ("R", ((FREE, "S"), (REACH, "R")), ()),  # 2: freed; the reach starts in the same tick
        ("R", ((REACH, "R"),), ()),  # 3: the freed arm is not ticked again
        ("S", ((REACH, "S"),), ()),  # 4: done
    ]


def test_reactive_sequence_re_checks_and_halts_the_running_action():
    tree = expert(Kind.SEQUENCE, CLEAR, REACH)
    assert tag(tree) == "ReactiveSequence"
    assert same_run(tree, {CLEAR: "SSF", REACH: "RRRR"}).ticks == [
        ("R", ((CLEAR, "S"), (REACH, "R")), ()),  # 1: path clear, reach starts
        ("R", ((CLEAR, "S"), (REACH, "R")), ()),  # 2: the check runs again every tick
        ("F", ((CLEAR, "F"),), (REACH,)),  # 3: the path is blocked: the reach is halted at once
    ]


def test_memory_fallback_does_not_retry_a_failed_child():
    tree = expert(Kind.FALLBACK, REACH, FREE)
    assert tag(tree) == "Fallback"
    assert same_run(tree, {REACH: "RF", FREE: "RRS"}).ticks == [
        ("R", ((REACH, "R"),), ()),  # 1
        ("R", ((REACH, "F"), (FREE, "R")), ()),  # 2: the reach failed, the next child starts
        ("R", ((FREE, "R"),), ()),  # 3: the failed reach is not tried again
        ("S", ((FREE, "S"),), ()),  # 4
    ]


def test_reactive_fallback_stops_the_work_once_the_goal_is_true():
    tree = expert(Kind.FALLBACK, PLACED, PLACE)
    assert tag(tree) == "ReactiveFallback"
    assert same_run(tree, {PLACED: "FFS", PLACE: "RRRR"}).ticks == [
        ("R", ((PLACED, "F"), (PLACE, "R")), ()),  # 1: not placed yet: place it
        ("R", ((PLACED, "F"), (PLACE, "R")), ()),  # 2: the goal is checked every tick
        ("S", ((PLACED, "S"),), (PLACE,)),  # 3: placed after all: the placing is halted
    ]


def test_inverter_passes_running_through_and_swaps_the_rest():
    tree = Tree("inverted", Node("n1", Kind.INVERTER, children=(Node("n2", Kind.ACTION, skill=REACH),)), Mode.EXPERT, 3)
    assert tag(tree) == "Inverter"
    assert same_run(tree, {REACH: "RRF"}).ticks == [
        ("R", ((REACH, "R"),), ()),  # 1
        ("R", ((REACH, "R"),), ()),  # 2
        ("S", ((REACH, "F"),), ()),  # 3: a failure inverted
    ]


def test_parallel_all_waits_for_every_child_and_does_not_re_tick_finished_ones():
    tree = expert(Kind.PARALLEL, FREE, REACH, policy="all")
    assert tag(tree) == "Parallel"
    assert same_run(tree, {FREE: "RRS", REACH: "S"}).ticks == [
        ("R", ((FREE, "R"), (REACH, "S")), ()),  # 1: the reach is done, the arm still moving
        ("R", ((FREE, "R"),), ()),  # 2: the finished reach waits
        ("S", ((FREE, "S"),), ()),  # 3: all done
    ]
    assert same_run(tree, {FREE: "RRRR", REACH: "RF"}).ticks == [
        ("R", ((FREE, "R"), (REACH, "R")), ()),  # 1
        ("F", ((FREE, "R"), (REACH, "F")), (FREE,)),  # 2: one failure fails it; the other is halted
    ]


def test_parallel_one_succeeds_with_the_first_success():
    tree = expert(Kind.PARALLEL, FREE, REACH, policy="one")
    assert same_run(tree, {FREE: "RRRR", REACH: "RS"}).ticks == [
        ("R", ((FREE, "R"), (REACH, "R")), ()),  # 1
        ("S", ((FREE, "R"), (REACH, "S")), (FREE,)),  # 2: the reach succeeded; the arm is halted
    ]


def test_where_bt_cpp_parallel_decides_earlier_than_py_trees():
    # The one known difference (btuf/btcpp_names.py): BT.CPP stops at the child that decides.
    tree = expert(Kind.PARALLEL, FREE, REACH, policy="one")
    scripts = {FREE: "RS", REACH: "RRRR"}
    assert py_trees_trace(tree, scripts).ticks[1] == ("S", ((FREE, "S"), (REACH, "R")), (REACH,))
    assert bt_cpp_trace(to_xml(tree, REGISTRY), scripts).ticks[1] == ("S", ((FREE, "S"),), (REACH,))
    # ...which changes the outcome only when a success and a later failure land in the same tick:
    scripts = {FREE: "S", REACH: "F"}
    assert py_trees_trace(tree, scripts).ticks == [("F", ((FREE, "S"), (REACH, "F")), ())]
    assert bt_cpp_trace(to_xml(tree, REGISTRY), scripts).ticks == [("S", ((FREE, "S"),), ())]


# -- BT.CPP's parser catches what is wrong -------------------------------------------------


def broken_exports(phase1_xml: str) -> dict[str, str]:
    return {
        "an undeclared node": phase1_xml.replace("<GraspObjectWithGripper ", "<GraspTheObject "),
        "a control without children": re.sub(r"<GraspObjectWithGripper [^>]*/>", "<Sequence />", phase1_xml),
        "an attribute that is no port": phase1_xml.replace('<ReachObjectWithArm name=', '<ReachObjectWithArm speed="2" name='),
        "a missing main tree": phase1_xml.replace('main_tree_to_execute="pick_inspect_place"', 'main_tree_to_execute="other"'),
    }


@pytest.mark.parametrize("damage", ["an undeclared node", "a control without children", "an attribute that is no port",
                                    "a missing main tree"])
def test_bt_cpp_and_btuf_both_refuse_a_damaged_export(phase1, damage):
    xml = broken_exports(to_xml(phase1, REGISTRY))[damage]
    with pytest.raises(RuntimeError):
        bt_cpp_factory({}, Trace()).create_tree_from_text(xml)
    with pytest.raises(XMLTreeError):
        from_xml(xml, REGISTRY)


def test_bt_cpp_refuses_an_export_whose_skill_it_was_not_given(phase1):
    with pytest.raises(RuntimeError, match="GraspObjectWithGripper"):
        bt_cpp_factory({}, Trace(), skip="GraspObjectWithGripper").create_tree_from_text(to_xml(phase1, REGISTRY))


def test_bt_cpp_reads_the_models_file():
    factory = bt_cpp_factory({}, Trace())
    factory.register_behavior_tree_from_text(models_xml(REGISTRY))  # a file of models only: no tree, no error
    assert factory.registered_behavior_trees() == []
