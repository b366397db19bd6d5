"""`btuf check`, `show` and `run`: what a tree file is, what it looks like, and what it does on the arm."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from btuf import BTUFError, files, printable, text_tree, tree_warnings

from .common import EXIT_FAILED, EXIT_OK, add_world_options, draw, registry, report_json, report_picture
from .live import add_view_options


def cmd_check(args: argparse.Namespace) -> int:
    """Validate a tree file against the schema, the base structure and the skills; warn about what does nothing."""
    skills = registry()
    tree = files.load(args.tree, skills)
    with _StartingWorld(args.scenario, args.seed) as world:
        warnings = [printable(w) for w in tree_warnings(tree, skills, holds_at_start=world.holds)]
    name = printable(tree.name)
    if args.json:
        print(json.dumps({"file": args.tree, "ok": True, "name": name, "mode": tree.mode.value, "tbtn": tree.tbtn,
                          "warnings": warnings}))
    else:
        print(f"{args.tree}: OK — '{name}', {tree.mode.value} tree, {tree.tbtn} nodes.")
        for warning in warnings:
            print(f"warning: {warning}")
    return EXIT_OK


class _StartingWorld:
    """The scenario's world as a run would start in it, opened only if a goal needs checking."""

    def __init__(self, scenario: str, seed: int) -> None:
        self.scenario, self.seed, self._world = scenario, seed, None

    def holds(self, condition: str) -> bool:
        from skills.facts import fact

        if self._world is None:
            from skills.world import SimWorld

            self._world = SimWorld(self.scenario, seed=self.seed)
        try:
            return fact(self._world, condition).holds
        except KeyError:  # a condition with no predicate here (a plugin's): not known to hold
            return False

    def __enter__(self) -> "_StartingWorld":
        return self

    def __exit__(self, *exc: object) -> None:
        if self._world is not None:
            self._world.close()


def cmd_show(args: argparse.Namespace) -> int:
    """Print a tree as text and, with --picture, draw it."""
    skills = registry()
    tree = files.load(args.tree, skills)
    print(text_tree(tree, skills))
    if args.picture:
        report_picture(draw(tree, args.picture, skills))
    return EXIT_OK


def _account(tree, skills, report) -> str:
    """A readable account of one run: each step that ran, then the outcome."""
    from btuf.guided import addresses
    from btuf.pictures import shown_statuses

    names = addresses(tree)
    marks = {"success": "done", "failure": "FAILED", "running": "interrupted"}
    statuses = shown_statuses(tree, report.statuses, report.outcome)  # halted because the goal came true: done
    lines = []
    for node in tree.nodes():
        status = statuses.get(node.id)
        if node.is_leaf and node.kind.value == "action" and status in marks:
            lines.append(f"  {names.get(node.id, node.id):<12} {skills.name(node.skill):<26} {marks[status]}")
    if report.outcome == "success":
        verdict = "The task succeeded" + ("" if report.behaviour in (None, "main") else f" (through {report.behaviour})") + "."
    elif report.outcome == "stopped":
        verdict = "Stopped."
    else:
        verdict = f"The task failed at {report.failed_node or 'a step'}: {report.reason}"
    lines.append(f"{verdict} {report.ticks} ticks, {report.sim_seconds:.1f} s simulated in {report.wall_seconds:.2f} s, "
                 f"{report.collisions} collision{'s' if report.collisions != 1 else ''}.")
    if report.fresh_outcome == "success":
        lines.append("From the scenario's start (a second, headless world), the task also succeeds.")
    elif report.fresh_outcome == "failure":
        lines.append(f"From the scenario's start (a second, headless world), it fails at "
                     f"{report.fresh_failed_node or 'a step'}: {report.fresh_reason}")
    return "\n".join(lines)


def _from_start(tree, skills, args):
    """The tree run once from the scenario's start in a second headless world (`--fresh`), or None when it stopped."""
    from dialogue.runs import FreshCheck
    from dialogue.session import world_factory

    check = FreshCheck(world_factory(args.scenario, args.seed, False), skills)
    try:
        report = check.start(tree).result()
    finally:
        check.close()
    return report if report.outcome in ("success", "failure") else None


