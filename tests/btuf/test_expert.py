"""Expert edits: any control node anywhere, on the same model."""

from __future__ import annotations

import pytest

from btuf import AddAction, AddNode, EditError, Kind, Mode, MoveNode, NodeRef, RemoveNode, Step, Unwrap, Wrap, apply
from btuf.validate import check_tree

from .helpers import step_skills


def _id(tree, skill):
    return next(n.id for n in tree.nodes() if n.skill == skill)


def test_wrap_in_parallel_and_unwrap(phase1, registry):
    lift = _id(phase1, "LiftObjectFromTableWithArm")
    wrapped = apply(phase1, Wrap(NodeRef(lift), Kind.PARALLEL, policy="all"), registry).tree
    assert wrapped.mode is Mode.EXPERT
    parallel = next(n for n in wrapped.nodes() if n.kind is Kind.PARALLEL)
    assert parallel.children[0].id == lift and parallel.policy == "all"
    check_tree(wrapped, registry)
    back = apply(wrapped, Unwrap(NodeRef(parallel.id)), registry).tree
    assert back.root == phase1.root


def test_guided_edits_still_work_on_an_expert_tree(phase1, registry):
    tree = apply(phase1, Wrap(Step(1), Kind.INVERTER), registry).tree
    tree = apply(tree, AddAction("Idler"), registry).tree
    assert step_skills(tree)[-1] == "Idler"


def test_add_control_node_and_leaf_anywhere(phase1, registry):
    tree = apply(phase1, AddNode(Kind.FALLBACK, NodeRef(phase1.root.id), index=1, label="try first"), registry).tree
    fallback = tree.root.children[0]
    assert fallback.kind is Kind.FALLBACK and fallback.label == "try first"
    tree = apply(tree, AddNode(Kind.CONDITION, NodeRef(fallback.id), skill="ObjectPlacedOnTable"), registry).tree
    assert tree.root.children[0].children[0].skill == "ObjectPlacedOnTable"
    check_tree(tree, registry)


def test_move_any_node(phase1, registry):
    reset = phase1.root.children[-1]
    tree = apply(phase1, MoveNode(NodeRef(reset.id), NodeRef(phase1.root.children[0].id), index=1), registry).tree
    assert tree.root.children[0].children[0].id == reset.id


def test_refusals(phase1, registry):
    lift = _id(phase1, "LiftObjectFromTableWithArm")
    with pytest.raises(EditError, match="cannot hold other nodes"):
        apply(phase1, AddNode(Kind.SEQUENCE, NodeRef(lift)), registry)
    with pytest.raises(EditError, match="needs something to invert"):
        apply(phase1, AddNode(Kind.INVERTER, NodeRef(phase1.root.id)), registry)
    with pytest.raises(EditError, match="root cannot be removed"):
        apply(phase1, RemoveNode(NodeRef(phase1.root.id)), registry)
    with pytest.raises(EditError, match="cannot be moved into itself"):
        apply(phase1, MoveNode(NodeRef(phase1.root.children[0].id), NodeRef(lift)), registry)
    with pytest.raises(EditError, match="'all' or 'one'"):
        apply(phase1, Wrap(NodeRef(lift), Kind.PARALLEL, policy="most"), registry)
    with pytest.raises(EditError, match="'reach object' is an action, not a condition"):
        apply(phase1, AddNode(Kind.CONDITION, NodeRef(phase1.root.id), skill="ReachObjectWithArm"), registry)
    inverted = apply(phase1, Wrap(NodeRef(lift), Kind.INVERTER), registry).tree
    with pytest.raises(EditError, match="needs its child"):
        apply(inverted, RemoveNode(NodeRef(lift)), registry)
