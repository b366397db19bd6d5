"""Every guided edit, its reply, and each way it can be refused."""

from __future__ import annotations

import pytest

from btuf import (
    AddAction,
    AddAlternative,
    AddChain,
    AddCondition,
    After,
    AmbiguousTarget,
    Alternative,
    Before,
    Condition,
    EditError,
    Index,
    Last,
    Move,
    Named,
    NodeRef,
    NoSuchTarget,
    Remove,
    Step,
    UnknownSkill,
    WrongSkillKind,
    apply,
    apply_all,
    new_tree,
)
from btuf.validate import check_tree

from ..conftest import PHASE1
from .helpers import goals, step_skills

FREE, REACH, GRASP, LIFT, INSPECT, PLACE = PHASE1


def test_new_tree_is_the_base_structure():
    tree = new_tree("demo")
    check_tree(tree)
    # R0, S0, F0, S1, I1, I0 (thesis Algorithm 4)
    assert tree.tbtn == 6
    assert [c.role.value for c in tree.root.children] == ["behaviour", "reset"]


def test_phase1_tree_is_no_larger_than_the_thesis(phase1, phase2):
    assert step_skills(phase1) == list(PHASE1)
    assert goals(phase1) == ["ObjectPlacedOnTable"]
    assert phase1.tbtn == 13  # thesis: 12-14
    assert phase2.tbtn == 16  # thesis: 17


class TestAddAction:
    def test_appends_and_reads_back(self, registry):
        result = apply(new_tree(), AddAction(REACH), registry)
        assert step_skills(result.tree) == [REACH]
        assert result.message == "Added 'reach object' as step 1."

    def test_at_index(self, phase1, registry):
        result = apply(phase1, AddAction("Idler", at=Index(1)), registry)
        assert step_skills(result.tree)[0] == "Idler"
        assert result.message == "Added 'reset' as step 1."

    def test_before_and_after_a_named_step(self, registry):
        tree = apply_all(new_tree(), [AddAction(REACH), AddAction(LIFT)], registry).tree
        tree = apply(tree, AddAction(GRASP, at=Before(Named(LIFT))), registry).tree
        tree = apply(tree, AddAction(FREE, at=Before(Step(1))), registry).tree
        tree = apply(tree, AddAction(PLACE, at=After(Named(LIFT))), registry).tree
        assert step_skills(tree) == [FREE, REACH, GRASP, LIFT, PLACE]

    def test_position_past_the_end_is_refused(self, phase1, registry):
        with pytest.raises(EditError, match="There is no position 9 in the tree: it has 6 steps, so positions 1 to 7"):
            apply(phase1, AddAction(GRASP, at=Index(9)), registry)

    def test_condition_is_not_an_action(self, registry):
        with pytest.raises(WrongSkillKind, match="'object placed' is something to check"):
            apply(new_tree(), AddAction("ObjectPlacedOnTable"), registry)

    def test_unknown_skill_suggests(self, registry):
        with pytest.raises(UnknownSkill) as caught:
            apply(new_tree(), AddAction("ReachObjctWithArm"), registry)
        assert caught.value.suggestions[0] == REACH
        assert "Did you mean ReachObjectWithArm?" in str(caught.value)

    def test_inside_a_chain(self, phase2, registry):
        result = apply(phase2, AddAction("Idler", at=After(Named("RemoveObstacleWithGripper"))), registry)
        assert step_skills(result.tree)[1] == ("ObstacleRemoved", ["RemoveObstacleWithGripper", "Idler"])
        assert result.message == "Added 'reset' as step 2.2."
        check_tree(result.tree, registry)


