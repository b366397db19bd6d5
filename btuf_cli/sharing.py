"""`btuf export` and `btuf import`: a tree out to BehaviorTree.CPP or a bundle, and back into the store.

Export reads a tree file or a saved name and writes BT.CPP v4 XML
(`btuf.btcpp.to_xml`) or a bundle (`btuf.bundle.make_bundle`). Import reads
either, by its first bytes: XML through `from_xml`, a bundle through
`read_bundle_file`, both of which refuse a whole file with one message.
Nothing reaches the store before every check passed and every question was
answered: a bundle's warnings and a name already saved are asked about in a
terminal, and refused without `--force` when nobody can answer.
"""

from __future__ import annotations

import argparse
import os
import stat
import sys
from pathlib import Path
from typing import Callable

from btuf import BTUFError, files, from_xml, make_bundle, read_bundle_file, to_xml, write_regular_file
from btuf.bundle import Provenance
from btuf.btcpp import MAX_XML_BYTES
from btuf.model import Tree
from btuf.registry import SkillRegistry

from .common import EXIT_OK, add_store_option, registry, store

__all__ = ["cmd_export", "cmd_import", "load_tree", "read_import", "export_text", "add_commands"]

Ask = Callable[[str], bool]


def load_tree(what: str, trees, skills: SkillRegistry) -> Tree:
    """A tree file when `what` names one, else the saved tree of that name."""
    path = Path(what)
    if path.suffix.lower() in (".yaml", ".yml", ".json") or os.path.lexists(path):
        return files.load(path, skills)
    return trees.load(what, skills)


def export_text(tree: Tree, skills: SkillRegistry, fmt: str, session: str | None = None) -> str:
    """The tree as BT.CPP XML (`fmt="btcpp"`) or as a bundle (`"bundle"`, YAML)."""
    if fmt == "btcpp":
        return to_xml(tree, skills)
    return make_bundle(tree, skills, Provenance.now(session))


def _write(text: str, out: str | None) -> None:
    if out is None or out == "-":
        sys.stdout.write(text if text.endswith("\n") else text + "\n")
        return
    write_regular_file(out, text.encode("utf-8"))
    print(f"Wrote {out}.", file=sys.stderr)


def cmd_export(args: argparse.Namespace) -> int:
    """Write a tree (a file or a saved name) as BehaviorTree.CPP v4 XML, or as a bundle to share."""
    skills = registry()
    tree = load_tree(args.tree, store(args.store), skills)
    if args.bundle:
        _write(export_text(tree, skills, "bundle"), args.bundle)
    else:
        _write(export_text(tree, skills, "btcpp"), args.output)
    return EXIT_OK


def _looks_like_xml(path: Path) -> bool:
    if path.suffix.lower() == ".xml":
        return True
    try:
        with open(path, "rb") as handle:
            head = handle.read(64).lstrip(b"\xef\xbb\xbf \t\r\n")
    except OSError:
        return False
    return head.startswith(b"<")


def _read_xml(path: Path, skills: SkillRegistry, name: str | None) -> Tree:
    try:
        if not stat.S_ISREG(path.stat().st_mode):  # before opening: a FIFO would block the open
            raise BTUFError(f"{path} is not a regular file.")
        with open(path, "rb") as handle:
            raw = handle.read(MAX_XML_BYTES + 1)  # from_xml refuses the one byte too many
    except FileNotFoundError:
        raise BTUFError(f"There is no file {path}.") from None
    except OSError as exc:
        raise BTUFError(f"{path} cannot be read: {exc.strerror}.") from None
    return from_xml(raw, skills, name, source=str(path))


def read_import(path: str | Path, skills: SkillRegistry, name: str | None = None) -> tuple[Tree, tuple[str, ...]]:
    """The tree in an XML file or a bundle, checked, with the warnings to ask about (none for XML)."""
    path = Path(path)
    if _looks_like_xml(path):
        return _read_xml(path, skills, name), ()
    bundle = read_bundle_file(path, skills)
    tree = bundle.tree.renamed(name) if name else bundle.tree
    return tree, bundle.warnings


def _terminal_ask(question: str) -> bool:
    try:
        answer = input(f"{question} [y/N] ")
    except EOFError:
        return False
    return answer.strip().lower() in ("y", "yes")


def _interactive() -> bool:
    return sys.stdin.isatty() and sys.stdout.isatty()


def import_tree(path: str | Path, trees, skills: SkillRegistry, *, name: str | None = None, force: bool = False,
                ask: Ask | None = None) -> Path:
    """Check the file, ask what must be asked (`ask` None: refuse unless `force`), then save; the saved path."""
    tree, warnings = read_import(path, skills, name)

    def agreed(question: str, refusal: str) -> bool:
        if force:
            return True
        if ask is None:
            raise BTUFError(refusal)
        return ask(question)

    for warning in warnings:
        if not agreed(f"{warning} Import it anyway?", f"{warning} Nothing was imported; give --force to import it anyway."):
            raise BTUFError("Nothing was imported.")
    taken = trees.taken(tree.name)
    if taken is not None and not agreed(f"A tree called '{taken.existing}' is already saved ({taken.path}). Replace it?",
                                        f"{taken.message.removesuffix(' Replace it, or choose another name.')} "
                                        "Nothing was imported: give --as NAME for another name, or --force to replace it."):
        raise BTUFError("Nothing was imported.")
    return trees.save(tree, tree.name, replace=taken is not None)


def cmd_import(args: argparse.Namespace) -> int:
    """Import a BehaviorTree.CPP XML file or a bundle into the saved trees, after checking all of it."""
    skills = registry()
    trees = store(args.store)
    saved = import_tree(args.file, trees, skills, name=args.name, force=args.force,
                        ask=_terminal_ask if _interactive() else None)
    print(f"Imported '{files.load(saved, skills).name}' ({saved}).")
    return EXIT_OK


def add_commands(commands) -> None:
    export = commands.add_parser("export", help="write a tree as BehaviorTree.CPP XML or as a bundle",
                                 description=cmd_export.__doc__)
    export.add_argument("tree", metavar="TREE|NAME", help="a tree file, or the name of a saved tree")
    export.add_argument("--format", choices=("btcpp",), default="btcpp",
                        help="btcpp: BehaviorTree.CPP v4 XML, which Groot2 opens (the default)")
    export.add_argument("-o", "--output", metavar="FILE", help="write to FILE (default: print it)")
    export.add_argument("--bundle", metavar="FILE", help="write a bundle to share instead: the tree, its skills, provenance")
    add_store_option(export)
    export.set_defaults(func=cmd_export)

    imp = commands.add_parser("import", help="save a BehaviorTree.CPP XML file or a bundle as a named tree",
                              description=cmd_import.__doc__,
                              epilog="Nothing is stored unless the whole file passes every check.")
    imp.add_argument("file", metavar="FILE", help="a .xml file (BehaviorTree.CPP v4, Groot2) or a bundle")
    imp.add_argument("--as", dest="name", metavar="NAME", help="save it under NAME instead of its own name")
    imp.add_argument("--force", action="store_true",
                     help="do not ask: import despite a bundle's warnings, and replace a saved tree of that name")
    add_store_option(imp)
    imp.set_defaults(func=cmd_import)
