"""The skill manifest: every id of DESIGN.md §4, and plugins through entry points."""

from __future__ import annotations

from importlib import metadata

import pytest

from btuf import BTUFError, SkillKind, SkillSpec
from skills import ENTRY_POINT_GROUP, load_registry

DESIGN_ACTIONS = {
    "FreeArmFromUnderneathTable", "ReachObjectWithArm", "GraspObjectWithGripper", "LiftObjectFromTableWithArm",
    "InspectObjectWhileLiftedFromTable", "PlaceObjectOnTable", "PlaceObjectFurtherAwayOnTable",
    "RemoveObstacleWithGripper", "Idler",
}
DESIGN_CONDITIONS = {
    "ObstacleRemoved", "ObjectReachedWithArm", "ObjectGraspedWithGripper", "ObjectInspectedWhileLiftedFromTable",
    "ObjectPlacedOnTable", "ArmBlockedByTable",
}


def test_manifest_has_every_skill_of_the_design(registry):
    assert {s.id for s in registry.actions()} == DESIGN_ACTIONS
    assert {s.id for s in registry.conditions()} == DESIGN_CONDITIONS


def test_spoken_names_and_references(registry):
    assert registry.spec("ReachObjectWithArm").spoken[:2] == ("reach object", "reach the object")
    assert registry.name("PlaceObjectOnTable") == "place object"
    for spec in registry:
        for fact in spec.needs + spec.achieves:
            assert fact.removeprefix("not ") in DESIGN_CONDITIONS, (spec.id, fact)


def test_third_party_skill_through_an_entry_point(monkeypatch):
    def register(registry):
        registry.register(SkillSpec("WaveHello", SkillKind.ACTION, "wave hello", ("wave hello", "wave")))

    entry = metadata.EntryPoint(name="greeting", value="x:y", group=ENTRY_POINT_GROUP)
    monkeypatch.setattr(metadata.EntryPoint, "load", lambda self: register)
    monkeypatch.setattr(metadata, "entry_points", lambda group=None: [entry] if group == ENTRY_POINT_GROUP else [])
    registry = load_registry()
    assert registry.spec("WaveHello").name == "wave hello"


def test_broken_plugin_is_named(monkeypatch):
    def register(registry):
        raise RuntimeError("boom")

    entry = metadata.EntryPoint(name="broken", value="x:y", group=ENTRY_POINT_GROUP)
    monkeypatch.setattr(metadata.EntryPoint, "load", lambda self: register)
    monkeypatch.setattr(metadata, "entry_points", lambda group=None: [entry])
    with pytest.raises(BTUFError, match="The skill package 'broken' could not be loaded: boom"):
        load_registry()
