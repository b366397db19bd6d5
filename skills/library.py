"""Loading the skill library: our manifest, then third-party entry points."""

from __future__ import annotations

from importlib import metadata, resources
from pathlib import Path

import yaml

from btuf.errors import BTUFError
from btuf.registry import SkillRegistry

ENTRY_POINT_GROUP = "btuf.skills"


def manifest_path() -> Path:
    return Path(str(resources.files("skills").joinpath("library.yaml")))


def load_registry(*, plugins: bool = True) -> SkillRegistry:
    """Every skill BTUF knows: the built-in library plus installed plugins."""
    data = yaml.safe_load(manifest_path().read_text(encoding="utf-8"))
    registry = SkillRegistry.from_manifest(data["skills"])
    implement(registry)
    if plugins:
        for entry in metadata.entry_points(group=ENTRY_POINT_GROUP):
            try:
                register = entry.load()
                register(registry)
            except Exception as exc:  # a broken plugin must not take BTUF down
                raise BTUFError(f"The skill package '{entry.name}' could not be loaded: {exc}") from None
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
    """Give our manifest's skills their PyBullet behaviours.

    The factories import the simulator only when a behaviour is built, so
    commands that just read trees (check, show, parse) never load PyBullet.
    """
    hints = remedies(registry)

    def factory(skill_id: str):
        def create(node_id, spec, context):
            from .behaviours import ACTIONS, WorldCondition
            from .facts import PREDICATES

            if skill_id in ACTIONS:
                return ACTIONS[skill_id](spec.name, spec, hints)
            return WorldCondition(spec.name, spec, PREDICATES[skill_id])

        return create

    for spec in list(registry):
        registry.implement(spec.id, factory(spec.id))
