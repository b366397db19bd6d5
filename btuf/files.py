"""Tree files: versioned, schema-checked YAML (or JSON), and atomic saves.

Loading never runs code: no pickle, no YAML tags or aliases, and the input is
bounded (size, depth, node count) *before* any recursive parser sees it.
Every problem becomes one `TreeFileError` that names the file and the spot
(the parsing itself is in `safe_parse`). A file is refused when loading it
would let a later edit produce a tree that cannot be read back (ids past
`MAX_NODE_NUMBER`, text that is not text), so a session never journals what it
cannot reopen; `check_storable` is that promise for trees made by edits.
Saving writes a regular file only (temp file, fsync, rename; no link
followed), keeping the previous version beside it as `NAME.yaml.bak`.
"""

from __future__ import annotations

import json
import os
import re
import stat
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

import jsonschema
import yaml

from .errors import BTUFError, InvalidTree, OutputError, TreeFileError, WriteFailed
from .model import MAX_NODE_NUMBER, Kind, Mode, Node, Role, Tree
from .registry import SkillRegistry
from .safe_files import check_writable, write_regular_file
from .safe_parse import decode_text, looks_like_pickle, parse_text
from .validate import MAX_DEPTH, MAX_NODES, check_tree

__all__ = [
    "FORMAT_VERSION",
    "MAX_FILE_BYTES",
    "tree_to_dict",
    "tree_from_dict",
    "dumps",
    "loads",
    "save",
    "load",
    "schema",
    "check_storable",
    "parse_plain",
]

FORMAT_VERSION = 1
MAX_FILE_BYTES = 1_000_000
_YAML_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
_HEADER = "# BTUF behaviour tree. Check it with: btuf check FILE\n"


@lru_cache(maxsize=1)
def schema() -> dict[str, Any]:
    """The published JSON Schema (btuf/schema/tree.schema.json)."""
    text = resources.files("btuf").joinpath("schema/tree.schema.json").read_text(encoding="utf-8")
    return json.loads(text)


# -- model <-> plain data ------------------------------------------------------


def _node_to_dict(node: Node) -> dict[str, Any]:
    data: dict[str, Any] = {"kind": node.kind.value, "id": node.id}
    if node.skill is not None:
        data["skill"] = node.skill
    if node.role is not None:
        data["role"] = node.role.value
    if node.label:
        data["label"] = node.label
    if node.policy is not None:
        data["policy"] = node.policy
    if node.children:
        data["children"] = [_node_to_dict(c) for c in node.children]
    return data


def tree_to_dict(tree: Tree) -> dict[str, Any]:
    return {
        "btuf_tree": FORMAT_VERSION,
        "name": tree.name,
        "mode": tree.mode.value,
        "next_id": tree.next_id,
        "root": _node_to_dict(tree.root),
    }


def _node_from_dict(data: dict[str, Any]) -> Node:
    # Iterative post-order build: depth is bounded earlier, but stay off the C stack anyway.
    built: dict[int, Node] = {}
    stack: list[tuple[dict[str, Any], bool]] = [(data, False)]
    while stack:
        item, ready = stack.pop()
        kids = item.get("children", [])
        if not ready:
            stack.append((item, True))
            stack.extend((k, False) for k in reversed(kids))
            continue
        role = item.get("role")
        built[id(item)] = Node(
            id=item["id"],
            kind=Kind(item["kind"]),
            skill=item.get("skill"),
            label=item.get("label", ""),
            role=Role(role) if role is not None else None,
            children=tuple(built.pop(id(k)) for k in kids),
            policy=item.get("policy"),
        )
    return built[id(data)]


def _next_free_id(root: Node) -> int:
    numbers = [int(n.id[1:]) for n in root.walk() if n.id[:1] == "n" and n.id[1:].isdigit()]
    return max(numbers, default=0) + 1


