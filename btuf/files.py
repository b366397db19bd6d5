"""Tree files: versioned, schema-checked YAML (or JSON), and atomic saves.

Loading never runs code: no pickle, no YAML tags or aliases, and the input is
bounded (size, depth, node count) *before* any recursive parser sees it.
Every problem becomes one `TreeFileError` that names the file and the spot.
Saving writes a temp file, fsyncs it and renames it over the old one, keeping
the previous version beside it as `NAME.yaml.bak`.
"""

from __future__ import annotations

import json
import os
import stat
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

import jsonschema
import yaml

from .errors import BTUFError, TreeFileError
from .model import Kind, Mode, Node, Role, Tree
from .registry import SkillRegistry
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
]

FORMAT_VERSION = 1
MAX_FILE_BYTES = 1_000_000
_YAML_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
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
        check_tree(tree, registry)
    except BTUFError as exc:
        raise TreeFileError(f"{source}: {exc.message}") from None
    return tree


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


def _looks_like_pickle(raw: bytes) -> bool:
    # Protocol 2+ starts with PROTO (0x80, version); protocols 0-1 with opcodes such as "(dp0" or "cos".
    return (len(raw) > 1 and raw[0] == 0x80 and raw[1] <= 5) or raw[:3] in (b"(dp", b"(lp", b"cco", b"cos", b"(i_")


def _json_depth(text: str) -> int:
    """Nesting depth of JSON text, counted without recursion."""
    depth = best = 0
    in_string = escaped = False
    for ch in text:
        if in_string:
            if escaped:
                escaped = False
            elif ch == "\\":
                escaped = True
            elif ch == '"':
                in_string = False
        elif ch == '"':
            in_string = True
        elif ch in "[{":
            depth += 1
            best = max(best, depth)
        elif ch in "]}":
            depth -= 1
    return best


def _safe_yaml(text: str, source: str) -> Any:
    """Parse YAML after checking its event stream: no aliases, no tags, bounded."""
    depth = events = documents = 0
    limit_depth = 2 * MAX_DEPTH + 4  # a node is a mapping inside a children list
    try:
        for event in yaml.parse(text, Loader=_YAML_LOADER):
            events += 1
            if events > 40 * MAX_NODES:
                raise TreeFileError(f"{source} is too large: more than {MAX_NODES} nodes.")
            if isinstance(event, yaml.AliasEvent) or getattr(event, "anchor", None):
                raise TreeFileError(f"{source} uses YAML anchors or aliases (& and *), which BTUF tree files never contain.")
            tag = getattr(event, "tag", None)
            if tag is not None and not (isinstance(event, yaml.ScalarEvent) and tag == "!"):
                raise TreeFileError(f"{source} uses the YAML tag {tag}; BTUF tree files contain only plain data, never code.")
            if isinstance(event, yaml.DocumentStartEvent):
                documents += 1
                if documents > 1:
                    raise TreeFileError(f"{source} holds more than one YAML document; a tree file holds one tree.")
            elif isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
                depth += 1
                if depth > limit_depth:
                    raise TreeFileError(f"{source} is nested too deeply (more than {MAX_DEPTH} levels of nodes).")
            elif isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
                depth -= 1
        return yaml.load(text, Loader=_YAML_LOADER)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise TreeFileError(f"{source} is not valid YAML{where}: {exc.problem or exc.context}.") from None
    except yaml.YAMLError as exc:
        raise TreeFileError(f"{source} is not valid YAML: {exc}.") from None


def loads(raw: bytes | str, registry: SkillRegistry | None = None, source: str = "The tree") -> Tree:
    """Read a tree from YAML or JSON text; raises only `TreeFileError`."""
    if isinstance(raw, str):
        raw = raw.encode("utf-8", errors="surrogatepass")
    if len(raw) > MAX_FILE_BYTES:
        raise TreeFileError(f"{source} is too large ({len(raw):,} bytes; a tree file is at most {MAX_FILE_BYTES:,}).")
    if not raw.strip():
        raise TreeFileError(f"{source} is empty.")
    if _looks_like_pickle(raw):
        raise TreeFileError(
            f"{source} looks like a Python pickle. BTUF never opens pickles, because loading one can run code; "
            "trees are saved as YAML."
        )
    if b"\x00" in raw:
        raise TreeFileError(f"{source} is a binary file, not a tree file.")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise TreeFileError(f"{source} is not UTF-8 text (bad byte at position {exc.start}).") from None
    stripped = text.lstrip()
    if stripped.startswith(("{", "[")):
        if _json_depth(stripped) > 2 * MAX_DEPTH + 4:
            raise TreeFileError(f"{source} is nested too deeply (more than {MAX_DEPTH} levels of nodes).")
        try:
            data = json.loads(stripped)
        except json.JSONDecodeError as exc:
            raise TreeFileError(f"{source} is not valid JSON at line {exc.lineno}, column {exc.colno}: {exc.msg}.") from None
    else:
        data = _safe_yaml(text, source)
    return tree_from_dict(data, registry, source)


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


def save(tree: Tree, path: str | os.PathLike[str]) -> Path:
    """Write atomically; the previous version is kept as PATH.bak."""
    path = Path(path)
    fmt = "json" if path.suffix.lower() == ".json" else "yaml"
    data = dumps(tree, fmt).encode("utf-8")
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        if path.exists():
            backup = path.with_name(path.name + ".bak")
            backup.unlink(missing_ok=True)
            try:
                os.link(path, backup)  # the old version stays complete under its new name
            except OSError:
                backup.write_bytes(path.read_bytes())
        os.replace(tmp, path)
        _fsync_dir(path.parent)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise TreeFileError(f"Could not save {path}: {exc.strerror}.") from None
    return path


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