def cmd_run(args: argparse.Namespace) -> int:
    """Run a tree on the simulated arm and report what the behaviour did."""
    from btuf import Runner
    from dialogue.observer import Observers
    from skills.world import SimWorld

    from .live import LiveView, RunVideo, SceneCamera, announce_view, wait_for_enter

    skills = registry()
    tree = files.load(args.tree, skills)
    if args.runs < 1:
        raise BTUFError("--runs must be at least 1")
    reports = []
    camera = SceneCamera()
    video = RunVideo(args.video, camera=camera) if args.video else None
    live = LiveView(skills, paced=not args.fast, camera=camera, title=tree.name).start() if args.view else None
    watch = Observers(live, video)
    from_start = None  # --fresh: the tree's run from the scenario's start (the same for every run: same seed)
    world = SimWorld(args.scenario, seed=args.seed, gui=args.gui)  # one world, kept between runs
    try:
        if live is not None:
            live.tree_changed(tree)
            live.show_world(world)
            announce_view(live, sys.stderr if args.json else sys.stdout)
            wait_for_enter("Press Enter to start the run.", sys.stderr if args.json else sys.stdout)
        for number in range(1, args.runs + 1):
            runner = Runner(tree, skills, context=world, world=world, on_tick=watch.run_ticked)
            watch.run_started(runner)
            try:
                report = runner.run()
            except KeyboardInterrupt:  # Ctrl-C is "stop": the arm freezes, the report says so
                runner.stop()
                report = runner.run()
            watch.run_ended(runner, report)
            if args.fresh and number > 1 and report.outcome == "success":
                from dialogue.runs import with_fresh

                from_start = from_start or _from_start(tree, skills, args)
                with_fresh(report, from_start)
            reports.append(report)
            if not args.json:
                print(f"Run {number} of {args.runs} in the '{args.scenario}' scenario (seed {args.seed}):" if args.runs > 1
                      else f"Run in the '{args.scenario}' scenario (seed {args.seed}):")
                print(_account(tree, skills, report))
                if args.fresh and number == 1:
                    print("This run started from the scenario's start, so it is its own check from the start.")
                if args.picture is not False:
                    out = Path(args.picture or f"out/run/{Path(args.tree).stem}-{number}.png")
                    report_picture(draw(tree, out, skills, statuses=report.statuses, outcome=report.outcome))
            if report.outcome == "stopped":
                break
        if video is not None:
            saved = video.save()
            if saved is not None and not args.json:
                print(f"Video: {saved} ({len(video.video)} frames, {video.fps:g} a second)")
        if live is not None:
            wait_for_enter("Press Enter to close the view.", sys.stderr if args.json else sys.stdout)
    finally:
        if live is not None:
            live.close()
        camera.close()
        world.close()
    if args.json:
        data = [report_json(r) for r in reports]
        print(json.dumps(data if args.runs > 1 else data[0]))
    proven = all(r.fresh_outcome != "failure" for r in reports)
    return EXIT_OK if proven and all(r.outcome == "success" for r in reports) else EXIT_FAILED


def add_commands(commands) -> None:
    check = commands.add_parser("check", help="validate a tree file", description=cmd_check.__doc__)
    check.add_argument("tree", help="a .yaml or .json tree file")
    check.add_argument("--json", action="store_true", help="print the result as JSON")
    add_world_options(check, gui=False)  # warnings about a goal that already holds are for this scenario's start
    check.set_defaults(func=cmd_check)

    show = commands.add_parser("show", help="print a tree and draw it", description=cmd_show.__doc__)
    show.add_argument("tree", help="a .yaml or .json tree file")
    show.add_argument("--picture", metavar="FILE", help="also draw it to FILE (.png or .svg)")
    show.set_defaults(func=cmd_show)

    run = commands.add_parser("run", help="run a tree on the simulated arm", description=cmd_run.__doc__,
                              epilog="Exit status: 0 when every run succeeded, 2 when one failed or was stopped "
                                     "(or, with --fresh, succeeded but fails from the start), 1 on bad input.")
    run.add_argument("tree", help="a .yaml or .json tree file")
    add_world_options(run, gui=False)
    run.add_argument("--runs", type=int, default=1, help="run it N times; the world is kept between runs")
    run.add_argument("--gui", action="store_true", help="show the arm in a window, in real time")
    run.add_argument("--fresh", action="store_true",
                     help="check a success from a changed world (runs after the first) from the scenario's start, in a "
                          "second headless world; the report's fresh_outcome says how that went")
    run.add_argument("--json", action="store_true", help="print the run report as JSON (a list when --runs > 1)")
    run.add_argument("--picture", nargs="?", const=None, default=None, metavar="FILE",
                     help="where to draw the tree coloured by the run (default: out/run/TREE-N.png)")
    run.add_argument("--no-picture", dest="picture", action="store_const", const=False, help="do not draw the tree")
    run.add_argument("--video", metavar="FILE", help="save the run as an animated PNG (5 frames a simulated second)")
    add_view_options(run)
    run.set_defaults(func=cmd_run)
