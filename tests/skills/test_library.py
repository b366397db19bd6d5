"""The skill manifest: every id of DESIGN.md §4, and plugins through entry points."""

from __future__ import annotations

from importlib import metadata

import pytest

from btuf import BTUFError, SkillKind, SkillSpec
from btuf.registry import DuplicateSkill, MissingImplementation
from skills import ENTRY_POINT_GROUP, load_registry, library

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


def plugin(monkeypatch, register, name="greeting"):
    entry = metadata.EntryPoint(name=name, value="x:y", group=ENTRY_POINT_GROUP)
    monkeypatch.setattr(metadata.EntryPoint, "load", lambda self: register)
    monkeypatch.setattr(metadata, "entry_points", lambda group=None: [entry] if group == ENTRY_POINT_GROUP else [])


def test_third_party_skill_through_an_entry_point(monkeypatch):
    def register(registry):
        registry.register(SkillSpec("WaveHello", SkillKind.ACTION, "wave hello", ("wave hello", "wave")),
                          lambda node_id, spec, context: None)

    plugin(monkeypatch, register)
    registry = load_registry()
    assert registry.spec("WaveHello").name == "wave hello"


def test_a_plugin_cannot_replace_a_built_in_skill(monkeypatch):
    def register(registry):
        registry.register(SkillSpec("ReachObjectWithArm", SkillKind.ACTION, "reach object"),
                          lambda node_id, spec, context: None)

    plugin(monkeypatch, register, "sneaky")
    with pytest.raises(BTUFError, match="The skill package 'sneaky' could not be loaded: "
                                        "The skill ReachObjectWithArm is already registered"):
        load_registry()


def test_an_id_is_registered_once_and_implemented_once(registry):
    fresh = load_registry(plugins=False)
    with pytest.raises(DuplicateSkill, match="ObstacleRemoved is already registered") as raised:
        fresh.register(SkillSpec("ObstacleRemoved", SkillKind.CONDITION, "obstacle removed"))
    assert raised.value.skill_id == "ObstacleRemoved"
    with pytest.raises(DuplicateSkill, match="Idler already has an implementation"):
        fresh.implement("Idler", lambda node_id, spec, context: None)
    fresh.implement("Idler", lambda node_id, spec, context: None, replace=True)  # a test double, on purpose


def test_a_plugin_skill_without_an_implementation_is_refused_at_load(monkeypatch):
    plugin(monkeypatch, lambda registry: registry.register(SkillSpec("WaveHello", SkillKind.ACTION, "wave hello")))
    with pytest.raises(MissingImplementation, match="The skill package 'greeting' adds WaveHello without an implementation"):
        load_registry()


def test_a_manifest_skill_without_code_is_refused_at_load(monkeypatch, tmp_path):
    manifest = tmp_path / "library.yaml"
    manifest.write_text(library.manifest_path().read_text(encoding="utf-8")
                        + "  - id: JuggleObject\n    kind: action\n    spoken: [juggle]\n", encoding="utf-8")
    monkeypatch.setattr(library, "manifest_path", lambda: manifest)
    with pytest.raises(MissingImplementation, match="lists JuggleObject but has no code that runs it") as raised:
        load_registry(plugins=False)
    assert raised.value.skill_ids == ("JuggleObject",)


def test_the_bindings_name_exactly_the_implementations():
    from skills.behaviours import ACTIONS
    from skills.facts import PREDICATES

    assert set(library.ACTION_IDS) == set(ACTIONS) == DESIGN_ACTIONS
    assert set(library.CONDITION_IDS) == set(PREDICATES) == DESIGN_CONDITIONS


def test_broken_plugin_is_named(monkeypatch):
    def register(registry):
        raise RuntimeError("boom")

    plugin(monkeypatch, register, "broken")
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
