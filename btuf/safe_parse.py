"""Untrusted tree text to plain data, bounded before any recursive parser runs.

Shared trees must be safe to open: no pickle, no YAML tags or aliases, sizes
and depth checked first. On top of that, what would later break a session is
refused here, with a message naming the spot:

- a key given twice in one mapping (YAML and JSON would silently keep the last);
- integers of more than 18 digits (Python refuses past 4,300 digits with a
  crash, and no tree holds such numbers);
- text encodings other than UTF-8 are decoded when a byte-order mark says
  which (UTF-16, UTF-32), and named when it is missing.

Every problem is a `TreeFileError`.
"""

from __future__ import annotations

import json
from typing import Any

import yaml

from .errors import TreeFileError

__all__ = ["MAX_INTEGER_DIGITS", "decode_text", "parse_text", "looks_like_pickle"]

MAX_INTEGER_DIGITS = 18  # below 2**63; ids and counters in a tree are far smaller
_YAML_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_BOMS = (  # UTF-32 first: its little-endian mark begins with UTF-16's
    (b"\xff\xfe\x00\x00", "utf-32-le", "UTF-32"),
    (b"\x00\x00\xfe\xff", "utf-32-be", "UTF-32"),
    (b"\xff\xfe", "utf-16-le", "UTF-16"),
    (b"\xfe\xff", "utf-16-be", "UTF-16"),
)


class _Refused(Exception):
    """Raised inside a parser hook; carries the message and, for YAML, the line."""

    def __init__(self, message: str, line: int | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.line = line


def looks_like_pickle(raw: bytes) -> bool:
    """Whether `raw` starts like a Python pickle (which BTUF never opens)."""
    # Protocol 2+ starts with PROTO (0x80, version); protocols 0-1 with opcodes such as "(dp0" or "cos".
    return (len(raw) > 1 and raw[0] == 0x80 and raw[1] <= 5) or raw[:3] in (b"(dp", b"(lp", b"cco", b"cos", b"(i_")


def _looks_like_bomless_utf16(raw: bytes) -> bool:
    sample = raw[:512]
    if len(sample) < 4:
        return False
    return all(b == 0 for b in sample[1::2]) or all(b == 0 for b in sample[0::2])


def decode_text(raw: bytes, source: str) -> str:
    """UTF-8 (with or without a BOM), or UTF-16/UTF-32 with a BOM; anything else is refused by name."""
    for bom, codec, label in _BOMS:
        if raw.startswith(bom):
            try:
                text = raw[len(bom):].decode(codec)
            except UnicodeDecodeError as exc:
                raise TreeFileError(f"{source} is {label} text with a broken character at byte {exc.start + len(bom)}.") from None
            if "\x00" in text:
                raise TreeFileError(f"{source} is a binary file, not a tree file.")
            return text
    if b"\x00" in raw:
        if _looks_like_bomless_utf16(raw):
            raise TreeFileError(
                f"{source} looks like UTF-16 text without a byte-order mark; save it as UTF-8 (or UTF-16 with a BOM)."
            )
        raise TreeFileError(f"{source} is a binary file, not a tree file.")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise TreeFileError(f"{source} is not UTF-8 text (bad byte at position {exc.start}).") from None


# -- JSON -------------------------------------------------------------------------------------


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


def _json_int(text: str) -> int:
    if len(text.lstrip("-")) > MAX_INTEGER_DIGITS:
        raise _Refused(f"holds a number of {len(text.lstrip('-')):,} digits; numbers in a tree file have at most "
                       f"{MAX_INTEGER_DIGITS}")
    return int(text)


def _json_object(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    result: dict[str, Any] = {}
    for key, value in pairs:
        if key in result:
            raise _Refused(f"has the key {key!r} twice in one object; a tree file names each key once")
        result[key] = value
    return result


def _parse_json(text: str, source: str, max_depth: int) -> Any:
    if _json_depth(text) > max_depth:
        raise TreeFileError(f"{source} is nested too deeply (more than {(max_depth - 4) // 2} levels of nodes).")
    try:
        return json.loads(text, object_pairs_hook=_json_object, parse_int=_json_int)
    except _Refused as exc:
        raise TreeFileError(f"{source} {exc.message}.") from None
    except json.JSONDecodeError as exc:
        raise TreeFileError(f"{source} is not valid JSON at line {exc.lineno}, column {exc.colno}: {exc.msg}.") from None
    except (ValueError, RecursionError) as exc:
        raise TreeFileError(f"{source} is not valid JSON: {exc}.") from None


# -- YAML -------------------------------------------------------------------------------------


class _StrictLoader(_YAML_LOADER):  # type: ignore[misc, valid-type]
    """The safe loader, refusing repeated keys and oversized integers."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: set[Any] = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                repeated = key in seen
            except TypeError:
                continue  # an unhashable key: the base loader says so
            if repeated:
                raise _Refused(f"has the key {key!r} twice in one mapping; a tree file names each key once",
                               key_node.start_mark.line + 1)
            seen.add(key)
        return super().construct_mapping(node, deep)


def _yaml_int(loader: _StrictLoader, node: yaml.ScalarNode) -> int:
    text = str(node.value)
    digits = sum(ch.isalnum() for ch in text)
    value = None if digits > 2 * MAX_INTEGER_DIGITS else loader.construct_yaml_int(node)
    if value is None or abs(value) >= 10**MAX_INTEGER_DIGITS:
        raise _Refused(f"holds a number of more than {MAX_INTEGER_DIGITS} digits; numbers in a tree file are smaller",
                       node.start_mark.line + 1)
    return value


_StrictLoader.add_constructor("tag:yaml.org,2002:int", _yaml_int)


def _parse_yaml(text: str, source: str, max_depth: int, max_events: int) -> Any:
    """Parse YAML after checking its event stream: no aliases, no tags, bounded."""
    depth = events = documents = 0
    try:
        for event in yaml.parse(text, Loader=_YAML_LOADER):
            events += 1
            if events > max_events:
                raise TreeFileError(f"{source} is too large: more than {max_events // 40} nodes.")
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
                if depth > max_depth:
                    raise TreeFileError(f"{source} is nested too deeply (more than {(max_depth - 4) // 2} levels of nodes).")
            elif isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
                depth -= 1
        return yaml.load(text, Loader=_StrictLoader)
    except _Refused as exc:
        where = f" (line {exc.line})" if exc.line else ""
        raise TreeFileError(f"{source} {exc.message}{where}.") from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise TreeFileError(f"{source} is not valid YAML{where}: {exc.problem or exc.context}.") from None
    except yaml.YAMLError as exc:
        raise TreeFileError(f"{source} is not valid YAML: {exc}.") from None


def parse_text(text: str, source: str, *, max_depth: int, max_nodes: int) -> Any:
    """JSON (text starting with { or [) or YAML, to plain data; `max_depth` counts mappings and lists."""
    stripped = text.lstrip()
    if stripped.startswith(("{", "[")):
        return _parse_json(stripped, source, max_depth)
    return _parse_yaml(text, source, max_depth, 40 * max_nodes)
