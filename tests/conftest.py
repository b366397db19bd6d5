"""Shared fixtures: the real skill manifest, and trees built through edits."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, settings

from btuf import AddAction, AddChain, AddCondition, Before, Named, Tree, apply_all, new_tree
from skills import load_registry

settings.register_profile("default", max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("default")

PHASE1 = (
    "FreeArmFromUnderneathTable",
    "ReachObjectWithArm",
    "GraspObjectWithGripper",
    "LiftObjectFromTableWithArm",
    "InspectObjectWhileLiftedFromTable",
    "PlaceObjectOnTable",
)


@pytest.fixture(scope="session")
def registry():
    return load_registry(plugins=False)


def phase1_tree(registry) -> Tree:
    edits = [AddCondition("ObjectPlacedOnTable"), *(AddAction(s) for s in PHASE1)]
    return apply_all(new_tree("pick inspect place"), edits, registry).tree


def phase2_tree(registry) -> Tree:
    chain = AddChain("ObstacleRemoved", ("RemoveObstacleWithGripper",), at=Before(Named("ReachObjectWithArm")))
    return apply_all(phase1_tree(registry), [chain], registry).tree


@pytest.fixture
def phase1(registry) -> Tree:
    return phase1_tree(registry)


@pytest.fixture
def phase2(registry) -> Tree:
    return phase2_tree(registry)
