"""Typed intents to core edits: where the words of a position become node references."""

from __future__ import annotations

import pytest

from btuf import AddAction, AddChain, After, Before, Index, Last, Move, Named, NodeRef, Remove, Step, TreeStore
from dialogue.commands import Phrase, apply_edits, edit_for
from dialogue.errors import LanguageError
from dialogue.language import intents as said

from ..conftest import phase1_tree

REACH, GRASP, FREE = "ReachObjectWithArm", "GraspObjectWithGripper", "FreeArmFromUnderneathTable"


@pytest.fixture
def phrase(registry, tmp_path):
    return Phrase(TreeStore(tmp_path / "store"), registry)


def test_positions_and_targets_become_core_references(phrase):
    assert edit_for(said.AddAction(REACH, said.AtIndex(2)), phrase) == AddAction(REACH, at=Index(2))
    assert edit_for(said.AddAction(REACH, said.BeforeSkill(GRASP)), phrase) == AddAction(REACH, at=Before(Named(GRASP)))
    assert edit_for(said.Remove(said.StepNumber((2, 1))), phrase) == Remove(Step(2, 1))
    assert edit_for(said.Move(said.LastStep(), said.AfterSkill(FREE)), phrase) == Move(Last(), After(Named(FREE)))
    assert edit_for(said.AddChain("ObjectReachedWithArm", (REACH,), said.AtIndex(1), said.SkillName(REACH)), phrase) == \
        AddChain("ObjectReachedWithArm", (REACH,), replace=Named(REACH))  # a replacement is where the step was


def test_while_teaching_an_addition_with_no_place_goes_before_the_failed_step(registry, tmp_path):
    phrase = Phrase(TreeStore(tmp_path / "store"), registry, teach_before="n7")
    assert edit_for(said.AddAction(REACH), phrase) == AddAction(REACH, at=Before(NodeRef("n7")))
    assert edit_for(said.AddAction(REACH, said.AtIndex(1)), phrase) == AddAction(REACH, at=Index(1))
    assert edit_for(said.Move(said.StepNumber((1,))), phrase) == Move(Step(1), None)  # a move says where it goes


def test_the_second_of_two_actions_goes_after_the_first_just_added(registry, phrase):
    tree = phase1_tree(registry)
    intents = [said.AddAction(REACH, said.AfterSkill(FREE)), said.AddAction(GRASP, said.AfterSkill(REACH))]
    result = apply_edits(tree, intents, phrase)
    assert result.messages == ("Added 'reach object' as step 2.", "Added 'grasp object' as step 3.")


def test_an_intent_that_is_not_an_edit_is_refused_in_words(phrase):
    with pytest.raises(LanguageError, match="as an edit"):
        edit_for(said.Undo(), phrase)


def test_a_goal_the_task_already_has_changes_nothing_and_says_so(registry, phrase):
    from btuf import EditError

    tree = phase1_tree(registry)  # done when the object is placed
    with pytest.raises(EditError, match=r"^Nothing changed: the task's goal is already 'object placed'\.$"):
        apply_edits(tree, [said.AddCondition("ObjectPlacedOnTable")], phrase)
    result = apply_edits(tree, [said.AddCondition("ObjectPlacedOnTable"), said.AddAction(REACH)], phrase)
    assert result.messages[0] == "The task's goal is already 'object placed', so that is left as it was."
    assert not any("already done" in m for m in result.messages)
    assert [n.skill for n in result.tree.nodes() if n.skill == "ObjectPlacedOnTable"] == ["ObjectPlacedOnTable"]
