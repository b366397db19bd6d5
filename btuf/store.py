"""Named trees on disk: save under a name, load by a name said loosely.

A name is stored as its slug ("Pick & Place" -> pick-place.yaml), so names
that reduce to the same slug are one name: saving over a saved tree raises
`NameTaken` (naming the saved tree, its steps and its file) unless the caller
says `replace=True` — the dialogue asks first, the command line has --force.
The last `VERSIONS` versions are kept as NAME.yaml.1 (newest) ... NAME.yaml.5,
and `load_previous` brings one back. Files are written as regular files only,
never through a link, and temp files of interrupted saves are cleaned when
the store is opened.
"""

from __future__ import annotations

import os
import re
import stat
from pathlib import Path

from rapidfuzz import fuzz, process

from .errors import BTUFError, NameTaken, OutputError, StoreError, TreeFileError, WriteFailed
from .files import dumps, load
from .guided import behaviours, plural, steps_node
from .model import Kind, Tree, check_tree_name
from .owned import OwnedFolder
from .registry import SkillRegistry
from .safe_files import check_writable, clean_temp_files, fsync_folder, write_regular_file

__all__ = ["TreeStore", "default_store_dir", "slug", "VERSIONS", "SLUG_LENGTH"]

MATCH_SCORE = 85  # at or above: load it; between SUGGEST and MATCH: ask
SUGGEST_SCORE = 60
VERSIONS = 5  # earlier versions kept per name
SLUG_LENGTH = 80  # file names stay short; longer names agreeing this far are one name


def default_store_dir() -> Path:
    """The user's data folder: $XDG_DATA_HOME/btuf/trees (~/.local/share/btuf/trees)."""
    base = os.environ.get("XDG_DATA_HOME") or str(Path.home() / ".local" / "share")
    return Path(base) / "btuf" / "trees"


def slug(name: str) -> str:
    cleaned = re.sub(r"[^a-z0-9]+", "-", name.strip().lower()).strip("-")
    return cleaned[:SLUG_LENGTH]


def step_count(tree: Tree) -> int:
    """Steps of the taught behaviour; for a tree without the guided structure, its actions."""
    try:
        return len(steps_node(behaviours(tree)[0]).children)
    except BTUFError:  # an expert or imported tree: count what it does
        return sum(1 for n in tree.nodes() if n.kind is Kind.ACTION and n.role is None)


class TreeStore:
    """A folder of named trees. `owned` (optional) records every file the store writes,
    so that cleaning that folder later removes exactly those."""

    def __init__(self, folder: str | os.PathLike[str] | None = None, *, owned: OwnedFolder | None = None) -> None:
        self.folder = Path(folder) if folder is not None else default_store_dir()
        self.owned = owned
        try:
            info = os.stat(self.folder)
        except FileNotFoundError:
            return
        except OSError as exc:
            raise StoreError(f"The tree store {self.folder} cannot be opened: {exc.strerror}.") from None
        if not stat.S_ISDIR(info.st_mode):
            raise StoreError(f"The tree store {self.folder} is a file, not a folder; give a folder for saved trees.")
        clean_temp_files(self.folder, suffixes=(".yaml", ".json", ".bak"))  # left by saves that were killed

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

    def version_path(self, name: str, n: int) -> Path:
        """The file of version `n` before the current one (NAME.yaml.N)."""
        path = self.path_for(name)
        return path.with_name(f"{path.name}.{n}")

    def versions(self, name: str) -> list[int]:
        """Which earlier versions of the saved tree `name` are kept (1 is the newest)."""
        return [n for n in range(1, VERSIONS + 1) if os.path.lexists(self.version_path(name, n))]

    # -- saving ---------------------------------------------------------------------------

    def taken(self, name: str) -> NameTaken | None:
        """The `NameTaken` that saving under `name` would raise, or None if the name is free."""
        path = self.path_for(name)
        if not os.path.lexists(path):
            return None
        try:
            saved = load(path)
            existing, steps = saved.name, step_count(saved)
            about = f"{plural(steps, 'step')}, in {path}"
        except TreeFileError:
            existing, steps = path.stem.replace("-", " "), None
            about = f"a file that cannot be opened, {path}"
        if existing.strip().lower() == name.strip().lower():
            message = f"'{existing}' is already saved ({about})."
        else:
            why = (f"names that agree on their first {SLUG_LENGTH} letters and digits" if len(slug(name)) == SLUG_LENGTH
                   else "names that differ only in capitals, spaces or punctuation")
            message = f"'{name}' is the same name as the saved '{existing}' ({about}): {why} name one file."
        return NameTaken(f"{message} Replace it, or choose another name.", name, existing, steps, path)

    def save(self, tree: Tree, name: str | None = None, *, replace: bool = False) -> Path:
        """Save `tree` under `name` (default: its own); `NameTaken` if that name is saved, unless `replace`."""
        name = check_tree_name(name or tree.name)
        path = self.path_for(name)
        if not replace:
            taken = self.taken(name)
            if taken is not None:
                raise taken
        data = dumps(tree.renamed(name)).encode("utf-8")
        if self.owned is not None:
            for recorded in (path, *(self.version_path(name, n) for n in range(1, VERSIONS + 1))):
                self.owned.record(recorded)
        try:
            write_regular_file(path, data, before_replace=self._keep_versions)
        except WriteFailed as exc:
            raise StoreError(f"Could not save '{name}' ({path}): {exc.reason}.") from None
        except OutputError as exc:
            raise StoreError(f"Could not save '{name}': {exc.message}") from None
        return path

    def _keep_versions(self, path: Path) -> None:
        """NAME.yaml.4 -> .5, ..., NAME.yaml -> .1; runs once the new version is safely on disk."""
        if check_writable(path) is None:
            return
        versions = [path.with_name(f"{path.name}.{n}") for n in range(1, VERSIONS + 1)]
        for version in versions:
            check_writable(version)  # a link or a device among them: refuse before moving anything
        if os.path.lexists(versions[-1]):
            os.unlink(versions[-1])
        for older, newer in zip(reversed(versions[:-1]), reversed(versions[1:])):
            if os.path.lexists(older):
                os.replace(older, newer)
        try:
            os.link(path, versions[0], follow_symlinks=False)  # the current file stays in place meanwhile
        except OSError:
            write_regular_file(versions[0], path.read_bytes())
        fsync_folder(path.parent)

    # -- finding and loading --------------------------------------------------------------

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

    def load_previous(self, name: str, n: int = 1, registry: SkillRegistry | None = None) -> Tree:
        """Version `n` before the current one of the saved tree `name` (1 = the one saved before it)."""
        found = self.find(name)
        if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= VERSIONS:
            raise StoreError(f"BTUF keeps {VERSIONS} earlier versions of a tree, numbered 1 (newest) to {VERSIONS}.")
        kept = self.versions(found)
        if n not in kept:
            have = (f"only {plural(len(kept), 'earlier version')} of it" if kept else "no earlier version of it")
            raise StoreError(f"There is no version {n} before the current '{found}'; there is {have}.")
        try:
            return load(self.version_path(found, n), registry)
        except TreeFileError as exc:
            raise StoreError(f"The earlier version {n} of '{found}' cannot be opened: {exc.message}") from None
