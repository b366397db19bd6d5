"""The `btuf` command: builds core objects, calls them, turns errors into messages.

No traceback reaches a user: BTUF errors print their message (exit 1), and an
unexpected error prints one line and leaves the details in a file (exit 70).
"""

from __future__ import annotations

import argparse
import json
import os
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


EXIT_RUN_FAILED = 2


def _report_json(report) -> dict:
    data = report.to_json()
    data.pop("statuses", None)  # node-by-node colours are for pictures, not for tools
    return data


def _account(tree, registry, report) -> str:
    """A readable account of one run: each step that ran, then the outcome."""
    from btuf.guided import addresses

    names = addresses(tree)
    marks = {"success": "done", "failure": "FAILED", "running": "interrupted"}
    lines = []
    for node in tree.nodes():
        status = report.statuses.get(node.id)
        if node.is_leaf and node.kind.value == "action" and status in marks:
            lines.append(f"  {names.get(node.id, node.id):<12} {registry.name(node.skill):<26} {marks[status]}")
    if report.outcome == "success":
        verdict = "The task succeeded" + ("" if report.behaviour in (None, "main") else f" (through {report.behaviour})") + "."
    elif report.outcome == "stopped":
        verdict = "Stopped."
    else:
        verdict = f"The task failed at {report.failed_node or 'a step'}: {report.reason}"
    lines.append(f"{verdict} {report.ticks} ticks, {report.sim_seconds:.1f} s simulated in {report.wall_seconds:.2f} s, "
                 f"{report.collisions} collision{'s' if report.collisions != 1 else ''}.")
    return "\n".join(lines)


def cmd_run(args: argparse.Namespace) -> int:
    """Run a tree on the simulated arm and report what the behaviour did."""
    from btuf import Runner
    from skills.world import SimWorld

    registry = _registry()
    tree = files.load(args.tree, registry)
    if args.runs < 1:
        raise BTUFError("--runs must be at least 1")
    reports = []
    world = SimWorld(args.scenario, seed=args.seed, gui=args.gui)  # one world, kept between runs
    try:
        for number in range(1, args.runs + 1):
            runner = Runner(tree, registry, context=world, world=world)
            try:
                report = runner.run()
            except KeyboardInterrupt:  # Ctrl-C is "stop": the arm freezes, the report says so
                runner.stop()
                report = runner.run()
            reports.append(report)
            if not args.json:
                print(f"Run {number} of {args.runs} in the '{args.scenario}' scenario (seed {args.seed}):" if args.runs > 1
                      else f"Run in the '{args.scenario}' scenario (seed {args.seed}):")
                print(_account(tree, registry, report))
                if args.picture is not False:
                    out = Path(args.picture or f"out/run/{Path(args.tree).stem}-{number}.png")
                    _report_picture(render(tree, out, registry, statuses=report.statuses))
            if report.outcome == "stopped":
                break
    finally:
        world.close()
    if args.json:
        data = [_report_json(r) for r in reports]
        print(json.dumps(data if args.runs > 1 else data[0]))
    return EXIT_OK if all(r.outcome == "success" for r in reports) else EXIT_RUN_FAILED


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="btuf",
        description=(
            "BTUF teaches a robot arm a task through short phrases that edit a behaviour tree. "
            "Start with 'btuf chat' and type what the robot should do, or 'btuf demo' to watch the thesis's task taught."
        ),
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

    run = commands.add_parser("run", help="run a tree on the simulated arm", description=cmd_run.__doc__,
                              epilog="Exit status: 0 when every run succeeded, 2 when one failed or was stopped, 1 on bad input.")
    run.add_argument("tree", help="a .yaml or .json tree file")
    run.add_argument("--scenario", choices=("base", "obstacle"), default="base", help="the scene (default: base)")
    run.add_argument("--runs", type=int, default=1, help="run it N times; the world is kept between runs")
    run.add_argument("--seed", type=int, default=0, help="varies where the object and obstacle stand (default: 0)")
    run.add_argument("--gui", action="store_true", help="show the arm in a window, in real time")
    run.add_argument("--json", action="store_true", help="print the run report as JSON (a list when --runs > 1)")
    run.add_argument("--picture", nargs="?", const=None, default=None, metavar="FILE",
                     help="where to draw the tree coloured by the run (default: out/run/TREE-N.png)")
    run.add_argument("--no-picture", dest="picture", action="store_const", const=False, help="do not draw the tree")
    run.set_defaults(func=cmd_run)

    from . import talk

    talk.add_commands(commands)
    talk.add_grammar(commands)
    talk.add_transcribe(commands)
    talk.add_demo(commands)
    from .enrol import add_enrol

    add_enrol(commands)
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
    except BrokenPipeError:  # the reader went away (`btuf grammar | head`): nothing more to say
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK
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
