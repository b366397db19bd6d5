"""Undo and redo any number of steps; a phrase undoes as one step."""

from __future__ import annotations

import pytest

from btuf import AddAction, AddCondition, History, HistoryError, Remove, Step, new_tree

from .helpers import step_skills


def test_undo_redo_many_steps(registry):
    history = History(new_tree())
    trees = [history.current]
    for skill in ("FreeArmFromUnderneathTable", "ReachObjectWithArm", "GraspObjectWithGripper"):
        history.apply([AddAction(skill)], registry)
        trees.append(history.current)
    assert history.undo(2) == "Added 'grasp object' as step 3.; Added 'reach object' as step 2."
    assert history.current == trees[1]
    history.redo()
    assert history.current == trees[2]
    history.undo(2)
    assert history.current == trees[0]
    with pytest.raises(HistoryError, match="There is nothing to undo"):
        history.undo()
    history.redo(3)
    assert history.current == trees[3]
    with pytest.raises(HistoryError, match="There is nothing to redo"):
        history.redo()


def test_compound_phrase_is_one_undo_step(registry):
    history = History(new_tree())
    history.apply([AddAction("FreeArmFromUnderneathTable"), AddAction("ReachObjectWithArm")], registry, "add free arm and reach object")
    assert history.undo_depth == 1
    assert history.undo() == "add free arm and reach object"
    assert step_skills(history.current) == []


def test_a_new_edit_drops_the_redo_branch(registry):
    history = History(new_tree())
    history.apply([AddAction("FreeArmFromUnderneathTable")], registry)
    history.undo()
    history.apply([AddCondition("ObjectPlacedOnTable")], registry)
    assert history.redo_depth == 0


def test_failed_edit_leaves_history_alone(registry):
    history = History(new_tree())
    with pytest.raises(Exception):
        history.apply([AddAction("FreeArmFromUnderneathTable"), Remove(Step(5))], registry)
    assert history.undo_depth == 0 and history.current == new_tree()


def test_undo_too_far_says_how_far(registry):
    history = History(new_tree())
    history.apply([AddAction("FreeArmFromUnderneathTable")], registry)
    with pytest.raises(HistoryError, match="at most 1 steps"):
        history.undo(3)


def test_a_commit_journals_its_details_and_a_run_is_journaled(tmp_path, registry):
    from btuf import Journal, RunReport

    journal = Journal.open(tmp_path / "journal.jsonl")
    history = History(new_tree(), journal)
    history.apply([AddAction("FreeArmFromUnderneathTable")], registry)
    tree = history.current
    history.commit(tree, "add reach object", {"phrase": "add reech objct", "via": "typed", "heard": None,
                                              "op": "undo", "tree": {}})  # the record's own keys cannot be replaced
    history.record_run(RunReport("failure", failed_node="step 1", reason="It failed.", fresh_outcome=None))
    records = Journal.open(tmp_path / "journal.jsonl", read_only=True).records
    assert records[-2]["op"] == "commit" and records[-2]["phrase"] == "add reech objct" and "heard" not in records[-2]
    assert records[-2]["label"] == "add reach object" and records[-2]["tree"]["name"] == tree.name
    assert records[-1] == {"op": "run", "outcome": "failure", "failed_node": "step 1", "reason": "It failed."}
    assert History.recover(Journal.open(tmp_path / "journal.jsonl", read_only=True), new_tree()).current == tree
