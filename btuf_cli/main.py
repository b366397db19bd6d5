"""The `btuf` command: builds core objects, calls them, turns errors into messages.

No traceback reaches a user: BTUF errors print their message (exit 1), and an
unexpected error prints one line and leaves the details in a file (exit 70).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import traceback
from pathlib import Path
from typing import Callable, Sequence

from btuf import BTUFError, __version__, files, render, text_tree

EXIT_OK, EXIT_ERROR, EXIT_INTERNAL = 0, 1, 70


def _registry():
    from skills import load_registry

    return load_registry()


def cmd_check(args: argparse.Namespace) -> int:
    """Validate a tree file against the schema, the base structure and the skills."""
    registry = _registry()
    tree = files.load(args.tree, registry)
    if args.json:
        print(json.dumps({"file": args.tree, "ok": True, "name": tree.name, "mode": tree.mode.value, "tbtn": tree.tbtn}))
    else:
        print(f"{args.tree}: OK — '{tree.name}', {tree.mode.value} tree, {tree.tbtn} nodes.")
    return EXIT_OK


def cmd_show(args: argparse.Namespace) -> int:
    """Print a tree as text and, with --picture, draw it."""
    registry = _registry()
    tree = files.load(args.tree, registry)
    print(text_tree(tree, registry))
    if args.picture:
        _report_picture(render(tree, args.picture, registry))
    return EXIT_OK


def _report_picture(picture) -> None:
    if picture.image is not None:
        print(f"Picture: {picture.image}")
    else:
        print(f"Graph description: {picture.dot}")
    if picture.note:
        print(picture.note)


def cmd_demo(args: argparse.Namespace) -> int:
    """Build the thesis's pick-inspect-place tree with the obstacle branch, edit by edit."""
    from btuf import AddAction, AddChain, AddCondition, Before, History, Named, new_tree

    registry = _registry()
    out = Path(args.out)
    history = History(new_tree("pick inspect place"))
    phrases = [
        ("the task is done when the object is placed on the table", [AddCondition("ObjectPlacedOnTable")]),
        ("add free arm, reach object, grasp object, lift object, inspect object and place object", [
            AddAction(s) for s in (
                "FreeArmFromUnderneathTable", "ReachObjectWithArm", "GraspObjectWithGripper",
                "LiftObjectFromTableWithArm", "InspectObjectWhileLiftedFromTable", "PlaceObjectOnTable",
            )
        ]),
        ("check if obstacle removed, otherwise remove obstacle (before reach object)", [
            AddChain("ObstacleRemoved", ("RemoveObstacleWithGripper",), at=Before(Named("ReachObjectWithArm")))
        ]),
    ]
    print("Building the thesis's pick-inspect-place task with the obstacle branch (DESIGN.md §2).")
    print("The phrases are applied through the edit API; the spoken dialogue arrives with the dialogue work.\n")
    for phrase, edits in phrases:
        result = history.apply(edits, registry, label=phrase)
        print(f"> {phrase}")
        for message in result.messages:
            print(f"  {message}")
    tree = history.current
    print()
    print(text_tree(tree, registry))
    print(f"\nTBTN: {tree.tbtn} nodes (the thesis's solution: 17). Edits: {history.undo_depth} phrases.")
    saved = files.save(tree, out / "pick_inspect_place_obstacle.yaml")
    print(f"Tree file: {saved}")
    _report_picture(render(tree, out / "pick_inspect_place_obstacle.png", registry))
    return EXIT_OK


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="btuf",
        description="BTUF teaches a robot arm a task through short phrases that edit a behaviour tree.",
        epilog="Run 'btuf COMMAND --help' for the options of one command.",
    )
    parser.add_argument("--version", action="version", version=f"btuf {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")

    check = commands.add_parser("check", help="validate a tree file", description=cmd_check.__doc__)
    check.add_argument("tree", help="a .yaml or .json tree file")
    check.add_argument("--json", action="store_true", help="print the result as JSON")
    check.set_defaults(func=cmd_check)

    show = commands.add_parser("show", help="print a tree and draw it", description=cmd_show.__doc__)
    show.add_argument("tree", help="a .yaml or .json tree file")
    show.add_argument("--picture", metavar="FILE", help="also draw it to FILE (.png or .svg)")
    show.set_defaults(func=cmd_show)

    demo = commands.add_parser("demo", help="build the thesis's example tree and draw it", description=cmd_demo.__doc__)
    demo.add_argument("--out", default="out/demo", help="folder for the tree file and picture (default: out/demo)")
    demo.set_defaults(func=cmd_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    func: Callable[[argparse.Namespace], int] | None = getattr(args, "func", None)
    if func is None:
        parser.print_help()
        return EXIT_OK
    try:
        return func(args)
    except BTUFError as exc:
        print(f"btuf: {exc.message}", file=sys.stderr)
        return EXIT_ERROR
    except KeyboardInterrupt:
        print("btuf: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # never a traceback for the user; keep it for a bug report
        log = Path(tempfile.gettempdir()) / "btuf-last-error.txt"
        try:
            log.write_text(traceback.format_exc(), encoding="utf-8")
            where = f" (details in {log})"
        except OSError:
            where = ""
        print(f"btuf: something went wrong inside BTUF: {exc}{where}", file=sys.stderr)
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
