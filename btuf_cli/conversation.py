"""`btuf chat` and `btuf voice`: a person teaches the robot, typing or speaking, with the tree shown after every change.

Three things run at once: a thread reads typed lines, another (for voice)
turns what the microphone hears into inputs, and the main thread handles
them one at a time through the dialogue manager. A "stop" jumps the queue
while a run goes (`InputFeed.stop_requested`); Ctrl-C stops a run, or leaves
when nothing runs. The session's wiring is `dialogue.session`'s.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
from pathlib import Path

from btuf import JournalDamaged, session_folder

from .common import (EXIT_OK, add_asr_options, add_store_option, add_world_options, history_file, registry, sessions_dir,
                     store, with_repair_hint)
from .live import Watch, add_view_options


def _setup_line_editing(history_file: Path) -> None:
    try:
        import readline
    except ImportError:  # not on every platform; typing still works
        return
    try:
        readline.read_history_file(history_file)
    except OSError:
        pass
    import atexit

    def save() -> None:
        try:
            history_file.parent.mkdir(parents=True, exist_ok=True)
            readline.write_history_file(history_file)
        except OSError:
            pass

    atexit.register(save)


MAX_LINE_BYTES = 64 * 1024  # far past the parser's cap; a longer line is cut here, and refused there


PROMPT = "you> "
LEAVE_WORDS = frozenset({"quit", "exit", "bye", "goodbye", "good bye", "leave", "quit please", "bye bye"})


def _leaves(line: str) -> bool:
    """'quit', 'Quit.', 'goodbye!': the person leaves (said before the dialogue, which would not understand it)."""
    return " ".join(line.lower().replace(".", " ").replace("!", " ").split()) in LEAVE_WORDS


class Prompt:
    """When `you>` is shown: after the robot's reply to the last line, never before it.

    The reader waits for `ready` before prompting. A run lets the person type
    at once, with no prompt among the narrated steps (so "stop" can be said
    while the arm moves); the prompt then comes after the run's reply.
    """

    def __init__(self) -> None:
        self.ready = threading.Event()
        self.waiting = False  # the reader is waiting for a typed line
        self.during_run = False  # ... and was let in by a run, with no prompt shown
        self._lock = threading.Lock()

    def typed(self) -> str:
        self.ready.wait()
        with self._lock:
            self.ready.clear()
            self.waiting = True
            shown = "" if self.during_run else PROMPT
        try:
            return input(shown)
        finally:
            self.waiting = False

    def running(self) -> None:
        """A run is going: the person may type ("stop") now."""
        with self._lock:
            if not self.waiting:
                self.during_run = True
                self.ready.set()

    def replied(self) -> None:
        """The reply to a line is all out: prompt for the next one (printed here when a run let the reader in)."""
        with self._lock:
            if self.waiting and self.during_run:
                print(PROMPT, end="", flush=True)
            elif not self.waiting:
                self.ready.set()
            self.during_run = False


def _terminal_lines(prompt: Prompt):
    """Lines typed at a terminal, with line editing (readline reads the terminal itself)."""
    return prompt.typed


def _piped_lines():
    """Lines from a pipe or file, read from the descriptor without Python's buffered stdin.

    A daemon thread blocked in `sys.stdin.readline()` holds the buffer's lock,
    and an interpreter leaving on 'quit' while stdin stays open then aborts
    ("Fatal Python error: _enter_buffered_busy", exit 134). `os.read` holds no
    Python lock, so leaving is clean whatever stdin does.
    """
    fd = sys.stdin.fileno()
    pending = bytearray()

    def next_line() -> str:
        while True:
            newline = pending.find(b"\n")
            if newline >= 0:
                raw = bytes(pending[:newline])
                del pending[: newline + 1]
                return raw[:MAX_LINE_BYTES].decode("utf-8", "replace")
            if len(pending) > MAX_LINE_BYTES:  # keep the start of an endless line, drop the rest as it comes
                del pending[MAX_LINE_BYTES:]
            chunk = os.read(fd, 65536)
            if not chunk:
                if pending:
                    raw = bytes(pending)
                    pending.clear()
                    return raw[:MAX_LINE_BYTES].decode("utf-8", "replace")
                raise EOFError
            pending.extend(chunk)

    return next_line


def cmd_chat(args: argparse.Namespace) -> int:
    """Teach the robot by typing phrases; the tree is shown after every change."""
    return _converse(args, voice=False)


def cmd_voice(args: argparse.Namespace) -> int:
    """Teach the robot by speaking (typing works too); replies are spoken and printed."""
    return _converse(args, voice=True)


def _start_listening(args, manager, feed, say):
    """A thread that turns what the microphone hears into inputs for the dialogue; gives its push-to-talk key."""
    from dialogue.speech.listening import Listener
    from dialogue.speech.microphone import Endpointer, Microphone, PushToTalk
    from dialogue.speech.recognition import make_recognizer
    from dialogue.speech.room import TOO_NOISY, NoisyRoom, hear_in_room, too_noisy_db

    microphone = Microphone()  # raises MicrophoneError, said to the user, when there is none
    recognizer = make_recognizer(args.asr, manager.understanding, args.vosk_model, args.speaker,
                                 whisper_model=args.whisper_model, note=say)
    unknown = getattr(recognizer, "unknown_words", [])
    if unknown:
        say(f"The recogniser does not know these words, so phrases with them cannot be said: {', '.join(unknown)}.")
    endpointer = None if args.push_to_talk else Endpointer()
    key = PushToTalk(endpointer)
    listener = Listener(key, recognizer, manager.understanding)  # decodes while the person speaks

    room = NoisyRoom(too_noisy_db(recognizer))  # measured as it listens; too loud for the engine: push-to-talk

    def heard(what) -> None:
        print(f"  (heard: '{what.heard}')" if what.heard else "  (heard nothing I know)", flush=True)
        feed.put(what)

    def hear() -> None:
        hear_in_room(microphone.frames(), listener, key, room, heard, lambda: say(TOO_NOISY), lambda: manager.tree)

    threading.Thread(target=hear, daemon=True).start()
    if args.push_to_talk:
        say(f"Listening on '{microphone.name}'. Press Enter, speak, and press Enter again; or type a command.")
    else:
        say(f"Listening on '{microphone.name}'. Speak a command, or type it. "
            "In a noisy room, press Enter, speak, and press Enter again.")
    return key


def _converse(args: argparse.Namespace, voice: bool) -> int:
    from dialogue.session import SessionOptions, open_session
    from dialogue.speech.voice_output import Speaker
    from dialogue.transcript import InputFeed, means_stop

    if voice:
        from dialogue.speech.recognition import speaker_model_for

        speaker_model_for(args.asr, args.speaker)  # a wrong name is said now, not when a microphone opens
    trees = store(args.store)
    session = session_folder(sessions_dir(args), args.session)  # a name, never a path
    speaker = Speaker(quiet=args.quiet)
    out = sys.stdout

    def say(line: str) -> None:
        print(f"  {line}", file=out, flush=True)
        speaker.say(line)

    skills = registry()
    watch = Watch.from_args(args, skills, videos=None if args.no_video else session / "pictures")
    prompt = Prompt()
    narrating = watch.narrating(say)

    def narrate(line: str) -> None:
        narrating(line)
        prompt.running()
    try:
        manager = open_session(SessionOptions(session, scenario=args.scenario, seed=args.seed, store=trees, gui=args.gui,
                                              registry=skills, narrate=narrate, observer=watch.observer,
                                              read_only=args.read_only, force=args.force))
    except JournalDamaged as error:
        where = "".join(f" --{o} {getattr(args, o)}" for o in ("store", "sessions") if getattr(args, o, None))
        raise with_repair_hint(error, f"btuf session repair {args.session}{where}") from None
    except BaseException:
        speaker.close()
        watch.close()
        raise
    feed = InputFeed(lambda text: means_stop(manager, text))
    manager.should_stop = feed.stop_requested
    _setup_line_editing(history_file(args))

    push_to_talk = None  # the microphone's key, once it listens

    next_line = _terminal_lines(prompt) if sys.stdin.isatty() else _piped_lines()

    def read_lines() -> None:
        while True:
            try:
                line = next_line()
            except (EOFError, KeyboardInterrupt, OSError):
                feed.put(None)
                return
            if push_to_talk is not None and not line.strip():  # Enter alone starts and ends speaking
                print("  (listening: press Enter when you have finished)" if push_to_talk.toggle()
                      else "  (got it)", flush=True)
                prompt.ready.set()  # no reply comes for the key itself
                continue
            feed.put(line)

    print(f"BTUF {'voice' if voice else 'chat'}: {'say or type' if voice else 'type'} what the robot should do; "
          "'help' lists phrases, 'quit' (or Ctrl-D) leaves.")
    print(f"Scenario '{args.scenario}'. Saved trees: {trees.folder}. Session: {session}"
          + (" (read-only: changes are not kept)." if args.read_only else "."))
    if speaker.note:
        print(f"({speaker.note})")
    watch.begin(manager.tree)  # the page's address; Ctrl-D or 'quit' closes it with the session
    if manager.restored:
        say(f"Welcome back: I restored your last session ({manager.restored} changes).")
        print(manager.handle("show the tree").tree_text)
    reader = threading.Thread(target=read_lines, daemon=True)
    reader.start()
    if voice:
        from dialogue.speech.microphone import MicrophoneError

        try:
            push_to_talk = _start_listening(args, manager, feed, say)
        except MicrophoneError as error:
            say(f"{error.message} I will take typed phrases.")

    def interrupt(signum, frame) -> None:  # Ctrl-C stops a run; with nothing running it leaves
        if manager.running is not None:
            manager.stop()
        else:
            raise KeyboardInterrupt

    signal.signal(signal.SIGINT, interrupt)
    prompt.replied()
    try:
        while True:
            try:
                line = feed.get()
            except KeyboardInterrupt:
                print(flush=True)  # off the prompt's line
                line = None
            if line is None or (isinstance(line, str) and _leaves(line)):
                say("Goodbye.")
                break
            if isinstance(line, str) and not line.strip():
                prompt.replied()
                continue
            turn = manager.handle(line) if isinstance(line, str) else manager.handle_heard(line)  # typed, or heard
            for reply in turn.replies:
                say(reply)
            while feed.stops:
                for reply in manager.stop_during_run(feed.stops.pop(0)).replies:
                    say(reply)
            if turn.tree_text:
                print(turn.tree_text)
            if turn.picture:
                print(f"  (picture: {turn.picture})")
            prompt.replied()
    finally:
        watch.close()
        manager.close()
        speaker.close()
    return EXIT_OK


def add_commands(commands) -> None:
    chat = commands.add_parser("chat", help="teach the robot by typing", description=cmd_chat.__doc__)
    _add_session_options(chat)
    chat.set_defaults(func=cmd_chat)

    voice = commands.add_parser("voice", help="teach the robot by speaking", description=cmd_voice.__doc__)
    _add_session_options(voice)
    add_asr_options(voice)
    voice.add_argument("--push-to-talk", action="store_true",
                       help="do not find speech by itself: press Enter to start and to end each command")
    voice.set_defaults(func=cmd_voice)


def _add_session_options(parser) -> None:
    """What `chat` and `voice` share: the world, the trees, the session and replies."""
    add_world_options(parser)
    add_store_option(parser, "folder for saved trees (default: your data folder)")
    parser.add_argument("--session", default="default", help="a session name; reopening it restores its tree")
    parser.add_argument("--sessions", metavar="DIR",
                        help="folder of sessions and typing history (default: beside --store, or your data folder)")
    parser.add_argument("--read-only", action="store_true",
                        help="look at a session (one open in another BTUF, say) without changing it")
    parser.add_argument("--force", action="store_true", help="saving over a saved tree replaces it without asking")
    parser.add_argument("--quiet", action="store_true", help="do not speak the replies")
    add_view_options(parser)
    parser.add_argument("--no-video", action="store_true",
                        help="do not save each run as an animated PNG beside the pictures (saves time on slow machines)")
