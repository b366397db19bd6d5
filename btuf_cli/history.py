"""`btuf history`: what was taught in a session, for which failure, from the session's journal.

The journal already holds every accepted change and every run
(`btuf.journal`), so the history of a session that crashed is complete. It
is read, never created or changed: a session that does not exist is a
message.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from btuf import BTUFError, Journal, TeachingHistory, printable, session_folder

from .common import EXIT_OK, data_dir, draw, registry, report_picture


def _journal_path(args: argparse.Namespace) -> Path:
    if args.folder:
        folder = Path(args.folder)
        where = f"session in {folder}"
    else:
        folder = session_folder(data_dir() / "sessions", args.session)
        where = f"session called '{printable(args.session)}'"
    path = folder / "journal.jsonl"
    if not path.is_file():
        raise BTUFError(f"There is no {where} (no session journal at {path}).")
    return path


def _picture(history: TeachingHistory, number: int, out: str | None, skills) -> None:
    change = next((c for c in history.changes if c.number == number), None)
    if change is None:
        count = len(history.changes)
        raise BTUFError(f"There is no change {number}: this session has {count} change{'s' if count != 1 else ''}"
                        + (f", numbered 1 to {count}." if count else "."))
    added = {c.id for c in change.diff.added} if change.diff is not None else set()
    path = Path(out or f"out/history/change-{number}.png")
    picture = draw(change.after, path, skills, outlined=added)
    print(f"The tree after change {number} ('{printable(change.said)}'), the nodes it added outlined in blue.")
    removed = [c for c in change.diff.removed if not (c.structural or c.inside)] if change.diff is not None else []
    for node in removed:
        print(f"  removed {node.place}: {printable(node.name)}")
    report_picture(picture)


def cmd_history(args: argparse.Namespace) -> int:
    """List every accepted change of a session: the phrase, the canonical edit, the tree diff, the run it followed."""
    skills = registry()
    path = _journal_path(args)
    journal = Journal.open(path, read_only=True)
    history = TeachingHistory.from_records(journal.records, skills, source=str(path))
    if args.picture is not None:
        _picture(history, args.picture, args.out, skills)
        return EXIT_OK
    if args.json:
        print(json.dumps({"journal": str(path), **history.to_json()}))
    else:
        if journal.dropped:
            print(f"({journal.dropped})")
        print("\n".join(printable(line) for line in history.describe()))
    return EXIT_OK


def add_commands(commands) -> None:
    history = commands.add_parser("history", help="what was taught in a session, and for which failure",
                                  description=cmd_history.__doc__)
    where = history.add_mutually_exclusive_group()
    where.add_argument("--session", default="default", help="the session's name, as given to chat (default: default)")
    where.add_argument("--folder", metavar="DIR", help="a session folder instead (a replay's or the demo's)")
    history.add_argument("--json", action="store_true", help="print the history as JSON")
    history.add_argument("--picture", type=int, metavar="N",
                         help="draw the tree after change N, with the nodes it added outlined")
    history.add_argument("--out", metavar="FILE", help="where --picture draws (default: out/history/change-N.png)")
    history.set_defaults(func=cmd_history)
