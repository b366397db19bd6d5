"""`btuf session repair`: a damaged session journal mended, keeping every intact record.

The core's `journal.repair` does the work: the original is moved aside
(journal.jsonl.damaged-N), never truncated in place, and the session is
locked while it is mended, so a session open in another BTUF is refused.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from btuf import BTUFError, printable, repair, session_folder

from .common import EXIT_OK, sessions_dir

JOURNAL = "journal.jsonl"


def cmd_repair(args: argparse.Namespace) -> int:
    """Mend a session's journal: keep every intact record, move the damaged original aside."""
    if bool(args.name) == bool(args.folder):
        raise BTUFError("Give a session name (btuf session repair NAME) or a replay's folder (--folder DIR).")
    folder = Path(args.folder) if args.folder else session_folder(sessions_dir(args), args.name)
    journal = folder / JOURNAL
    if not journal.exists():
        raise BTUFError(f"There is no session journal in {folder}.")
    report = repair(journal)
    if not report.changed:
        print(f"The journal {journal} is intact ({report.kept} records); nothing was changed.")
        return EXIT_OK
    print(f"Repaired {journal}: kept {report.kept} intact records; the original is kept as {report.aside}.")
    for line, why in report.dropped:
        print(f"  left out line {line}: {printable(why)}")
    if report.torn:
        print("  left out a last record that was cut off while it was written (never acknowledged)")
    return EXIT_OK


def add_commands(commands) -> None:
    session = commands.add_parser("session", help="look after chat and replay sessions",
                                  description="Look after sessions: 'btuf session repair NAME' mends a damaged journal.")
    actions = session.add_subparsers(dest="action", metavar="ACTION", required=True, help="what to do with the session")
    mend = actions.add_parser("repair", help="mend a damaged session journal", description=cmd_repair.__doc__)
    mend.add_argument("name", nargs="?", help="the session's name, as given to chat --session")
    mend.add_argument("--folder", metavar="DIR", help="a replay's session folder (replay --session DIR) instead")
    mend.add_argument("--store", help="the --store the session was opened with")
    mend.add_argument("--sessions", metavar="DIR", help="the --sessions the session was opened with")
    mend.set_defaults(func=cmd_repair)
