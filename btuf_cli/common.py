"""What every family of commands shares: exit codes, shared options, and building the registry and store.

Exit codes (DESIGN.md §6): 0 ok, 1 refused with a message, 2 a failed run
or check, 3 not understood; 70 is a bug inside BTUF (details in a file),
130 an interrupt. They are defined here and nowhere else.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from btuf import BTUFError, JournalDamaged, TreeStore, render
from btuf.registry import SkillRegistry
from btuf.store import default_store_dir

__all__ = [
    "EXIT_OK", "EXIT_ERROR", "EXIT_FAILED", "EXIT_NOT_UNDERSTOOD", "EXIT_INTERNAL", "EXIT_INTERRUPTED",
    "registry", "store", "data_dir", "report_json", "draw", "report_picture", "print_input", "print_turn",
    "add_world_options", "add_store_option", "add_asr_options", "sessions_dir", "history_file",
    "with_repair_hint",
]

EXIT_OK = 0
EXIT_ERROR = 1  # refused, with a one-line message
EXIT_FAILED = 2  # a run that failed or was stopped, or a --check that found a wrong reply
EXIT_NOT_UNDERSTOOD = 3
EXIT_INTERNAL = 70  # a bug: "something went wrong inside BTUF"
EXIT_INTERRUPTED = 130


def registry() -> SkillRegistry:
    """The skill library with its plugins (PyBullet is loaded only when a behaviour is built)."""
    from skills import load_registry

    return load_registry()


def store(folder: str | None) -> TreeStore:
    """The tree store in `folder`, or in the user's data folder."""
    return TreeStore(folder) if folder else TreeStore()


def data_dir() -> Path:
    """The user's BTUF data folder (saved trees, sessions, typing history)."""
    return default_store_dir().parent


def sessions_dir(args: argparse.Namespace) -> Path:
    """Where chat sessions live: --sessions DIR, else beside --store's trees, else the data folder."""
    if getattr(args, "sessions", None):
        return Path(args.sessions)
    if getattr(args, "store", None):
        return Path(args.store) / "sessions"
    return data_dir() / "sessions"


def history_file(args: argparse.Namespace) -> Path:
    """The typing history of `chat`, kept with the sessions (so --store and --sessions hold it too)."""
    if getattr(args, "sessions", None):
        return Path(args.sessions) / "chat_history"
    return sessions_dir(args).parent / "chat_history"


def with_repair_hint(error: JournalDamaged, command: str) -> BTUFError:
    """A damaged journal's message with the exact command that mends it."""
    return BTUFError(f"{error.message} To repair it: {command}")


def report_json(report) -> dict[str, Any]:
    """A run report as `btuf run --json` prints it (DESIGN.md §6)."""
    data = report.to_json()
    data.pop("statuses", None)  # node-by-node colours are for pictures, not for tools
    return data


def draw(tree, path: str | Path, registry: SkillRegistry, statuses=None, outcome: str | None = None,
         outlined=frozenset()):
    """`btuf.render`, with a picture it cannot draw said as a message (never exit 70)."""
    try:
        return render(tree, path, registry, statuses=statuses, outcome=outcome, outlined=outlined)
    except ValueError as error:
        raise BTUFError(f"Cannot draw {path}: {error}.") from None


def report_picture(picture) -> None:
    if picture.image is not None:
        print(f"Picture: {picture.image}")
    else:
        print(f"Graph description: {picture.dot}")
    if picture.note:
        print(picture.note)


def print_input(line) -> None:
    """Echo one transcript input as `btuf replay` shows it."""
    print(f"> {'@' + Path(line.text).name if line.kind == 'audio' else line.text}", flush=True)


def print_turn(line, turn) -> None:
    """Echo what one input did: what was heard, the replies, the tree if it changed, the picture."""
    if turn.heard is not None:
        print(f"  (heard: '{turn.heard}')")
    for reply in turn.replies:
        print(f"  {reply}")
    if turn.changed and turn.tree_text:
        print("\n".join(f"    {row}" for row in turn.tree_text.splitlines()))
    if turn.picture:
        print(f"  (picture: {turn.picture})")
    sys.stdout.flush()


def add_world_options(parser: argparse.ArgumentParser, gui: bool = True) -> None:
    """The simulated world a command runs on."""
    parser.add_argument("--scenario", choices=("base", "obstacle"), default="base", help="the scene (default: base)")
    parser.add_argument("--seed", type=int, default=0, help="varies where the object and obstacle stand (default: 0)")
    if gui:
        parser.add_argument("--gui", action="store_true", help="show the arm in a window")


def add_store_option(parser: argparse.ArgumentParser, help: str = "folder of saved trees (their names can be said)") -> None:
    parser.add_argument("--store", help=help)


def add_asr_options(parser: argparse.ArgumentParser) -> None:
    """How audio is heard."""
    parser.add_argument("--asr", choices=("auto", "whisper", "pocketsphinx", "vosk"), default="auto",
                        help="the recogniser for audio (default: auto, whisper when installed, else pocketsphinx; "
                             "an enrolled --speaker means pocketsphinx)")
    parser.add_argument("--whisper-model", metavar="DIR",
                        help="a CTranslate2 Whisper model folder (default: $BTUF_WHISPER_MODEL, else the bundled tiny.en)")
    parser.add_argument("--vosk-model", metavar="DIR", help="a Vosk model folder (default: $BTUF_VOSK_MODEL)")
    parser.add_argument("--speaker", metavar="NAME", help="hear with the model adapted to this speaker (btuf enrol NAME)")
