"""Read BehaviorTree.CPP v4 XML into a BTUF tree, safely and all-or-nothing.

Parsing is bounded before and while it runs (`btuf.safe_xml`): at most
`MAX_XML_BYTES`, no DTD (so no entity can expand: billion laughs and quadratic
blowup are refused at the `<!DOCTYPE`), no external entity, and at most
`MAX_XML_DEPTH` levels. SubTrees are inlined with the model's own bounds
(`MAX_NODES`, `MAX_DEPTH`), so a file cannot multiply itself through them.

BTUF's own exports (a `<BehaviorTree>` with `_btuf_format`) come back exactly:
ids, roles, labels, mode, next id. Anything else is a foreign tree: it gets
fresh ids and loads as an expert tree. Either way the result is validated
like a tree file (`files.tree_from_dict`, which runs `check_tree`). Every
problem raises one `XMLTreeError` whose one-line message names the node path.
The mapping itself is in `btuf.btcpp_names`.

It runs a little over 350 lines because reading a foreign tree back into
BTUF's guided structure (goal, chains, alternatives, idlers) is one walk
that must see the whole tree; the safe XML reading is `btuf.safe_xml`.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

from rapidfuzz import fuzz, process

from .btcpp_names import (
    ALWAYS_FAILURE, ALWAYS_SUCCESS, BTCPP_BUILTINS, BTCPP_FORMAT, BTUF_XML_FORMAT, FORMAT, ID, INVERTER_TAG,
    KIND, LABEL, MAX_XML_BYTES, MAX_XML_DEPTH, MEMORY_TAGS, MODE, NAME, NEXT_ID, NODE_ATTRIBUTES, PARALLEL_TAG,
    POLICY, REACTIVE_TAGS, ROLE, SUBTREE_TAG,
)
from .errors import TreeFileError, XMLTreeError
from .execution import is_reactive
from .files import tree_from_dict, tree_to_dict
from .guided import with_article
from .model import IdSource, Kind, Mode, Node, Role, Tree
from .registry import SkillRegistry
from .safe_xml import parse_xml, show as _show
from .validate import MAX_DEPTH, MAX_NODES

__all__ = ["from_xml"]

# BT.CPP runs these scripts around a node; BTUF cannot, so a file using one is refused.
SCRIPT_ATTRIBUTES = frozenset(
    {"_skipIf", "_failureIf", "_successIf", "_while", "_onSuccess", "_onFailure", "_post", "_onHalted"}
)
# tag -> (kind, reactive)
_CONTROLS = {tag: (kind, False) for kind, tag in MEMORY_TAGS.items()}
_CONTROLS |= {tag: (kind, True) for kind, tag in REACTIVE_TAGS.items()}
_KNOWN = [*_CONTROLS, PARALLEL_TAG, INVERTER_TAG, SUBTREE_TAG, ALWAYS_SUCCESS, ALWAYS_FAILURE]
_EXPLICIT = {"Action": "action", "Condition": "condition", "Control": "control", "Decorator": "decorator"}
_SYNONYMS = {"Selector": "Fallback", "ReactiveSelector": "ReactiveFallback", "SequenceStar": "Sequence"}


def _int(value: str | None) -> int | None:
    try:
        return int(value) if value is not None else None
    except ValueError:
        return None


# -- XML elements -> model ------------------------------------------------------------


class _Reader:
    """Turns the chosen `<BehaviorTree>` into model nodes; one instance per import."""

    def __init__(self, registry: SkillRegistry, trees: dict[str, ET.Element], lines: dict[int, int], source: str,
                 own: bool, ids: IdSource) -> None:
        self.registry, self.trees, self.lines, self.source = registry, trees, lines, source
        self.own, self.ids, self.count = own, ids, 0

    def fail(self, element: ET.Element | None, path: str, problem: str, suggestions: tuple[str, ...] = ()) -> XMLTreeError:
        """The error for `problem` at `path`; the message shortens a deep path to keep one short line."""
        line = self.lines.get(id(element)) if element is not None else None
        parts = path.split("/")
        shown = "/".join(parts[:2] + ["…"] + parts[-4:]) if len(parts) > 8 else path
        where = f" (line {line})" if line else ""
        return XMLTreeError(f"{self.source}, at {shown}{where}: {problem}", path, suggestions)

    def node(self, element: ET.Element, parent: str, depth: int, inlining: tuple[str, ...]) -> Node:
        explicit = _EXPLICIT.get(element.tag)
        shown = element.get("name") or (element.get("ID") if explicit or element.tag == SUBTREE_TAG else None)
        path = f"{parent}/{element.tag}" + (f"[{_show(shown)}]" if shown else "")
        self.count += 1
        if self.count > MAX_NODES:
            raise self.fail(element, path, f"the tree has more than {MAX_NODES} nodes (each use of a SubTree counts).")
        if depth > MAX_DEPTH:
            raise self.fail(element, path, f"the tree is nested more than {MAX_DEPTH} levels deep (SubTrees included).")
        type_name = element.get("ID", "") if explicit or element.tag == SUBTREE_TAG else element.tag
        if (explicit or element.tag == SUBTREE_TAG) and not type_name:
            raise self.fail(element, path, f"<{element.tag}> needs an ID attribute naming its node type.")
        if element.tag == SUBTREE_TAG:
            return self.subtree(element, type_name, path, depth, inlining)
        kids = list(element)
        if type_name in self.registry:
            return self.leaf(element, type_name, explicit, kids, path)
        if type_name in _CONTROLS or type_name in (PARALLEL_TAG, INVERTER_TAG):
            wanted = "decorator" if type_name == INVERTER_TAG else "control"
            if explicit not in (None, wanted):
                raise self.fail(element, path, f"{type_name} is a {wanted} node, not {with_article(explicit or '')}.")
            return self.composite(element, type_name, kids, path, depth, inlining)
        if type_name in (ALWAYS_SUCCESS, ALWAYS_FAILURE) and explicit in (None, "action"):
            return self.empty(element, type_name, kids, path)
        raise self.unknown(element, type_name, path)

    def unknown(self, element: ET.Element, type_name: str, path: str) -> XMLTreeError:
        suggestion = _SYNONYMS.get(type_name)
        if suggestion is None:
            choices = _KNOWN + [spec.id for spec in self.registry]
            found = process.extractOne(type_name, choices, scorer=fuzz.WRatio, processor=str.lower, score_cutoff=80)
            suggestion = found[0] if found else None
        if suggestion is None:
            said = self.registry.suggest(type_name, limit=1)
            suggestion = said[0] if said else None
        hint = f" Did you mean {suggestion}?" if suggestion else ""
        if type_name in BTCPP_BUILTINS:
            problem = f"BTUF cannot run BehaviorTree.CPP's {type_name} nodes."
        else:
            problem = f"BTUF knows no node type {_show(type_name)}."
        others = sorted(self.unknown_types() - {type_name})
        also = f" The file also uses {', '.join(_show(t) for t in others[:5])}." if others else ""
        known = " BTUF knows " + ", ".join(_KNOWN) + " and the skills of its manifest (btuf skills)."
        suggestions = (suggestion,) if suggestion else ()
        return self.fail(element, path, problem + hint + also + ("" if hint else known), suggestions)

    def unknown_types(self) -> set[str]:
        """Every node type in the file that BTUF cannot read, so one refusal names them all."""
        found: set[str] = set()
        for tree in self.trees.values():
            for element in tree.iter():
                if element is tree:
                    continue
                explicit = element.tag in _EXPLICIT or element.tag == SUBTREE_TAG
                type_name = element.get("ID", "") if explicit else element.tag
                if element.tag != SUBTREE_TAG and type_name not in self.registry and type_name not in _KNOWN:
                    found.add(type_name)
        return found

    def attributes(self, element: ET.Element, type_name: str, path: str, ports: frozenset[str] = frozenset(),
                   any_port: bool = False) -> None:
        for key in element.attrib:
            if key == "name" or (key == "ID" and (element.tag in _EXPLICIT or element.tag == SUBTREE_TAG)):
                continue
            if key in SCRIPT_ATTRIBUTES:
                raise self.fail(element, path, f"it uses BehaviorTree.CPP's script attribute {key}, which BTUF cannot run.")
            if key.startswith("_btuf_"):
                if self.own and key not in NODE_ATTRIBUTES:
                    raise self.fail(element, path, f"BTUF does not know the attribute {_show(key)} (from a newer BTUF?).")
                continue
            if key.startswith("_") or any_port or key in ports:
                continue  # _description, _uid, _autoremap...: bookkeeping, no behaviour
            raise self.fail(element, path, f"{type_name} has no port '{_show(key)}' (BTUF's nodes take no ports).")

    def identity(self, element: ET.Element, path: str) -> tuple[str, Role | None]:
        node_id = element.get(ID) if self.own else None
        role = element.get(ROLE) if self.own else None
        try:
            return node_id or self.ids.new(), Role(role) if role is not None else None
        except ValueError:
            roles = ", ".join(r.value for r in Role)
            raise self.fail(element, path, f"'{_show(role or '')}' is not a BTUF role ({roles}).") from None

    def leaf(self, element: ET.Element, skill: str, explicit: str | None, kids: list[ET.Element], path: str) -> Node:
        spec = self.registry.spec(skill)
        if explicit is not None and explicit != spec.kind.value:
            problem = f"{skill} is {with_article(spec.kind.value)} in BTUF's skills, not {with_article(explicit)}."
            raise self.fail(element, path, problem)
        self.attributes(element, skill, path)
        if kids:
            raise self.fail(element, path, f"{skill} is a skill and cannot hold other nodes.")
        node_id, role = self.identity(element, path)
        label = element.get(LABEL, "") if self.own else ""
        return Node(node_id, Kind(spec.kind.value), skill=skill, label=label, role=role)

    def composite(self, element: ET.Element, tag: str, kids: list[ET.Element], path: str, depth: int,
                  inlining: tuple[str, ...]) -> Node:
        parallel = tag == PARALLEL_TAG
        self.attributes(element, tag, path, frozenset({"success_count", "failure_count"}) if parallel else frozenset())
        if not kids:
            raise self.fail(element, path, f"a {tag} needs at least one child.")
        if tag == INVERTER_TAG and len(kids) != 1:
            raise self.fail(element, path, f"an Inverter holds exactly one node, not {len(kids)}.")
        node_id, role = self.identity(element, path)
        children = tuple(self.node(kid, path, depth + 1, inlining) for kid in kids)
        label = element.get("name", "")
        if tag == INVERTER_TAG:
            return Node(node_id, Kind.INVERTER, label=label, role=role, children=children)
        if parallel:
            policy = self.policy(element, len(children), path)
            return Node(node_id, Kind.PARALLEL, label=label, role=role, children=children, policy=policy)
        kind, reactive = _CONTROLS[tag]
        node = Node(node_id, kind, label=label, role=role, children=children)
        self.memory(element, node, tag, reactive, path)
        return node

    def memory(self, element: ET.Element, node: Node, tag: str, reactive: bool, path: str) -> None:
        """Refuse a composite BTUF would run with other memory, where that could show."""
        if is_reactive(node) == reactive or not any(_can_run(c) for c in node.children[1:]):
            return
        if reactive:
            other = MEMORY_TAGS[node.kind]
            problem = (f"BTUF runs a {node.kind} with actions before its last child with memory, as {other} does, "
                       f"so it would not re-tick them as this {tag} does. Write {other} here.")
        else:
            other = REACTIVE_TAGS[node.kind]
            problem = (f"BTUF re-checks the conditions before the last child of a {node.kind} on every tick, "
                       f"as {other} does, so this {tag} would run differently. Write {other} here.")
        raise self.fail(element, path, problem)

    def policy(self, element: ET.Element, count: int, path: str) -> str:
        success, failure = _int(element.get("success_count", "-1")), _int(element.get("failure_count", "1"))
        if success is None or failure is None:
            raise self.fail(element, path, "success_count and failure_count must be whole numbers.")
        if failure != 1:
            problem = f"BTUF's parallels fail as soon as one child fails, so failure_count must be 1, not {failure}."
            raise self.fail(element, path, problem)
        if success == -1 or (success == count and count > 1):
            return "all"
        if success == 1:
            return "one"
        problem = f"BTUF's parallels succeed when all children do (success_count -1) or one does (1), not {success}."
        raise self.fail(element, path, problem)

    def empty(self, element: ET.Element, tag: str, kids: list[ET.Element], path: str) -> Node:
        """AlwaysSuccess / AlwaysFailure: BTUF's empty composites, or a foreign file's constant leaf."""
        self.attributes(element, tag, path)
        if kids:
            raise self.fail(element, path, f"{tag} cannot hold other nodes.")
        default = "sequence" if tag == ALWAYS_SUCCESS else "fallback"
        kind_name = element.get(KIND, default) if self.own else default
        allowed = ("sequence", "parallel") if tag == ALWAYS_SUCCESS else ("fallback",)
        if kind_name not in allowed:
            raise self.fail(element, path, f"{tag} stands for an empty {' or '.join(allowed)}, not {_show(kind_name)}.")
        kind = Kind(kind_name)
        policy = (element.get(POLICY, "all") if self.own else "all") if kind is Kind.PARALLEL else None
        node_id, role = self.identity(element, path)
        return Node(node_id, kind, label=element.get("name", ""), role=role, policy=policy)

    def subtree(self, element: ET.Element, tree: str, path: str, depth: int, inlining: tuple[str, ...]) -> Node:
        self.attributes(element, SUBTREE_TAG, path, any_port=True)  # remappings are inert: no skill has ports
        if list(element):
            raise self.fail(element, path, "a SubTree cannot hold other nodes.")
        if tree in inlining:
            loop = " -> ".join(_show(t) for t in inlining + (tree,))
            raise self.fail(element, path, f"the SubTree {_show(tree)} uses itself ({loop}).")
        body = self.trees.get(tree)
        self.count -= 1  # the SubTree element becomes its tree's root, not a node of its own
        if body is None:
            found = process.extractOne(tree, list(self.trees), scorer=fuzz.WRatio, score_cutoff=80)
            hint = f" Did you mean {found[0]}?" if found else ""
            raise self.fail(element, path, f"the file holds no <BehaviorTree ID=\"{_show(tree)}\">.{hint}")
        return self.node(_only_child(body, self, path), path, depth, inlining + (tree,))


def _can_run(node: Node) -> bool:
    """Can this subtree be RUNNING? Only actions run; conditions answer at once."""
    return any(n.kind is Kind.ACTION for n in node.walk())


def _only_child(tree: ET.Element, reader: _Reader, path: str) -> ET.Element:
    kids = list(tree)
    if len(kids) != 1:
        raise reader.fail(tree, path, f"a <BehaviorTree> holds exactly one root node, not {len(kids)}.")
    return kids[0]


# -- the document -------------------------------------------------------------------


def _trees(document: ET.Element, registry: SkillRegistry, source: str) -> tuple[dict[str, ET.Element], str]:
    """The file's trees by ID and the one to import; checks <root> and <TreeNodesModel>."""
    if document.tag != "root":
        top = _show(document.tag)
        raise XMLTreeError(f"{source} is not BehaviorTree.CPP XML: its top element is <{top}>, not <root>.")
    version = document.get("BTCPP_format")
    if version is None:
        raise XMLTreeError(f"{source} has no BTCPP_format=\"4\" on <root>; BTUF reads BehaviorTree.CPP v4 XML only.")
    if version != BTCPP_FORMAT:
        raise XMLTreeError(f"{source} is BehaviorTree.CPP format {_show(version)}; BTUF reads format 4 only.")
    trees: dict[str, ET.Element] = {}
    models = 0
    for child in document:
        if child.tag == "BehaviorTree":
            tree = child.get("ID")
            if not tree:
                raise XMLTreeError(f"{source}: a <BehaviorTree> has no ID.")
            if tree in trees:
                raise XMLTreeError(f"{source} holds two trees with the ID {_show(tree)}.")
            trees[tree] = child
        elif child.tag == "TreeNodesModel":
            models += 1
            if models > 1:
                raise XMLTreeError(f"{source} holds more than one <TreeNodesModel>.")
            _check_models(child, registry, source)
        elif child.tag == "include":
            raise XMLTreeError(f"{source} includes another file (<include>); BTUF imports one self-contained file.")
        else:
            raise XMLTreeError(
                f"{source} holds <{_show(child.tag)}> under <root>, where BT.CPP expects <BehaviorTree> and <TreeNodesModel>."
            )
    if not trees:
        raise XMLTreeError(f"{source} holds no <BehaviorTree>.")
    main = document.get("main_tree_to_execute")
    if main is None:
        if len(trees) > 1:
            listed = ", ".join(_show(t) for t in trees)
            raise XMLTreeError(f"{source} holds {len(trees)} trees ({listed}) but names none in main_tree_to_execute.")
        main = next(iter(trees))
    if main not in trees:
        raise XMLTreeError(f"{source} names {_show(main)} in main_tree_to_execute, but holds no tree with that ID.")
    return trees, main


