"""The robot side of BTUF: the skill library and its PyBullet arm.

`library` loads the manifest `library.yaml` (package data), binds each of
our skills to its implementation and refuses one without; then it lets
third-party packages add skills through the `btuf.skills` entry-point group:
each entry point names a callable that takes the `SkillRegistry` and
registers its own specs and factories — no edit of this package needed, and
no replacing a skill it already has. `world` is the simulated scene,
`motion` the arm's motions, `facts` the conditions read from the world,
`behaviours` the py_trees behaviours of the actions.
"""

from .library import ENTRY_POINT_GROUP, load_registry, manifest_path

__all__ = ["ENTRY_POINT_GROUP", "load_registry", "manifest_path"]