def tree_from_dict(data: Any, registry: SkillRegistry | None = None, source: str = "the tree") -> Tree:
    """Check plain data against the schema and the tree rules, and build the tree."""
    if not isinstance(data, dict):
        raise TreeFileError(f"{source} is not a BTUF tree: it should be a mapping with 'btuf_tree', 'name' and 'root'.")
    version = data.get("btuf_tree")
    if isinstance(version, int) and not isinstance(version, bool) and version > FORMAT_VERSION:
        raise TreeFileError(
            f"{source} was written by a newer BTUF (format {version}); this one reads format {FORMAT_VERSION}."
        )
    error = jsonschema.exceptions.best_match(jsonschema.Draft202012Validator(schema()).iter_errors(data))
    if error is not None:
        raise TreeFileError(f"{source}: {_schema_message(error)}")
    root = _node_from_dict(data["root"])
    next_id = max(int(data.get("next_id", 1)), _next_free_id(root))
    tree = Tree(name=data["name"], root=root, mode=Mode(data.get("mode", "guided")), next_id=next_id)
    try:
        _check_limits(tree)  # what the schema cannot see: ids numbered past next_id's bound, lone surrogates
        check_tree(tree, registry)
    except BTUFError as exc:
        raise TreeFileError(f"{source}: {exc.message}") from None
    return tree


@lru_cache(maxsize=1)
def _limits() -> dict[str, Any]:
    """The bounds of the published schema, read from it so they are written in one place."""
    top, node = schema()["properties"], schema()["$defs"]["node"]["properties"]
    return {
        "name": top["name"]["maxLength"],
        "next_id": top["next_id"]["maximum"],
        "label": node["label"]["maxLength"],
        "children": node["children"]["maxItems"],
        "id": re.compile(node["id"]["pattern"]),
        "skill": re.compile(node["skill"]["pattern"]),
    }


def _is_text(value: str) -> bool:
    try:
        value.encode("utf-8")
    except UnicodeEncodeError:  # a lone surrogate such as "\ud800"
        return False
    return True


def _check_limits(tree: Tree) -> None:
    limits = _limits()
    if not _is_text(tree.name):
        raise InvalidTree("the tree's name holds characters that are not text (a lone surrogate).")
    if tree.next_id > limits["next_id"]:
        raise InvalidTree(f"its node numbers go past n{limits['next_id']:,}, the most a tree file may hold.")
    for node in tree.nodes():
        if not _is_text(node.label):
            raise InvalidTree(f"the label of node {node.id} holds characters that are not text (a lone surrogate).")


def check_storable(tree: Tree) -> None:
    """Raise `InvalidTree` unless `tree` can be saved and read back; cheap enough for every change.

    The schema is slow to run (milliseconds), so its bounds are checked
    directly, as read from the schema itself.
    """
    limits = _limits()
    if not 1 <= len(tree.name) <= limits["name"]:
        raise InvalidTree(f"That change cannot be kept: a tree name has 1 to {limits['name']} characters.")
    for node in tree.nodes():
        if not limits["id"].fullmatch(node.id):
            raise InvalidTree(f"That change cannot be kept: the node id {node.id!r} cannot be saved.")
        if node.skill is not None and not limits["skill"].fullmatch(node.skill):
            raise InvalidTree(f"That change cannot be kept: the skill id {node.skill!r} cannot be saved.")
        if len(node.label) > limits["label"]:
            raise InvalidTree(f"That change cannot be kept: a label has at most {limits['label']} characters.")
        if len(node.children) > limits["children"]:
            raise InvalidTree(f"That change cannot be kept: a node holds at most {limits['children']} others.")
    try:
        _check_limits(tree)
    except InvalidTree as exc:
        raise InvalidTree(f"That change cannot be kept: {exc.message}") from None
    check_tree(tree)


def _schema_message(error: jsonschema.ValidationError) -> str:
    where = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in error.absolute_path).lstrip(".")
    place = f"at {where}: " if where else ""
    if error.validator == "required":
        return f"{place}{error.message.replace(' is a required property', '')} is missing"
    if error.validator == "additionalProperties":
        return f"{place}{error.message}"
    if error.validator == "enum":
        allowed = ", ".join(str(v) for v in error.validator_value)
        return f"{place}{error.instance!r} is not one of {allowed}"
    if error.validator == "type":
        return f"{place}{error.instance!r} should be of type {error.validator_value}"
    return f"{place}{error.message}"


# -- text <-> model -------------------------------------------------------------


