"""The teaching history: built from a session journal, old or new."""

from __future__ import annotations

import json

import pytest

from btuf import AddAction, AddChain, Before, History, Index, Journal, Move, Named, Step, TreeFileError, new_tree
from btuf.files import tree_to_dict
from btuf.teaching_history import TeachingHistory, run_record

FAILED_REACH = {"outcome": "failure", "failed_skill": "ReachObjectWithArm", "failed_node": "step 2",
                "reason": "I could not reach the object: the obstacle is in the way.", "ticks": 40}


def obstacle_session(phase1, registry, journal, *, new_fields: bool):
    """Phase 2 as the issue tells it: a wrong fix, a fresh-start failure, then the right fix."""
    history = History.recover(journal, phase1)

    def say(edit, phrase, canonical):
        result = history.apply([edit], registry, phrase)
        if new_fields:  # what the dialogue must add to the commit record (History.commit cannot yet)
            journal.records[-1].update(phrase=phrase, canonical=canonical, via="spoken", heard=phrase + " uh")
        return result

    def run(report):
        if new_fields:
            journal.append(run_record(report))

    run(FAILED_REACH)
    say(AddAction("RemoveObstacleWithGripper", at=Index(1)), "remove the obstacle first", "add remove obstacle at position 1")
    run({"outcome": "success", "fresh_outcome": "failure", "fresh_failed_node": "step 1",
         "fresh_reason": "the arm is still under the table"})
    history.undo()
    say(AddChain("ObstacleRemoved", ("RemoveObstacleWithGripper",), at=Before(Named("ReachObjectWithArm"))),
        "check if obstacle removed otherwise remove obstacle", "check if obstacle removed, otherwise remove obstacle")
    run({"outcome": "success", "fresh_outcome": "success"})
    return history


def test_the_fix_is_listed_against_the_failure(phase1, registry, tmp_path):
    with Journal.open(tmp_path / "journal.jsonl") as journal:
        obstacle_session(phase1, registry, journal, new_fields=True)
        history = TeachingHistory.from_records(journal.records, registry)
    assert history.runs_recorded and history.phrases_recorded
    wrong, right = history.edits
    assert wrong.said == "remove the obstacle first" and wrong.heard == "remove the obstacle first uh"
    assert wrong.canonical == "add remove obstacle at position 1"
    assert wrong.diff.describe() == ["added step 1: remove obstacle"]
    assert wrong.followed.failed_node == "step 2" and "obstacle is in the way" in wrong.followed.reason
    assert wrong.undone and not wrong.fixed  # it only worked because the failed run had freed the arm
    assert wrong.next_run.describe() == "succeeded, but from the start step 1 fails: the arm is still under the table"
    assert right.diff.describe() == ["added step 2: remove obstacle (check: obstacle removed)"]
    assert right.followed.fresh_outcome == "failure"  # the wrong fix's run: it failed from the start
    assert right.next_run.succeeded and not right.undone and right.fixed
    assert history.last(5) == [right]
    text = "\n".join(history.describe())
    assert "1. 'remove the obstacle first' (heard: 'remove the obstacle first uh') (undone)" in text
    assert "after a run that failed at step 2: I could not reach the object" in text
    assert "next run: succeeded from the start" in text


def test_an_old_journal_gives_what_it_has(phase1, registry, tmp_path):
    with Journal.open(tmp_path / "journal.jsonl") as journal:
        obstacle_session(phase1, registry, journal, new_fields=False)
    history = TeachingHistory.from_records(Journal.open(tmp_path / "journal.jsonl").records, registry)
    assert not history.runs_recorded and not history.phrases_recorded
    wrong, right = history.edits
    assert wrong.said == "remove the obstacle first"  # the label was the phrase
    assert wrong.edit == "added step 1: remove obstacle"  # no canonical phrase: told from the diff
    assert wrong.followed is None and wrong.next_run is None and wrong.undone
    assert right.edit == "added step 2: remove obstacle (check: obstacle removed)"
    assert history.describe()[-1].startswith("(This session's journal does not record runs")


def test_new_and_loaded_trees_are_not_diffed(phase1, registry):
    start = new_tree("new task")
    records = [
        {"op": "start", "tree": tree_to_dict(start)},
        {"op": "run", **FAILED_REACH},
        {"op": "commit", "label": "loaded 'pick inspect place'", "tree": tree_to_dict(phase1)},
        {"op": "commit", "label": "move step 2 to 1", "tree": tree_to_dict(history_move(phase1, registry))},
        {"op": "commit", "label": "new tree 'other'", "tree": tree_to_dict(new_tree("other"))},
        {"op": "run", "outcome": "success"},
    ]
    history = TeachingHistory.from_records(records, registry)
    loaded, moved, fresh = history.changes
    assert (loaded.kind, loaded.diff, loaded.edit) == ("load", None, "loaded 'pick inspect place'")
    assert moved.followed is None  # the failed run was of another tree
    assert moved.edit == "moved step 2 to 1: reach object"
    assert moved.next_run is None  # the run was of the new tree, not of this change
    assert fresh.kind == "new" and fresh.next_run.outcome == "success"


def history_move(tree, registry):
    history = History(tree)
    history.apply([Move(Step(2), Index(1))], registry)
    return history.current


def test_summary_lines_for_a_bundle(phase1, registry, tmp_path):
    with Journal.open(tmp_path / "journal.jsonl") as journal:
        obstacle_session(phase1, registry, journal, new_fields=True)
        history = TeachingHistory.from_records(journal.records, registry)
    assert history.summary() == ["check if obstacle removed, otherwise remove obstacle (after a run that succeeded, "
                                 "but from the start step 1 fails: the arm is still under the table)"]


def test_to_json_is_plain_data(phase1, registry, tmp_path):
    with Journal.open(tmp_path / "journal.jsonl") as journal:
        obstacle_session(phase1, registry, journal, new_fields=True)
        data = json.loads(json.dumps(TeachingHistory.from_records(journal.records, registry).to_json()))
    first = data["changes"][0]
    assert first["followed"]["failed_node"] == "step 2" and first["undone"] is True
    assert data["changes"][1]["diff"]["lines"] == ["added step 2: remove obstacle (check: obstacle removed)"]


def test_run_record_keeps_only_what_the_history_needs():
    record = run_record({**FAILED_REACH, "statuses": {"n1": "failure"}, "fresh_outcome": None})
    assert record == {"op": "run", "outcome": "failure", "failed_skill": "ReachObjectWithArm",
                      "failed_node": "step 2", "reason": FAILED_REACH["reason"]}


def test_odd_records_are_tolerated_and_a_broken_tree_is_named(phase1):
    records = [{"op": "commit", "label": "before any start", "tree": {}}, {"op": "start", "tree": tree_to_dict(phase1)},
               {"op": "undo", "steps": "many"}, {"op": "mystery"}, {"op": "run"}]
    history = TeachingHistory.from_records(records)
    assert history.changes == [] and history.describe() == ["Nothing was changed in this session."]
    with pytest.raises(TreeFileError, match=r"record 2"):
        TeachingHistory.from_records([records[1], {"op": "commit", "label": "x", "tree": {"btuf_tree": 1}}])
