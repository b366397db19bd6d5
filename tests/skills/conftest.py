"""Helpers for driving skills in the simulated world."""

from __future__ import annotations

import pytest
from py_trees.common import Status

from skills.world import SimWorld


def run_skill(registry, world: SimWorld, skill_id: str, max_ticks: int = 900) -> tuple[Status, str]:
    """Tick one skill's behaviour alone until it finishes, stepping the world in between."""
    behaviour = registry.create(skill_id, "alone")
    behaviour.setup(world=world)
    for _ in range(max_ticks):
        behaviour.tick_once()
        if behaviour.status is not Status.RUNNING:
            return behaviour.status, behaviour.feedback_message
        world.step()
    behaviour.stop(Status.INVALID)
    return Status.INVALID, "did not finish"


@pytest.fixture
def base():
    with SimWorld("base", seed=3) as world:
        yield world


@pytest.fixture
def obstacle():
    with SimWorld("obstacle", seed=3) as world:
        yield world
