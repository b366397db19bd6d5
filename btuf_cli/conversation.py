"""`btuf chat` and `btuf voice`: a person teaches the robot, typing or speaking, with the tree shown after every change.

Three things run at once: a thread reads typed lines, another (for voice)
turns what the microphone hears into inputs, and the main thread handles
them one at a time through the dialogue manager. A "stop" jumps the queue
while a run goes (`InputFeed.stop_requested`); Ctrl-C stops a run, or leaves
when nothing runs. The session's wiring is `dialogue.session`'s.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from pathlib import Path

from .common import EXIT_OK, add_asr_options, add_store_option, add_world_options, data_dir, registry, store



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
    session = data_dir() / "sessions" / args.session
    speaker = Speaker(quiet=args.quiet)
    out = sys.stdout

    def say(line: str) -> None:
        print(f"  {line}", file=out, flush=True)
        speaker.say(line)

    manager = open_session(SessionOptions(session, scenario=args.scenario, seed=args.seed, store=trees, gui=args.gui,
                                          registry=registry(), narrate=say))
    feed = InputFeed(lambda text: means_stop(manager, text))
    manager.should_stop = feed.stop_requested
    _setup_line_editing(data_dir() / "chat_history")

    push_to_talk = None  # the microphone's key, once it listens

    def read_lines() -> None:
        while True:
            try:
                line = input("you> ")
            except (EOFError, KeyboardInterrupt):
                feed.put(None)
                return
            if push_to_talk is not None and not line.strip():  # Enter alone starts and ends speaking
                print("  (listening: press Enter when you have finished)" if push_to_talk.toggle()
                      else "  (got it)", flush=True)
                continue
            feed.put(line)

    print(f"BTUF {'voice' if voice else 'chat'}: {'say or type' if voice else 'type'} what the robot should do; "
          "'help' lists phrases, 'quit' (or Ctrl-D) leaves.")
    print(f"Scenario '{args.scenario}'. Saved trees: {trees.folder}. Session: {session}.")
    if speaker.note:
        print(f"({speaker.note})")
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
    try:
        while True:
            try:
                line = feed.get()
            except KeyboardInterrupt:
                break
            if line is None or (isinstance(line, str) and line.strip().lower() in ("quit", "exit", "bye")):
                break
            if not isinstance(line, str):  # something the microphone heard
                turn = manager.handle_heard(line)
            elif not line.strip():
                continue
            else:
                turn = manager.handle(line)
            for reply in turn.replies:
                say(reply)
            while feed.stops:
                for reply in manager.stop_during_run(feed.stops.pop(0)).replies:
                    say(reply)
            if turn.tree_text:
                print(turn.tree_text)
            if turn.picture:
                print(f"  (picture: {turn.picture})")
    finally:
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
    parser.add_argument("--quiet", action="store_true", help="do not speak the replies")
