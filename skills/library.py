"""Loading the skill library: our manifest, its implementations bound explicitly, then third-party entry points.

`ACTION_IDS` and `CONDITION_IDS` say which manifest skills our code
implements (the classes of `behaviours.ACTIONS`, the predicates of
`facts.PREDICATES`; a test keeps the three in step). They are plain names so
that loading the library never imports PyBullet: the simulator is loaded only
when a behaviour is built. A manifest skill with no implementation, or a
plugin skill added without one, is refused at load, naming the skill.
"""

from __future__ import annotations

from importlib import metadata, resources
from pathlib import Path

import yaml

from btuf.errors import BTUFError
from btuf.registry import MissingImplementation, SkillRegistry

ENTRY_POINT_GROUP = "btuf.skills"

ACTION_IDS = (  # each a class of the same name in skills/behaviours.py
    "FreeArmFromUnderneathTable", "ReachObjectWithArm", "GraspObjectWithGripper", "LiftObjectFromTableWithArm",
    "InspectObjectWhileLiftedFromTable", "PlaceObjectOnTable", "PlaceObjectFurtherAwayOnTable",
    "RemoveObstacleWithGripper", "Idler",
)
CONDITION_IDS = (  # each a predicate in skills/facts.py PREDICATES
    "ObstacleRemoved", "ObjectReachedWithArm", "ObjectGraspedWithGripper", "ObjectInspectedWhileLiftedFromTable",
    "ObjectPlacedOnTable", "ArmBlockedByTable",
)


def manifest_path() -> Path:
    return Path(str(resources.files("skills").joinpath("library.yaml")))


def load_registry(*, plugins: bool = True) -> SkillRegistry:
    """Every skill BTUF knows: the built-in library plus installed plugins."""
    data = yaml.safe_load(manifest_path().read_text(encoding="utf-8"))
    registry = SkillRegistry.from_manifest(data["skills"])
    registry.add_things(data.get("things") or {})
    implement(registry)
    missing = registry.unimplemented()
    if missing:
        raise MissingImplementation(f"The skill library lists {', '.join(missing)} but has no code that runs "
                                    f"{'it' if len(missing) == 1 else 'them'}.", missing)
    if plugins:
        for entry in metadata.entry_points(group=ENTRY_POINT_GROUP):
            try:
                register = entry.load()
                register(registry)
            except Exception as exc:  # a broken plugin must not take BTUF down
                raise BTUFError(f"The skill package '{entry.name}' could not be loaded: {exc}") from None
            missing = registry.unimplemented()
            if missing:
                raise MissingImplementation(f"The skill package '{entry.name}' adds {', '.join(missing)} "
                                            "without an implementation to run.", missing)
    return registry


def remedies(registry: SkillRegistry) -> dict[str, str]:
    """For each fact an action can make true, what to tell the operator: "free the arm first"."""
    found: dict[str, str] = {}
    for spec in registry.actions():
        said = spec.spoken[1] if len(spec.spoken) > 1 else spec.name
        for statement in spec.achieves:
            found.setdefault(statement, f"{said} first")
    return found


def implement(registry: SkillRegistry) -> None:
    """Bind our skills to their PyBullet behaviours, each by its id.

    The factories import the simulator only when a behaviour is built, so
    commands that just read trees (check, show, parse) never load PyBullet.
    """
    hints = remedies(registry)

    def action(skill_id: str):
        def create(node_id, spec, context):
            from .behaviours import ACTIONS

            return ACTIONS[skill_id](spec.name, spec, hints)

        return create

    def condition(skill_id: str):
        def create(node_id, spec, context):
            from .behaviours import WorldCondition
            from .facts import PREDICATES

            return WorldCondition(spec.name, spec, PREDICATES[skill_id])

        return create

    for skill_id in ACTION_IDS:
        registry.implement(skill_id, action(skill_id))
    for skill_id in CONDITION_IDS:
        registry.implement(skill_id, condition(skill_id))
