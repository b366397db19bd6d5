"""Write trees and the skill manifest as BehaviorTree.CPP v4 XML.

The mapping is in `btuf.btcpp_names`. The XML loads in BT.CPP as it is
(`behaviortreepy` tests prove it) and carries BTUF's own data in `_btuf_*`
attributes, so `btuf.btcpp_import.from_xml` gives back the very same tree.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

from .btcpp_names import (
    BTCPP_BUILTINS,
    BTCPP_FORMAT,
    BTUF_XML_FORMAT,
    FORMAT,
    ID,
    KIND,
    LABEL,
    MODE,
    NAME,
    NEXT_ID,
    POLICY,
    ROLE,
    SUCCESS_COUNT,
    composite_tag,
    empty_tag,
    tree_id,
    xml_unsafe,
)
from .errors import XMLTreeError
from .guided import addresses
from .model import Kind, Node, Tree
from .registry import SkillKind, SkillRegistry, SkillSpec
from .validate import check_tree

__all__ = ["to_xml", "models_xml"]

_DECLARATION = '<?xml version="1.0" encoding="UTF-8"?>\n'
_NOTE = (
    " Written by BTUF. Attributes starting with _btuf_ keep BTUF's node ids and roles;"
    " BehaviorTree.CPP ignores them. "
)
_STEP = re.compile(r"^step ([0-9.]+)(?: of (alternative [0-9]+))?( check)?$")


def _leaf_name(node: Node, address: str | None, registry: SkillRegistry) -> str:
    """What Groot2 shows on a leaf: "3. reach object", "2. check obstacle removed", "goal 1: object placed"."""
    said = registry.name(node.skill)
    if address is None:
        return said
    step = _STEP.match(address)
    if step:
        number, alternative, check = step.groups()
        text = f"{number}. {'check ' if check else ''}{said}"
        return f"{text} ({alternative})" if alternative else text
    return address if said in address else f"{address}: {said}"


def _element(node: Node, names: dict[str, str], registry: SkillRegistry) -> ET.Element:
    attrs: dict[str, str] = {}
    if node.is_leaf:
        tag = node.skill or ""
        attrs["name"] = _leaf_name(node, names.get(node.id), registry)
    elif node.children:
        tag = composite_tag(node)
    else:
        tag = empty_tag(node.kind)
    if not node.is_leaf and node.label:
        attrs["name"] = node.label
    attrs[ID] = node.id
    if node.role is not None:
        attrs[ROLE] = node.role.value
    if node.is_leaf and node.label:
        attrs[LABEL] = node.label
    if not node.is_leaf and not node.children:
        attrs[KIND] = node.kind.value
        if node.policy is not None:
            attrs[POLICY] = node.policy
    elif node.kind is Kind.PARALLEL:
        attrs["success_count"] = str(SUCCESS_COUNT[node.policy or "all"])
        attrs["failure_count"] = "1"
    element = ET.Element(tag, attrs)
    element.extend(_element(child, names, registry) for child in node.children)
    return element


def _model(spec: SkillSpec) -> ET.Element:
    element = ET.Element("Condition" if spec.kind is SkillKind.CONDITION else "Action", {"ID": spec.id})
    if spec.description:
        ET.SubElement(element, "description").text = spec.description
    return element


def _models(specs: list[SkillSpec]) -> ET.Element:
    model = ET.Element("TreeNodesModel")
    for spec in specs:
        if spec.id in BTCPP_BUILTINS:
            raise XMLTreeError(
                f"The skill '{spec.name}' has the id {spec.id}, which is a BehaviorTree.CPP node type; "
                "BT.CPP would not run it as a skill."
            )
        model.append(_model(spec))
    return model


def _text(root: ET.Element) -> str:
    ET.indent(root, space="  ")
    return _DECLARATION + ET.tostring(root, encoding="unicode") + "\n"


def _check_text(tree: Tree) -> None:
    """Refuse names that XML cannot hold; writing them would give a file nobody can read."""
    for what, text in [("the tree's name", tree.name)] + [(f"the label of node {n.id}", n.label) for n in tree.nodes()]:
        bad = xml_unsafe(text)
        if bad is not None:
            raise XMLTreeError(
                f"The tree cannot be written as XML: {what} holds the control character U+{ord(bad):04X}, "
                "which XML cannot carry. Rename it first."
            )


def to_xml(tree: Tree, registry: SkillRegistry) -> str:
    """The tree as a BT.CPP v4 XML document: one `<BehaviorTree>` and its `<TreeNodesModel>`.

    The tree is checked first (`check_tree`), so only a tree BTUF would run
    is written; `from_xml` reads it back to an equal `Tree`.
    """
    check_tree(tree, registry)
    _check_text(tree)
    ident = tree_id(tree.name, (spec.id for spec in registry))
    root = ET.Element("root", {"BTCPP_format": BTCPP_FORMAT, "main_tree_to_execute": ident})
    root.append(ET.Comment(_NOTE))
    behaviour_tree = ET.SubElement(root, "BehaviorTree", {
        "ID": ident,
        FORMAT: str(BTUF_XML_FORMAT),
        NAME: tree.name,
        MODE: tree.mode.value,
        NEXT_ID: str(tree.next_id),
    })
    behaviour_tree.append(_element(tree.root, addresses(tree), registry))
    used = {node.skill for node in tree.nodes() if node.is_leaf}
    root.append(_models([spec for spec in registry if spec.id in used]))
    return _text(root)


def models_xml(registry: SkillRegistry) -> str:
    """A Groot2 models file: every skill of the manifest, under `BTCPP_format="4"`."""
    root = ET.Element("root", {"BTCPP_format": BTCPP_FORMAT})
    root.append(_models(list(registry)))
    return _text(root)