class TestAddCondition:
    def test_first_goal(self, registry):
        result = apply(new_tree(), AddCondition("ObjectPlacedOnTable"), registry)
        assert goals(result.tree) == ["ObjectPlacedOnTable"]
        assert result.message == "The task is now done when 'object placed'."

    def test_several_goals_all_required(self, phase1, registry):
        tree = apply(phase1, AddCondition("ObjectInspectedWhileLiftedFromTable"), registry).tree
        goal = tree.root.children[0].children[0]
        group = goal.children[0]
        assert group.kind.value == "sequence" and group.role.value == "goals"  # all of them, not any
        assert goals(tree) == ["ObjectPlacedOnTable", "ObjectInspectedWhileLiftedFromTable"]
        check_tree(tree, registry)

    def test_duplicate_goal_refused(self, phase1, registry):
        with pytest.raises(EditError, match="already done when 'object placed'"):
            apply(phase1, AddCondition("ObjectPlacedOnTable"), registry)

    def test_action_is_not_a_condition(self, registry):
        with pytest.raises(WrongSkillKind, match="something to do, not something to check"):
            apply(new_tree(), AddCondition(REACH), registry)


class TestAddChain:
    def test_before_named_step(self, phase2):
        assert step_skills(phase2)[1] == ("ObstacleRemoved", ["RemoveObstacleWithGripper"])

    def test_reply(self, phase1, registry):
        chain = AddChain("ObstacleRemoved", ("RemoveObstacleWithGripper",), at=Index(2))
        assert apply(phase1, chain, registry).message == (
            "Added step 2: check 'obstacle removed', otherwise 'remove obstacle'."
        )

    def test_replace_makes_a_step_robust(self, phase1, registry):
        edit = AddChain("ObjectReachedWithArm", (REACH,), replace=Named(REACH))
        result = apply(phase1, edit, registry)
        assert step_skills(result.tree)[1] == ("ObjectReachedWithArm", [REACH])
        assert result.message == "Made step 2 robust: check 'object reached', otherwise 'reach object'."

    def test_several_actions_get_a_sequence(self, phase1, registry):
        edit = AddChain("ObstacleRemoved", ("FreeArmFromUnderneathTable", "RemoveObstacleWithGripper"), at=Index(1))
        tree = apply(phase1, edit, registry).tree
        chain = tree.root.children[0].children[0].children[1].children[0]
        assert chain.children[1].role.value == "body"
        check_tree(tree, registry)

    def test_chains_nest_thesis_limitation_2(self, phase2, registry):
        edit = AddChain("ArmBlockedByTable", ("FreeArmFromUnderneathTable",), replace=Step(2, 1))
        tree = apply(phase2, edit, registry).tree
        assert step_skills(tree)[1] == ("ObstacleRemoved", [("ArmBlockedByTable", ["FreeArmFromUnderneathTable"])])
        check_tree(tree, registry)

    def test_needs_actions(self, phase1, registry):
        with pytest.raises(EditError, match="at least one thing to do"):
            apply(phase1, AddChain("ObstacleRemoved", ()), registry)

    def test_condition_must_be_a_condition(self, phase1, registry):
        with pytest.raises(WrongSkillKind):
            apply(phase1, AddChain(REACH, (REACH,)), registry)

    def test_only_steps_can_be_replaced(self, phase1, registry):
        with pytest.raises(EditError, match="Only a step can be made robust; goal condition 1 is not a step"):
            apply(phase1, AddChain("ObstacleRemoved", (REACH,), replace=Condition(1)), registry)


