"""The `btuf` command: builds the argument parser from each family of commands and dispatches.

Each family lives in its own module (`trees`, `manifest`, `language`,
`conversation`, `sessions`, `replay`, `history`, `demo`, `enrol`, `sharing`) and adds its commands through
`add_commands`; what they share (exit codes, options, the registry and
store) is `common`'s. No traceback reaches a user: a BTUF error prints its
message on one line (exit 1), and an unexpected error prints one line and
leaves the details in a file (exit 70).
"""

from __future__ import annotations

import argparse
import os
import sys
import traceback
from typing import Callable, Sequence

from btuf import BTUFError, __version__, write_crash_log

from . import conversation, demo, enrol, history, language, replay, manifest, sessions, sharing, trees
from .common import EXIT_ERROR, EXIT_INTERNAL, EXIT_INTERRUPTED, EXIT_OK

FAMILIES = (trees, sharing, manifest, language, conversation, sessions, replay, history, demo, enrol)


def build_parser() -> argparse.ArgumentParser:
    """The whole `btuf` argument tree."""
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
    for family in FAMILIES:
        family.add_commands(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    func: Callable[[argparse.Namespace], int] | None = getattr(args, "func", None)
    if func is None:
        parser.print_help()
        return EXIT_OK
    try:
        return func(args)
    except BTUFError as exc:
        print(f"btuf: {_one_line(exc.message)}", file=sys.stderr)
        return EXIT_ERROR
    except KeyboardInterrupt:
        print("btuf: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # the reader went away (`btuf grammar | head`): nothing more to say
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK
    except Exception as exc:  # never a traceback for the user; keep it for a bug report
        try:
            log = write_crash_log(traceback.format_exc())  # per user, a fresh name, 0600: never a shared fixed path
            where = f" (details in {log})"
        except BTUFError:
            where = ""
        print(f"btuf: something went wrong inside BTUF: {_one_line(str(exc))}{where}", file=sys.stderr)
        return EXIT_INTERNAL


def _one_line(message: str) -> str:
    """A message on one line, whatever it holds (a YAML error's context, say)."""
    return " ".join(line.strip() for line in str(message).splitlines() if line.strip())


if __name__ == "__main__":
    sys.exit(main())
