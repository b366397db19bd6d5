"""Tree diffs: by stable id, in the words and step numbers people see."""

from __future__ import annotations

from hypothesis import given, strategies as st

from btuf import (
    AddAction, AddChain, AddCondition, BTUFError, Index, Kind, Move, Named, Remove, Step, apply, new_tree,
)
from btuf.diff import _layout, diff
from btuf.expert import Unwrap, Wrap
from skills import load_registry

from .test_properties import edits, run_edits

REGISTRY = load_registry(plugins=False)


def lines(before, after):
    return diff(before, after, REGISTRY).describe()


# -- the lines people read ------------------------------------------------------------


def test_a_tree_against_itself_is_empty(phase2):
    assert not diff(phase2, phase2)
    assert diff(phase2, phase2).describe() == []


def test_an_added_chain_is_one_line(phase1, phase2):
    assert lines(phase1, phase2) == ["added step 2: remove obstacle (check: obstacle removed)"]
    d = diff(phase1, phase2, REGISTRY)
    assert len(d.added) == 3  # the chain, its check and its action
    assert d.moved == ()  # later steps were renumbered, not moved


def test_removed_step_names_where_it_was(phase2):
    after = apply(phase2, Remove(Step(6)), REGISTRY).tree
    assert lines(phase2, after) == ["removed step 6: inspect object"]


def test_moved_step_reads_from_and_to(phase2):
    after = apply(phase2, Move(Step(4), Index(3)), REGISTRY).tree
    assert lines(phase2, after) == ["moved step 4 to 3: grasp object"]
    after = apply(phase2, Move(Step(7), Index(1)), REGISTRY).tree
    assert lines(phase2, after) == ["moved step 7 to 1: place object"]


def test_wrappers_that_come_and_go_are_not_moves(phase2):
    grown = apply(phase2, AddAction("LiftObjectFromTableWithArm", Index(2, within=Step(2))), REGISTRY).tree
    assert lines(phase2, grown) == ["added step 2.2: lift object"]
    assert diff(phase2, grown).moved == ()  # remove obstacle went into the new body sequence: not a move
    shrunk = apply(grown, Remove(Step(2, 1)), REGISTRY).tree
    assert lines(grown, shrunk) == ["removed step 2.1: remove obstacle"]
    assert diff(grown, shrunk).moved == ()


def test_second_goal_condition(phase2):
    after = apply(phase2, AddCondition("ObjectInspectedWhileLiftedFromTable"), REGISTRY).tree
    assert lines(phase2, after) == ["added goal 2: object inspected"]


def test_rename_is_said_once(phase2):
    assert lines(phase2, phase2.renamed("tidy up")) == ["renamed the task from 'pick inspect place' to 'tidy up'"]


def test_made_robust_replaces_the_step(phase2):
    after = apply(phase2, AddChain("ObjectReachedWithArm", ("ReachObjectWithArm",), replace=Named("ReachObjectWithArm")),
                  REGISTRY).tree
    assert lines(phase2, after) == ["removed step 3: reach object", "added step 3: reach object (check: object reached)"]


def test_expert_wrap_and_unwrap(phase2):
    wrapped = apply(phase2, Wrap(Step(3), Kind.SEQUENCE, "group"), REGISTRY).tree
    d = diff(phase2, wrapped, REGISTRY)
    assert d.mode == ("guided", "expert")
    assert [c.name for c in d.added] == ["sequence 'group'"]
    assert [phase2.node(c.id).skill for c in d.moved] == ["ReachObjectWithArm"]  # it went into the group
    back = apply(wrapped, Unwrap(Step(3)), REGISTRY).tree
    d = diff(wrapped, back, REGISTRY)
    assert [c.name for c in d.removed] == ["sequence 'group'"] and len(d.moved) == 1


def test_without_a_registry_names_are_skill_ids(phase1, phase2):
    assert diff(phase1, phase2).describe() == ["added step 2: RemoveObstacleWithGripper (check: ObstacleRemoved)"]


def test_to_json_is_plain_data(phase1, phase2):
    import json

    data = json.loads(json.dumps(diff(phase1, phase2, REGISTRY).to_json()))
    assert data["lines"] == ["added step 2: remove obstacle (check: obstacle removed)"]
    assert {c["kind"] for c in data["added"]} == {"fallback", "condition", "action"}


# -- properties ------------------------------------------------------------------------


def _order_kept(before, after, moved: set[str]) -> bool:
    """Every node not reported moved keeps its parent and its order among the others."""
    old, new = _layout(before), _layout(after)
    for up, kids in new.order.items():
        stayed = [k for k in kids if k in old.nodes and k not in moved]
        if any(old.parent[k] != up for k in stayed):
            return False
        if [k for k in old.order.get(up, []) if k in set(stayed)] != stayed:
            return False
    return True


@given(st.lists(edits, max_size=20))
def test_diff_of_a_tree_with_itself_is_empty(sequence):
    tree = run_edits(sequence).current
    assert not diff(tree, tree, REGISTRY)


@given(st.lists(edits, max_size=12), edits)
def test_one_edit_reports_exactly_the_changed_ids(sequence, edit):
    before = run_edits(sequence).current
    try:
        after = apply(before, edit, REGISTRY).tree
    except BTUFError:
        return
    d = diff(before, after, REGISTRY)
    old, new = {n.id for n in before.nodes()}, {n.id for n in after.nodes()}
    assert d.ids()["added"] == new - old
    assert d.ids()["removed"] == old - new
    assert _order_kept(before, after, d.ids()["moved"])
    if not isinstance(edit, Move):
        assert d.moved == ()  # adding or removing never moves anything else
    else:
        assert len(d.moved) <= 1  # one step moved: at most one reported (its neighbour, if they swapped)
        assert d.added == () or all(c.structural for c in d.added)


@given(st.lists(edits, max_size=12), st.lists(edits, max_size=12))
def test_many_edits_report_exactly_the_changed_ids(first, then):
    before = run_edits(first).current
    history = run_edits([])
    history.commit(before)
    for edit in then:
        try:
            history.apply([edit], REGISTRY)
        except BTUFError:
            pass
    after = history.current
    d = diff(before, after, REGISTRY)
    old, new = {n.id for n in before.nodes()}, {n.id for n in after.nodes()}
    assert d.ids()["added"] == new - old and d.ids()["removed"] == old - new
    assert _order_kept(before, after, d.ids()["moved"])
    assert bool(d) == ((before.root, before.mode) != (after.root, after.mode))


def test_the_new_tree_grows_step_by_step():
    tree = new_tree("t")
    for n, skill in enumerate(("FreeArmFromUnderneathTable", "ReachObjectWithArm"), start=1):
        after = apply(tree, AddAction(skill), REGISTRY).tree
        assert lines(tree, after) == [f"added step {n}: {REGISTRY.name(skill)}"]
        tree = after