class TestRemove:
    def test_step_by_number(self, phase1, registry):
        result = apply(phase1, Remove(Step(2)), registry)
        assert step_skills(result.tree) == [FREE, GRASP, LIFT, INSPECT, PLACE]
        assert result.message == "Removed step 2, 'reach object'."

    def test_missing_step_says_how_many(self, phase1, registry):
        with pytest.raises(NoSuchTarget, match=r"^There is no step 7; the tree has 6 steps\.$"):
            apply(phase1, Remove(Step(7)), registry)

    def test_missing_step_on_an_empty_tree(self, registry):
        with pytest.raises(NoSuchTarget, match="the tree has no steps yet"):
            apply(new_tree(), Remove(Step(1)), registry)

    def test_whole_chain_by_its_condition(self, phase2, registry, phase1):
        result = apply(phase2, Remove(Named("ObstacleRemoved")), registry)
        assert result.tree.root == phase1.root  # the same nodes, ids included
        assert result.message == "Removed step 2, the check 'obstacle removed' and what it does."

    def test_inside_a_chain(self, phase2, registry):
        tree = apply(phase2, AddAction("Idler", at=After(Step(2, 1))), registry).tree
        result = apply(tree, Remove(Step(2, 2)), registry)
        assert step_skills(result.tree)[1] == ("ObstacleRemoved", ["RemoveObstacleWithGripper"])
        check_tree(result.tree, registry)

    def test_last_action_of_a_chain_is_refused(self, phase2, registry):
        with pytest.raises(EditError, match="Step 2.1 is the only thing step 2 does .* Remove step 2"):
            apply(phase2, Remove(Step(2, 1)), registry)

    def test_nested_path_into_an_action(self, phase1, registry):
        with pytest.raises(NoSuchTarget, match="There is no step 2.1: step 2 is a single action"):
            apply(phase1, Remove(Step(2, 1)), registry)

    def test_goal_condition(self, phase1, registry):
        result = apply(phase1, Remove(Condition(1)), registry)
        assert goals(result.tree) == []
        assert result.message == "Removed goal condition 1, 'object placed'."

    def test_missing_goal_condition(self, phase1, registry):
        with pytest.raises(NoSuchTarget, match="There is no goal condition 2; the task has 1 goal condition"):
            apply(phase1, Remove(Condition(2)), registry)

    def test_last(self, phase1, registry):
        assert step_skills(apply(phase1, Remove(Last()), registry).tree)[-1] == INSPECT

    def test_ambiguous_name_lists_the_candidates(self, phase1, registry):
        tree = apply(phase1, AddAction(REACH), registry).tree
        with pytest.raises(AmbiguousTarget) as caught:
            apply(tree, Remove(Named(REACH)), registry)
        assert caught.value.candidates == ("step 2", "step 7")
        assert str(caught.value) == "'reach object' is at step 2 and step 7. Which one do you mean?"

    def test_name_not_in_tree(self, phase1, registry):
        with pytest.raises(NoSuchTarget, match="There is no step with 'remove obstacle' in the tree"):
            apply(phase1, Remove(Named("RemoveObstacleWithGripper")), registry)

    def test_structure_node_by_id_is_refused(self, phase1, registry):
        with pytest.raises(NoSuchTarget, match="part of the structure BTUF builds"):
            apply(phase1, Remove(NodeRef(phase1.root.id)), registry)

    def test_step_by_id(self, phase1, registry):
        grasp = next(n for n in phase1.nodes() if n.skill == GRASP)
        assert step_skills(apply(phase1, Remove(NodeRef(grasp.id)), registry).tree) == [FREE, REACH, LIFT, INSPECT, PLACE]


class TestMove:
    def test_to_an_index(self, phase1, registry):
        result = apply(phase1, Move(Step(5), Index(4)), registry)
        assert step_skills(result.tree) == [FREE, REACH, GRASP, INSPECT, LIFT, PLACE]
        assert result.message == "Moved 'inspect object' from step 5 to step 4."

    def test_down_keeps_the_final_position(self, phase1, registry):
        assert step_skills(apply(phase1, Move(Step(1), Index(3)), registry).tree) == [REACH, GRASP, FREE, LIFT, INSPECT, PLACE]

    def test_before_a_later_step_uses_numbers_before_the_move(self, phase1, registry):
        # "move step 1 before step 3": step 3 is grasp, as the operator saw it.
        assert step_skills(apply(phase1, Move(Step(1), Before(Step(3))), registry).tree) == [REACH, FREE, GRASP, LIFT, INSPECT, PLACE]

    def test_into_a_chain(self, phase2, registry):
        tree = apply(phase2, Move(Named(FREE), After(Step(2, 1))), registry).tree
        assert step_skills(tree)[0] == ("ObstacleRemoved", ["RemoveObstacleWithGripper", FREE])
        check_tree(tree, registry)

    def test_into_itself_is_refused(self, phase2, registry):
        with pytest.raises(EditError, match="cannot be moved"):
            apply(phase2, Move(Step(2), After(Step(2, 1))), registry)

    def test_bad_position(self, phase1, registry):
        with pytest.raises(EditError, match="There is no position 9"):
            apply(phase1, Move(Step(1), Index(9)), registry)