def _check_models(model: ET.Element, registry: SkillRegistry, source: str) -> None:
    """A model entry for one of our skills must agree with the manifest on its kind."""
    for entry in model:
        skill = entry.get("ID", "")
        if skill in registry and entry.tag in ("Action", "Condition", "Control", "Decorator"):
            kind = registry.spec(skill).kind.value
            if entry.tag.lower() != kind:
                raise XMLTreeError(
                    f"{source}: the <TreeNodesModel> declares {skill} as {with_article(entry.tag.lower())}, "
                    f"but in BTUF's skills it is {with_article(kind)}."
                )


def _tree_header(element: ET.Element, source: str) -> tuple[str, Mode, int]:
    """Name, mode and next id from a BTUF export's <BehaviorTree> attributes."""
    version = _int(element.get(FORMAT))
    if version is None or version < 1:
        raise XMLTreeError(f"{source}: {FORMAT} must be a format number, not '{_show(element.get(FORMAT) or '')}'.")
    if version > BTUF_XML_FORMAT:
        raise XMLTreeError(
            f"{source} was written by a newer BTUF (format {version}); this one reads format {BTUF_XML_FORMAT}."
        )
    try:
        mode = Mode(element.get(MODE, Mode.GUIDED.value))
    except ValueError:
        shown = _show(element.get(MODE) or "")
        raise XMLTreeError(f"{source}: {MODE} must be 'guided' or 'expert', not '{shown}'.") from None
    next_id = _int(element.get(NEXT_ID, "1"))
    if next_id is None or next_id < 1:
        raise XMLTreeError(f"{source}: {NEXT_ID} must be a positive whole number.")
    return element.get(NAME) or element.get("ID", ""), mode, next_id


