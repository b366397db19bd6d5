"""Parse XML that someone else wrote, with every bound in place before it can bite.

* a size limit before the parser sees a byte;
* no DTD at all, hence no entity that could expand (billion laughs, quadratic
  blowup) and no external entity or DTD that could read a file or a URL —
  defusedxml guards expat's handlers;
* a depth limit counted as elements open, so a deep file stops early;
* every problem is one `XMLTreeError` with a one-line message.

The elements' line numbers are kept beside the tree for messages.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from typing import Any

from defusedxml import DTDForbidden, EntitiesForbidden, ExternalReferenceForbidden
from defusedxml.ElementTree import DefusedXMLParser
from defusedxml.ElementTree import ParseError as DefusedParseError

from .errors import XMLTreeError

__all__ = ["parse_xml", "show"]


def show(text: str, limit: int = 40) -> str:
    """Text taken from a file, fit for a one-line message."""
    flat = " ".join(text.split())
    return flat if len(flat) <= limit else flat[: limit - 1] + "…"


class _Builder(ET.TreeBuilder):
    """A TreeBuilder that refuses deep nesting as it goes and remembers each element's line."""

    def __init__(self, source: str, max_depth: int) -> None:
        super().__init__()
        self.source, self.max_depth = source, max_depth
        self.depth = 0
        self.lines: dict[int, int] = {}
        self.expat: Any = None  # the expat parser, once it exists

    def start(self, tag: str, attrs: dict[str, str]) -> ET.Element:  # type: ignore[override]
        self.depth += 1
        line = self.expat.CurrentLineNumber if self.expat is not None else 0
        if self.depth > self.max_depth:
            raise XMLTreeError(f"{self.source} is nested more than {self.max_depth} levels deep (line {line}).")
        element = super().start(tag, attrs)
        self.lines[id(element)] = line
        return element

    def end(self, tag: str) -> ET.Element:  # type: ignore[override]
        self.depth -= 1
        return super().end(tag)


def parse_xml(text: str | bytes, source: str, *, max_bytes: int, max_depth: int) -> tuple[ET.Element, dict[int, int]]:
    """The document's root element and {id(element): line}; raises only `XMLTreeError`."""
    size = len(text) if isinstance(text, bytes) else len(text.encode("utf-8", "surrogatepass"))
    if size > max_bytes:
        raise XMLTreeError(f"{source} is too large ({size:,} bytes; BTUF reads XML trees of at most {max_bytes:,}).")
    if not text.strip():
        raise XMLTreeError(f"{source} is empty.")
    builder = _Builder(source, max_depth)
    parser = DefusedXMLParser(target=builder, forbid_dtd=True, forbid_entities=True, forbid_external=True)
    builder.expat = parser.parser
    try:
        parser.feed(text)
        return parser.close(), builder.lines
    except DTDForbidden:
        raise XMLTreeError(
            f"{source} declares a DTD (<!DOCTYPE ...>). BTUF refuses DTDs: their entities can expand "
            "without bound or read other files, and BehaviorTree.CPP files never need one."
        ) from None
    except EntitiesForbidden as exc:
        raise XMLTreeError(f"{source} declares the entity '{show(exc.name)}'; BTUF refuses entity declarations.") from None
    except ExternalReferenceForbidden:
        raise XMLTreeError(f"{source} refers to an external resource; BTUF never reads other files or URLs.") from None
    except (ET.ParseError, DefusedParseError) as exc:
        line, column = getattr(exc, "position", (0, 0))
        reason = str(exc).split(":")[0]
        raise XMLTreeError(f"{source} is not well-formed XML (line {line}, column {column + 1}): {reason}.") from None
    except (ValueError, UnicodeError, LookupError) as exc:  # LookupError: an unknown encoding="..."
        raise XMLTreeError(f"{source} could not be read as XML: {show(str(exc), 80)}.") from None
