"""Bundles: one versioned document to take a taught tree to another robot.

A bundle holds the tree (as its tree file holds it), the skills the tree
uses as this BTUF describes them (id, kind, names, needs, achieves), where it
came from (when, which session, the teaching history's summary, which BTUF),
and a SHA-256 over the canonical JSON of everything but the digest::

    btuf_bundle: 1
    tree: {btuf_tree: 1, name: ..., root: ...}
    skills: [{id: ReachObjectWithArm, kind: action, name: reach object, ...}]
    provenance: {created_at: ..., session: ..., btuf_version: ..., history: [...]}
    sha256: 64 hex digits

`read_bundle` refuses a whole bundle with one `BundleError` and returns
nothing, and it is read with the tree files' rules (`btuf.files`): bounded in
size before any parser runs, no pickles, no YAML tags or aliases, bounded
depth; JSON with a key given twice is refused too, as two readers could
disagree about it. Reading never executes anything: skills are looked up in
the local registry, never built. The digest catches damage and careless
edits; it is not a signature (anyone can recompute it), so it says nothing
about who made the bundle.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import hmac
import itertools
import json
import os
import stat
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

import jsonschema
import yaml

from .errors import BTUFError
from .version import __version__
from .files import MAX_FILE_BYTES, _schema_message, parse_plain, tree_from_dict, tree_to_dict
from .model import LEAVES, Tree
from .registry import SkillRegistry, SkillSpec
from .validate import check_tree

__all__ = [
    "BUNDLE_VERSION", "MAX_BUNDLE_BYTES", "BundleError", "MissingSkills", "Provenance", "Bundle",
    "make_bundle", "read_bundle", "read_bundle_file", "content_digest", "schema",
]

BUNDLE_VERSION = 1
MAX_BUNDLE_BYTES = MAX_FILE_BYTES  # the tree files' bound: a bundle is a tree plus a few hundred lines
_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
_HEADER = "# BTUF bundle: a behaviour tree to share. Import it with: btuf import FILE\n"


class BundleError(BTUFError):
    """A bundle could not be made or read; nothing was imported."""


class MissingSkills(BundleError):
    """The tree needs skills this robot does not have: `skills` are their ids, `names` as said."""

    def __init__(self, message: str, skills: tuple[str, ...], names: tuple[str, ...]) -> None:
        super().__init__(message)
        self.skills = skills
        self.names = names


@lru_cache(maxsize=1)
def schema() -> dict[str, Any]:
    """The published JSON Schema (btuf/schema/bundle.schema.json)."""
    return json.loads(resources.files("btuf").joinpath("schema/bundle.schema.json").read_text(encoding="utf-8"))


@dataclass(frozen=True, slots=True)
class Provenance:
    """Where a bundle came from."""

    created_at: str
    btuf_version: str
    session: str | None = None
    history: tuple[str, ...] = ()  # the teaching history's summary, one line per change

    @classmethod
    def now(cls, session: str | None = None, history: tuple[str, ...] | list[str] = ()) -> "Provenance":

        stamp = _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat()
        return cls(stamp, __version__, session, tuple(history))

    def to_json(self) -> dict[str, Any]:
        return {"created_at": self.created_at, "session": self.session, "btuf_version": self.btuf_version,
                "history": list(self.history)}


@dataclass(frozen=True, slots=True)
class Bundle:
    """A bundle that passed every check. `warnings` are for the caller to ask about before storing."""

    tree: Tree
    skills: tuple[SkillSpec, ...]  # as the bundle describes them
    provenance: Provenance
    digest: str
    warnings: tuple[str, ...] = ()

    @property
    def name(self) -> str:
        return self.tree.name

    def to_json(self) -> dict[str, Any]:
        return {"name": self.name, "tree": tree_to_dict(self.tree), "skills": [_skill_to_dict(s) for s in self.skills],
                "provenance": self.provenance.to_json(), "sha256": self.digest, "warnings": list(self.warnings)}


def content_digest(data: dict[str, Any]) -> str:
    """SHA-256 of the canonical JSON (sorted keys, no spaces, UTF-8) of all but `sha256`."""
    body = {k: v for k, v in data.items() if k != "sha256"}
    text = json.dumps(body, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _skill_to_dict(spec: SkillSpec) -> dict[str, Any]:
    return {"id": spec.id, "kind": spec.kind.value, "name": spec.name, "description": spec.description,
            "spoken": list(spec.spoken), "needs": list(spec.needs), "achieves": list(spec.achieves)}


def _used_skills(tree: Tree) -> list[str]:
    return sorted({n.skill for n in tree.nodes() if n.kind in LEAVES and n.skill})


def _check_name(name: str, source: str) -> None:
    """A tree name from elsewhere becomes a file name here, so it must be a name, not a path."""
    if not name.strip() or name.strip(". ") == "":
        raise BundleError(f"{source} names its tree '{name}', which is not a name.")
    if any(sep in name for sep in ("/", "\\", os.sep, os.altsep or "/")) or ".." in name or name.startswith("."):
        raise BundleError(f"{source} names its tree '{name}', which is a path; a tree name is a plain name.")
    if any(ord(ch) < 32 or ord(ch) == 127 for ch in name):
        raise BundleError(f"{source} names its tree with control characters; a tree name is plain text.")


# -- making --------------------------------------------------------------------------


def make_bundle(tree: Tree, registry: SkillRegistry, provenance: Provenance | None = None, fmt: str = "yaml") -> str:
    """The bundle text (YAML, or JSON with `fmt="json"`) for `tree`; refuses what could not be read back."""
    try:
        check_tree(tree, registry)
    except BTUFError as exc:
        raise BundleError(f"The tree '{tree.name}' cannot be shared: {exc.message}") from None
    _check_name(tree.name, "This bundle")
    provenance = provenance or Provenance.now()
    data: dict[str, Any] = {
        "btuf_bundle": BUNDLE_VERSION,
        "tree": tree_to_dict(tree),
        "skills": [_skill_to_dict(registry.spec(s)) for s in _used_skills(tree)],
        "provenance": {**provenance.to_json(), "history": [line[:500] for line in provenance.history[-200:]]},
    }
    data["sha256"] = content_digest(data)
    if fmt == "json":
        text = json.dumps(data, indent=2, ensure_ascii=False) + "\n"
    else:
        text = _HEADER + yaml.dump(data, Dumper=_DUMPER, sort_keys=False, allow_unicode=True, width=100)
    if len(text.encode("utf-8")) > MAX_BUNDLE_BYTES:
        raise BundleError(f"The tree '{tree.name}' is too large to share (a bundle is at most {MAX_BUNDLE_BYTES:,} bytes).")
    return text


# -- reading -------------------------------------------------------------------------


def read_bundle_file(path: str | os.PathLike[str], registry: SkillRegistry) -> Bundle:
    """`read_bundle` on a file, reading at most one byte more than a bundle may hold."""
    path = Path(path)
    try:
        if not stat.S_ISREG(path.stat().st_mode):  # before opening: a FIFO would block the open
            raise BundleError(f"{path} is not a regular file.")
        with open(path, "rb") as handle:
            raw = handle.read(MAX_BUNDLE_BYTES + 1)
    except FileNotFoundError:
        raise BundleError(f"There is no file {path}.") from None
    except OSError as exc:
        raise BundleError(f"{path} cannot be read: {exc.strerror}.") from None
    return read_bundle(raw, registry, source=f"The bundle {path}")


def read_bundle(raw: bytes | str, registry: SkillRegistry, source: str = "The bundle") -> Bundle:
    """Check a bundle against the rules and the local registry; raises only `BundleError`."""
    data = _parse(raw, source)
    if not isinstance(data, dict) or "btuf_bundle" not in data:
        raise BundleError(f"{source} is not a BTUF bundle: it should be a mapping starting with 'btuf_bundle'.")
    version = data["btuf_bundle"]
    if isinstance(version, int) and not isinstance(version, bool) and version > BUNDLE_VERSION:
        raise BundleError(f"{source} was made by a newer BTUF (bundle format {version}); this one reads format {BUNDLE_VERSION}.")
    # The first few errors only: best_match over every error of 20,000 bad items takes seconds.
    errors = itertools.islice(jsonschema.Draft202012Validator(schema()).iter_errors(data), 20)
    error = jsonschema.exceptions.best_match(errors)
    if error is not None:
        raise BundleError(f"{source} is not a valid bundle: {_clip(_schema_message(error))}.")
    try:
        digest = content_digest(data)
    except (TypeError, ValueError):  # a YAML date or an odd key the schema let through
        raise BundleError(f"{source} holds values that are not plain data.") from None
    if not hmac.compare_digest(digest, data["sha256"]):
        raise BundleError(f"{source} was changed or damaged after it was made: its SHA-256 does not match.")
    try:
        tree = tree_from_dict(data["tree"], None, source="its tree")
    except BTUFError as exc:
        raise BundleError(f"{source} holds a tree that cannot be opened: {exc.message}") from None
    _check_name(tree.name, source)
    skills = tuple(SkillSpec.from_mapping(entry) for entry in data["skills"])
    warnings = _check_skills(tree, skills, registry, source)
    try:
        check_tree(tree, registry)  # kinds and the rest, now that every skill is known here
    except BTUFError as exc:
        raise BundleError(f"{source} holds a tree this robot cannot run: {exc.message}") from None
    history = tuple(data["provenance"].get("history", ()))
    provenance = Provenance(data["provenance"]["created_at"], data["provenance"]["btuf_version"],
                            data["provenance"].get("session"), history)
    return Bundle(tree, skills, provenance, digest, warnings)


def _check_skills(tree: Tree, skills: tuple[SkillSpec, ...], registry: SkillRegistry, source: str) -> tuple[str, ...]:
    """Every skill the tree uses is described once and is here; returns the differences to ask about."""
    described = {s.id: s for s in skills}
    if len(described) != len(skills):
        raise BundleError(f"{source} describes a skill twice.")
    used = _used_skills(tree)
    if sorted(described) != used:
        undescribed = [s for s in used if s not in described]
        if undescribed:
            raise BundleError(f"{source} does not describe the skill '{undescribed[0]}' that its tree uses.")
        extra = sorted(set(described) - set(used))
        raise BundleError(f"{source} describes the skill '{extra[0]}', which its tree does not use.")
    missing = [described[s] for s in used if s not in registry]
    if missing:
        names = tuple(s.name for s in missing)
        raise MissingSkills(f"This tree needs {_listed(names)}, which this robot does not have.",
                            tuple(s.id for s in missing), names)
    warnings = []
    for skill_id in used:
        theirs, ours = described[skill_id], registry.spec(skill_id)
        if theirs.kind is not ours.kind:
            raise BundleError(f"{source} uses '{ours.name}' as {theirs.kind.value}, but here it is {ours.kind.value}.")
        for part in ("needs", "achieves"):
            here, there = getattr(ours, part), getattr(theirs, part)
            if set(here) != set(there):
                warnings.append(f"'{ours.name}' {part} {_listed(here, 'nothing')} on this robot, "
                                f"but {_listed(there, 'nothing')} where the tree was taught.")
    return tuple(warnings)


def _clip(text: str, limit: int = 300) -> str:
    """Schema messages quote the bad value, which may be huge."""
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _listed(items: tuple[str, ...], empty: str = "") -> str:
    """ "'a'", "'a' and 'b'", "'a', 'b' and 'c'"."""
    quoted = [f"'{i}'" for i in items]
    if len(quoted) < 2:
        return quoted[0] if quoted else empty
    return ", ".join(quoted[:-1]) + " and " + quoted[-1]


def _parse(raw: bytes | str, source: str) -> Any:
    """Bytes to plain data under the tree files' own rules (`files.parse_plain`), said about the bundle."""
    try:
        return parse_plain(raw, source, what="a bundle", max_bytes=MAX_BUNDLE_BYTES)
    except BTUFError as exc:
        raise BundleError(exc.message) from None