def from_xml(
    text: str | bytes, registry: SkillRegistry, name: str | None = None, *, source: str = "The XML file"
) -> Tree:
    """Read BT.CPP v4 XML (BTUF's own export, Groot2's or BT.CPP's) into a validated tree.

    `name` renames the tree (`btuf import FILE --as NAME`); `source` names
    the file in messages. Raises only `XMLTreeError`; nothing is half-read.
    """
    document, lines = parse_xml(text, source, max_bytes=MAX_XML_BYTES, max_depth=MAX_XML_DEPTH)
    trees, main = _trees(document, registry, source)
    element = trees[main]
    own = FORMAT in element.attrib
    if own:
        tree_name, mode, next_id = _tree_header(element, source)
    else:
        tree_name, mode, next_id = main, Mode.EXPERT, 1
    reader = _Reader(registry, trees, lines, source, own, IdSource(next_id))
    root = reader.node(_only_child(element, reader, main), main, 1, (main,))
    tree = Tree(name=tree_name, root=root, mode=mode, next_id=max(next_id, reader.ids.next_id))
    try:
        tree = tree_from_dict(tree_to_dict(tree), registry, source)  # schema and check_tree, as for YAML files
    except TreeFileError as exc:
        raise XMLTreeError(exc.message) from None
    return tree.renamed(name) if name and name != tree.name else tree
