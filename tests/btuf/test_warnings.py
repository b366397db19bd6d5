"""Warnings for trees that pass every rule but would "succeed" doing nothing."""

from __future__ import annotations

from btuf import AddAlternative, AddCondition, apply, new_tree
from btuf.validate import tree_warnings


def test_a_tree_with_no_steps_is_warned_about(registry):
    # Issue 15: a tree with 0 steps passed `check` and "succeeded" doing nothing, with no warning.
    assert tree_warnings(new_tree(), registry) == ["The tree has no steps, so running it does nothing."]


def test_a_taught_tree_has_no_warnings(phase1, registry):
    assert tree_warnings(phase1, registry, holds_at_start=lambda condition: False) == []


def test_a_goal_that_holds_at_the_start_is_warned_about(phase1, registry):
    # Issue 15: a tree whose goal already holds passed `check`; the caller says what holds at the start.
    asked = []

    def holds(condition: str) -> bool:
        asked.append(condition)
        return condition == "ObjectPlacedOnTable"

    assert tree_warnings(phase1, registry, holds) == [
        "The tree's goal ('object placed') already holds at the start, so its steps are skipped "
        "and a run succeeds without doing anything."
    ]
    assert asked == ["ObjectPlacedOnTable"]


def test_all_goal_conditions_must_hold_for_the_warning(phase1, registry):
    two = apply(phase1, AddCondition("ObjectInspectedWhileLiftedFromTable"), registry).tree
    assert tree_warnings(two, registry, lambda c: c == "ObjectPlacedOnTable") == []
    assert len(tree_warnings(two, registry, lambda c: True)) == 1


def test_an_empty_alternative_is_named(phase1, registry):
    with_alt = apply(phase1, AddAlternative("spare", new_tree("spare")), registry).tree
    assert tree_warnings(with_alt, registry) == ["Alternative 1 has no steps, so running it does nothing."]