def dumps(tree: Tree, fmt: str = "yaml") -> str:
    data = tree_to_dict(tree)
    if fmt == "json":
        return json.dumps(data, indent=2, ensure_ascii=False) + "\n"
    return _HEADER + yaml.dump(data, Dumper=_YAML_DUMPER, sort_keys=False, allow_unicode=True, width=100)


def loads(raw: bytes | str, registry: SkillRegistry | None = None, source: str = "The tree") -> Tree:
    """Read a tree from YAML or JSON text; raises only `TreeFileError`."""
    data = parse_plain(raw, source)
    tree = tree_from_dict(data, registry, source)
    if tree.next_id > MAX_NODE_NUMBER:
        # The schema would allow more, but then a session's edits could number nodes past it.
        raise TreeFileError(
            f"{source} numbers its nodes from {tree.next_id:,} on (its next_id, or a node id nN); BTUF opens "
            f"trees numbered up to {MAX_NODE_NUMBER:,}, so that edits always have room within the file format."
        )
    return tree


def parse_plain(raw: bytes | str, source: str, *, what: str = "a tree file", max_bytes: int = MAX_FILE_BYTES) -> Any:
    """Untrusted bytes (a tree file, or a bundle that holds one) to plain data, under one set of rules: bounded
    in size, not empty, never a pickle, a known text encoding, then `safe_parse` (depth, nodes, tags, aliases,
    repeated keys, huge numbers). Raises only `TreeFileError`, naming `source`."""
    if isinstance(raw, str):
        raw = raw.encode("utf-8", errors="surrogatepass")
    if len(raw) > max_bytes:  # read with a cap of one byte more, so the length may be all that was read
        raise TreeFileError(f"{source} is too large ({len(raw):,} bytes or more; {what} is at most {max_bytes:,}).")
    if not raw.strip():
        raise TreeFileError(f"{source} is empty.")
    if looks_like_pickle(raw):
        raise TreeFileError(
            f"{source} looks like a Python pickle. BTUF never opens pickles, because loading one can run code; "
            "trees are saved as YAML."
        )
    text = decode_text(raw, source)
    return parse_text(text, source, max_depth=2 * MAX_DEPTH + 4, max_nodes=MAX_NODES)  # a node is a mapping in a list


def load(path: str | os.PathLike[str], registry: SkillRegistry | None = None) -> Tree:
    """Read a tree file; a missing, odd or broken file raises `TreeFileError`."""
    path = Path(path)
    source = str(path)
    try:
        info = path.stat()
    except FileNotFoundError:
        raise TreeFileError(f"There is no file {source}.") from None
    except OSError as exc:
        raise TreeFileError(f"{source} cannot be read: {exc.strerror}.") from None
    if stat.S_ISDIR(info.st_mode):
        raise TreeFileError(f"{source} is a folder, not a tree file.")
    if not stat.S_ISREG(info.st_mode):
        raise TreeFileError(f"{source} is not a regular file.")
    try:
        with open(path, "rb") as handle:
            raw = handle.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise TreeFileError(f"{source} cannot be read: {exc.strerror}.") from None
    return loads(raw, registry, source)


def save(tree: Tree, path: str | os.PathLike[str], *, backup: bool = True) -> Path:
    """Write atomically as a regular file (never through a link); with `backup`, keep the old one as PATH.bak."""
    path = Path(path)
    fmt = "json" if path.suffix.lower() == ".json" else "yaml"
    data = dumps(tree, fmt).encode("utf-8")
    try:
        write_regular_file(path, data, before_replace=_keep_backup if backup else None)
    except WriteFailed as exc:
        raise TreeFileError(f"Could not save {path}: {exc.reason}.") from None
    except OutputError as exc:
        raise TreeFileError(f"Could not save {path}: {exc.message}") from None
    return path


def _keep_backup(path: Path) -> None:
    """PATH.bak becomes the current PATH (before the new version replaces it)."""
    if check_writable(path) is None:
        return
    backup = path.with_name(path.name + ".bak")
    if check_writable(backup) is not None:
        os.unlink(backup)
    try:
        os.link(path, backup, follow_symlinks=False)  # the old version stays complete under its new name
    except OSError:
        write_regular_file(backup, path.read_bytes())
