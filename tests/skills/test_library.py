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


def test_a_tiny_skill_from_the_test_suite_runs_on_the_arm():
    """A third party adds a skill with its own behaviour, and a tree runs it — nothing of ours edited."""
    import py_trees
    from py_trees.common import Status

    from btuf import AddAction, Runner, apply_all, new_tree
    from skills.world import SimWorld

    class OpenAndCloseFingers(py_trees.behaviour.Behaviour):
        def setup(self, **kwargs):
            self.world = kwargs["world"]

        def initialise(self):
            self.ticks = 0

        def update(self):
            self.ticks += 1
            self.world.move_fingers(0.0 if self.ticks < 10 else 0.04)
            return Status.SUCCESS if self.ticks >= 20 else Status.RUNNING

    registry = load_registry(plugins=False)
    registry.register(SkillSpec("WaveHello", SkillKind.ACTION, "wave hello", ("wave hello",)),
                      lambda node_id, spec, context: OpenAndCloseFingers(spec.name))
    tree = apply_all(new_tree("greet"), [AddAction("WaveHello")], registry).tree
    with SimWorld("base") as world:
        report = Runner(tree, registry, context=world, world=world).run()
    assert report.outcome == "success" and report.executed == ["WaveHello", "Idler"]
    assert report.ticks >= 20
