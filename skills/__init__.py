"""The robot side of BTUF: the skill library and (issue 3) its PyBullet arm.

`load_registry()` reads the manifest `skills/library.yaml` and then lets
third-party packages add skills through the `btuf.skills` entry-point group:
each entry point names a callable that takes the `SkillRegistry` and
registers its own specs and factories — no edit of this package needed.
"""

from .library import ENTRY_POINT_GROUP, load_registry, manifest_path

__all__ = ["ENTRY_POINT_GROUP", "load_registry", "manifest_path"]
