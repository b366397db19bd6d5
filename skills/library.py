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
    if plugins:
        for entry in metadata.entry_points(group=ENTRY_POINT_GROUP):
            try:
                register = entry.load()
                register(registry)
            except Exception as exc:  # a broken plugin must not take BTUF down
                raise BTUFError(f"The skill package '{entry.name}' could not be loaded: {exc}") from None
    return registry