class TestAlternatives:
    def test_added_between_behaviour_and_final_reset(self, phase1, phase2, registry):
        result = apply(phase1, AddAlternative("with obstacle", phase2), registry)
        roles = [c.role.value for c in result.tree.root.children]
        assert roles == ["behaviour", "alternative", "reset"]
        assert result.message == "Added 'with obstacle' as alternative 1."
        ids = [n.id for n in result.tree.nodes()]
        assert len(ids) == len(set(ids))  # re-identified, no collisions
        check_tree(result.tree, registry)

    def test_nodes_inside_alternatives_can_be_edited_thesis_limitation_3(self, phase1, phase2, registry):
        tree = apply(phase1, AddAlternative("with obstacle", phase2), registry).tree
        result = apply(tree, Remove(Step(2, behaviour=1)), registry)
        assert result.message == "Removed step 2 of alternative 1, the check 'obstacle removed' and what it does."
        assert step_skills(result.tree, 1) == list(PHASE1)
        assert step_skills(result.tree, 0) == list(PHASE1)

    def test_remove_alternative(self, phase1, phase2, registry):
        tree = apply(phase1, AddAlternative("with obstacle", phase2), registry).tree
        result = apply(tree, Remove(Alternative(1)), registry)
        assert result.tree.root == phase1.root
        assert result.message == "Removed alternative 1, 'with obstacle'."

    def test_missing_alternative(self, phase1, registry):
        with pytest.raises(NoSuchTarget, match="The tree has no alternatives"):
            apply(phase1, Remove(Alternative(1)), registry)


def test_compound_phrase_applies_all_or_nothing(phase1, registry):
    with pytest.raises(NoSuchTarget):
        apply_all(phase1, [AddAction(GRASP), Remove(Step(40))], registry)
    result = apply_all(new_tree(), [AddAction(FREE), AddAction(REACH), AddAction(GRASP)], registry)
    assert result.messages == ("Added 'free arm' as step 1.", "Added 'reach object' as step 2.", "Added 'grasp object' as step 3.")


def test_edits_never_change_their_input(phase1, registry):
    before = phase1
    snapshot = repr(phase1)
    apply(phase1, Remove(Step(1)), registry)
    assert repr(before) == snapshot


def test_ids_are_stable_across_edits(phase1, registry):
    reach = next(n for n in phase1.nodes() if n.skill == REACH)
    tree = apply(phase1, AddAction("Idler", at=Index(1)), registry).tree
    tree = apply(tree, Move(Named(REACH), Index(6)), registry).tree
    assert next(n for n in tree.nodes() if n.skill == REACH).id == reach.id


@pytest.mark.parametrize("n", [1.5, 4.5, True, "2"])
def test_positions_are_whole_numbers(registry, n):
    # Issue 15: `position 4.5` inserted at step 4; in the core a float position crashed (TypeError).
    tree = apply(new_tree(), AddAction("FreeArmFromUnderneathTable"), registry).tree
    for edit in (AddAction("ReachObjectWithArm", Index(n)), Move(Step(1), Index(n))):
        with pytest.raises(EditError, match="Positions are whole numbers"):
            apply(tree, edit, registry)
