"""A dialogue session on the simulated arm: the wiring `btuf chat`, `btuf replay`, the demo and the tests share.

`SessionOptions` says where a session lives (its folder, the tree store,
the scenario and seed of its world) and how audio lines are heard. From it,
`open_session` builds the `DialogueManager` with a world factory, the same
way for a person typing and for a replay; `run_transcript` replays a
transcript in a fresh session; `speak_transcript` has a scripted operator
say each line through espeak-ng into the recogniser and answer the robot's
questions truthfully (the spoken demo). Printing is the caller's: it passes
`narrate`, `on_input` and `on_turn`.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from btuf import BTUFError, TreeStore
from btuf import open_session as open_folder  # the one safe opening of a session folder (claim, lock, clean, journal)
from btuf.model import Tree
from btuf.registry import SkillRegistry

from .manager import DialogueManager, Turn
from .observer import SessionObserver
from .runs import SimWorlds
from .transcript import Replay, TranscriptLine, read_transcript, replay

__all__ = ["SessionOptions", "open_folder", "world_factory", "open_session", "run_transcript", "speak_transcript"]


@dataclass(frozen=True)
class SessionOptions:
    """Where one session lives and what it runs on; every field but `folder` has a default."""

    folder: Path  # the session's journal and pictures
    scenario: str = "base"  # the world: "base" or "obstacle"
    seed: int = 0  # varies where the object and obstacle stand
    store: TreeStore | None = None  # named trees (default: the user's data folder)
    start: Tree | None = None  # the tree to start from (default: a new one)
    gui: bool = False  # show the arm in a window
    registry: SkillRegistry | None = None  # default: the skill library with its plugins
    narrate: Callable[[str], None] | None = None  # what the robot says while it runs
    resume: bool = False  # continue the session in `folder` instead of starting afresh
    asr: str = "pocketsphinx"  # the recogniser for audio lines
    vosk_model: str | None = None  # a Vosk model folder, for asr="vosk"
    speaker: str | None = None  # an enrolled speaker's adapted model (btuf enrol)
    observer: SessionObserver | None = None  # who watches the session (the live view); see dialogue.observer
    read_only: bool = False  # look at the session without taking it (no lock, nothing written)
    force: bool = False  # saving over a saved tree replaces it without asking (scripts)


def world_factory(scenario: str, seed: int, gui: bool) -> Callable[[], Any]:
    """A function that opens a fresh simulated world (PyBullet is loaded only when it is called)."""
    return SimWorlds(scenario, seed, gui)


def open_session(options: SessionOptions, *, fresh: bool = False) -> DialogueManager:
    """The dialogue manager for `options`, restoring the session in its folder if there is one.

    `fresh` starts from nothing (a replay without `resume`); `options.read_only` only looks.
    """
    registry = options.registry or _default_registry()
    store = options.store if options.store is not None else TreeStore()
    session = open_folder(options.folder, fresh=fresh, read_only=options.read_only)
    try:
        manager = DialogueManager(registry, Path(options.folder), store=store,
                                  world_factory=world_factory(options.scenario, options.seed, options.gui),
                                  fresh_world_factory=world_factory(options.scenario, options.seed, False),
                                  start=options.start, narrate=options.narrate, observer=options.observer,
                                  session=session)
    except BaseException:
        session.close()
        raise
    manager.replace_saved = options.force
    return manager


def _default_registry() -> SkillRegistry:
    from skills import load_registry

    return load_registry()




def _listener(manager: DialogueManager, options: SessionOptions) -> Callable[[str], Any]:
    """For audio lines: a function from a WAV path to what was heard (the recogniser is built once, when needed)."""
    from .speech.audio import read_wav
    from .speech.listening import listen
    from .speech.recognition import make_recognizer

    recognizer = None

    def hear(path: str):
        nonlocal recognizer
        if recognizer is None:
            recognizer = make_recognizer(options.asr, manager.understanding, options.vosk_model, options.speaker)
        return listen(recognizer, manager.understanding, read_wav(path), manager.tree)

    return hear


def run_transcript(path: str | Path, options: SessionOptions, *,
                   on_input: Callable[[TranscriptLine], None] | None = None,
                   on_turn: Callable[[TranscriptLine, Turn], None] | None = None) -> tuple[DialogueManager, Replay]:
    """Replay one transcript in a fresh session (or the one in the folder, with `resume`); returns (manager, result)."""
    lines = read_transcript(path)
    manager = open_session(options, fresh=not options.resume)
    try:
        result = replay(manager, lines, on_input=on_input, on_turn=on_turn, listen=_listener(manager, options))
    finally:
        manager.close()
    return manager, result


def speak_transcript(path: str | Path, options: SessionOptions, *,
                     on_say: Callable[[str], None] | None = None,
                     on_turn: Callable[[Turn], None] | None = None) -> DialogueManager:
    """The transcript's lines spoken by a scripted operator who answers the robot's questions truthfully.

    Each line is said by espeak-ng (slower on a second try) into PocketSphinx;
    a "Did you say ...?" is answered yes or no by whether the robot heard what
    was meant, and a wrong change that was applied is undone and said again.
    """
    from .speech.audio import espeak
    from .speech.listening import listen
    from .speech.recognition import make_recognizer

    if shutil.which("espeak-ng") is None:
        raise BTUFError("The spoken demo needs espeak-ng to speak the operator's lines (sudo apt-get install espeak-ng).")
    lines = read_transcript(path)
    manager = open_session(options, fresh=True)
    recognizer = make_recognizer(options.asr, manager.understanding, options.vosk_model)
    count = 0

    def say(text: str, rate: int = 150):
        nonlocal count
        count += 1
        audio = espeak(text, manager.session.file(f"voice/{count:03d}.wav"), rate=rate)
        if on_say is not None:
            on_say(text)
        heard = listen(recognizer, manager.understanding, audio, manager.tree)
        turn = manager.handle_heard(heard)
        if on_turn is not None:
            on_turn(turn)
        return heard, turn

    try:
        for line in lines:
            if line.kind != "say":
                continue
            meant = manager.understanding.parse(line.text, manager.tree).intents
            for attempt in range(3):
                heard, turn = say(line.text, 150 if attempt == 0 else 120)
                if turn.reply.startswith("Did you say"):
                    right = heard.intents == meant
                    say("yes" if right else "no")
                    if right:
                        break
                elif heard.decision == "apply":
                    if heard.intents == meant:
                        break
                    if turn.changed:
                        say("undo")  # it did the wrong thing: take it back and say it again
    finally:
        manager.close()
    return manager
