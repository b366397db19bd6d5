"""Named trees on disk: save under a name, load by a name said loosely."""

from __future__ import annotations

import os
import re
from pathlib import Path

from rapidfuzz import fuzz, process

from .errors import StoreError, TreeFileError
from .files import load, save
from .model import Tree
from .registry import SkillRegistry

__all__ = ["TreeStore", "default_store_dir", "slug"]

MATCH_SCORE = 85  # at or above: load it; between SUGGEST and MATCH: ask
SUGGEST_SCORE = 60


def default_store_dir() -> Path:
    """The user's data folder: $XDG_DATA_HOME/btuf/trees (~/.local/share/btuf/trees)."""
    base = os.environ.get("XDG_DATA_HOME") or str(Path.home() / ".local" / "share")
    return Path(base) / "btuf" / "trees"


def slug(name: str) -> str:
    cleaned = re.sub(r"[^a-z0-9]+", "-", name.strip().lower()).strip("-")
    return cleaned[:80]


class TreeStore:
    def __init__(self, folder: str | os.PathLike[str] | None = None) -> None:
        self.folder = Path(folder) if folder is not None else default_store_dir()

    def path_for(self, name: str) -> Path:
        key = slug(name)
        if not key:
            raise StoreError("A tree needs a name with at least one letter or digit.")
        return self.folder / f"{key}.yaml"

    def names(self) -> list[str]:
        """Saved tree names, as they were given."""
        if not self.folder.is_dir():
            return []
        return sorted(p.stem.replace("-", " ") for p in self.folder.glob("*.yaml"))

    def save(self, tree: Tree, name: str | None = None) -> Path:
        name = name or tree.name
        path = self.path_for(name)
        return save(tree.renamed(name), path)

    def find(self, name: str) -> str:
        """The saved name meant by `name`; asks (raises) when unsure."""
        names = self.names()
        if not names:
            raise StoreError("There are no saved trees yet.")
        wanted = slug(name).replace("-", " ")
        if wanted in names:
            return wanted
        best = process.extractOne(wanted, names, scorer=fuzz.WRatio)
        if best and best[1] >= MATCH_SCORE:
            return best[0]
        listed = ", ".join(f"'{n}'" for n in names[:8])
        if best and best[1] >= SUGGEST_SCORE:
            raise StoreError(f"There is no saved tree called '{name}'. Did you mean '{best[0]}'?")
        raise StoreError(f"There is no saved tree called '{name}'. Saved trees: {listed}.")

    def load(self, name: str, registry: SkillRegistry | None = None) -> Tree:
        found = self.find(name)
        try:
            return load(self.path_for(found), registry)
        except TreeFileError as exc:
            raise StoreError(f"The saved tree '{found}' cannot be opened: {exc.message}") from None
