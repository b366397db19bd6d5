"""The dialogue commands: parse, chat, replay and demo.

Each builds the core and dialogue objects, calls them, and prints; the
dialogue itself lives in `dialogue/`, the arm in `skills/`.
"""

from __future__ import annotations

import argparse
import json
import shutil
import signal
import sys
import threading
from pathlib import Path
from typing import Any

from btuf import BTUFError, TreeStore, files
from btuf.store import default_store_dir

from .main import _registry, _report_json

EXIT_OK, EXIT_ERROR, EXIT_NOT_UNDERSTOOD, EXIT_CHECK_FAILED = 0, 1, 3, 2


def _world_factory(scenario: str, seed: int, gui: bool):
    def make():
        from skills.world import SimWorld

        return SimWorld(scenario, seed=seed, gui=gui)

    return make


def _data_dir() -> Path:
    return default_store_dir().parent


# -- parse -------------------------------------------------------------------------------------


def cmd_parse(args: argparse.Namespace) -> int:
    """Show what BTUF understands in a phrase, as DESIGN.md §6 intents."""
    from dialogue.language.understanding import Understanding

    registry = _registry()
    store = TreeStore(args.store) if args.store else TreeStore()
    tree = files.load(args.tree, registry) if args.tree else None
    result = Understanding(registry, store.names()).parse(args.text, tree)
    if args.json:
        print(json.dumps(result.to_json()))
    elif result.understood:
        for intent in result.intents:
            print(json.dumps(intent))
    else:
        print(result.question or result.problem or "Not understood. Try: " + "; ".join(result.suggestions[:3]))
    return EXIT_OK if result.understood else EXIT_NOT_UNDERSTOOD


# -- replay ------------------------------------------------------------------------------------


def _session_report(manager, result, tree_path: Path, transcript: str, scenario: str) -> dict[str, Any]:
    summary = manager.summary()
    return {
        "transcript": transcript,
        "scenario": scenario,
        "dialogue": [dict(turn.to_json(), line=line.number) for line, turn in result.turns],
        "ac": summary["ac"], "turns": summary["turns"], "tbtn": summary["tbtn"], "runs": summary["runs"],
        "rc": summary["rc"], "outcome": summary["outcome"],
        "run_reports": [_report_json(r) for r in manager.run_reports],
        "tree": str(tree_path),
        "check": {"checked": result.checked, "passed": not result.failures, "failures": result.failures},
    }


def _print_input(line) -> None:
    print(f"> {'@' + Path(line.text).name if line.kind == 'audio' else line.text}", flush=True)


def _print_turn(line, turn) -> None:
    if turn.heard is not None:
        print(f"  (heard: '{turn.heard}')")
    for reply in turn.replies:
        print(f"  {reply}")
    if turn.changed and turn.tree_text:
        print("\n".join(f"    {row}" for row in turn.tree_text.splitlines()))
    if turn.picture:
        print(f"  (picture: {turn.picture})")
    sys.stdout.flush()


def _listener(manager, asr: str, vosk_model: str | None, speaker: str | None = None):
    """For audio lines: a function from a WAV path to what was heard (the recogniser is built once, when needed)."""
    from dialogue.speech.audio import read_wav
    from dialogue.speech.listening import listen
    from dialogue.speech.recognition import make_recognizer

    recognizer = None

    def hear(path: str):
        nonlocal recognizer
        if recognizer is None:
            recognizer = make_recognizer(asr, manager.understanding, vosk_model, speaker)
        return listen(recognizer, manager.understanding, read_wav(path), manager.tree)

    return hear


def run_transcript(path: str | Path, *, scenario: str, seed: int, store: TreeStore, session: Path,
                   start=None, gui: bool = False, registry=None, echo: bool = False, narrate=None,
                   resume: bool = False, asr: str = "pocketsphinx", vosk_model: str | None = None,
                   speaker: str | None = None):
    narrate = narrate or ((lambda line: print(f"    {line}", flush=True)) if echo else None)
    """Replay one transcript in a fresh session; returns (manager, result)."""
    from dialogue.manager import DialogueManager
    from dialogue.transcript import read_transcript, replay

    registry = registry or _registry()
    lines = read_transcript(path)
    if session.exists() and not resume:
        shutil.rmtree(session)  # a replay starts from nothing, whatever ran there before
    manager = DialogueManager(registry, session, store=store, world_factory=_world_factory(scenario, seed, gui),
                              start=start, narrate=narrate)
    try:
        result = replay(manager, lines, on_input=_print_input if echo else None, on_turn=_print_turn if echo else None,
                        listen=_listener(manager, asr, vosk_model, speaker))
    finally:
        manager.close()
    return manager, result


def cmd_replay(args: argparse.Namespace) -> int:
    """Replay a transcript through the dialogue manager, as 'btuf chat' would run it."""
    from dialogue.speech.recognition import speaker_model_for

    speaker_model_for(args.asr, args.speaker)  # said now, not at the transcript's first audio line
    registry = _registry()
    store = TreeStore(args.store) if args.store else TreeStore()
    start = files.load(args.tree, registry) if args.tree else None
    stem = Path(args.transcript).stem
    session = Path(args.session) if args.session else Path("out") / "replay" / stem
    manager, result = run_transcript(args.transcript, scenario=args.scenario, seed=args.seed, store=store,
                                     session=session, start=start, registry=registry, echo=not args.json,
                                     resume=args.resume, asr=args.asr, vosk_model=args.vosk_model,
                                     speaker=args.speaker)
    tree_path = files.save(manager.tree, Path(args.out) if args.out else session / "final.yaml")
    report = _session_report(manager, result, tree_path, args.transcript, args.scenario)
    if args.json:
        print(json.dumps(report))
    else:
        print(f"\nAC {report['ac']}, turns {report['turns']}, TBTN {report['tbtn']}, runs {report['runs']}, "
              f"last run: {report['outcome'] or 'none'}. Final tree: {tree_path}")
        if args.check:
            print(f"Checked {result.checked} expected replies: "
                  + ("all matched." if not result.failures else f"{len(result.failures)} did not match."))
            for failure in result.failures:
                print(f"  line {failure['line']}: expected {failure['expected']!r}, got {failure['reply']!r}")
    return EXIT_CHECK_FAILED if args.check and result.failures else EXIT_OK


# -- chat --------------------------------------------------------------------------------------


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

    microphone = Microphone()  # raises MicrophoneError, said to the user, when there is none
    recognizer = make_recognizer(args.asr, manager.understanding, args.vosk_model, args.speaker)
    unknown = getattr(recognizer, "unknown_words", [])
    if unknown:
        say(f"The recogniser does not know these words, so phrases with them cannot be said: {', '.join(unknown)}.")
    endpointer = None if args.push_to_talk else Endpointer()
    key = PushToTalk(endpointer)
    listener = Listener(key, recognizer, manager.understanding)  # decodes while the person speaks

    def hear() -> None:
        warned = False
        for frame in microphone.frames():
            heard = listener.feed(frame, manager.tree)
            if heard is None:
                continue
            print(f"  (heard: '{heard.heard}')" if heard.heard else "  (heard nothing I know)", flush=True)
            feed.put(heard)
            if endpointer is not None and endpointer.too_noisy and not warned:
                warned = True
                say("It is too noisy for me to hear where you stop. Press Enter, speak, and press Enter again.")

    threading.Thread(target=hear, daemon=True).start()
    if args.push_to_talk:
        say(f"Listening on '{microphone.name}'. Press Enter, speak, and press Enter again; or type a command.")
    else:
        say(f"Listening on '{microphone.name}'. Speak a command, or type it. "
            "In a noisy room, press Enter, speak, and press Enter again.")
    return key


def _converse(args: argparse.Namespace, voice: bool) -> int:
    from dialogue.manager import DialogueManager
    from dialogue.speech.voice_output import Speaker
    from dialogue.transcript import InputFeed, means_stop

    if voice:
        from dialogue.speech.recognition import speaker_model_for

        speaker_model_for(args.asr, args.speaker)  # a wrong name is said now, not when a microphone opens
    registry = _registry()
    store = TreeStore(args.store) if args.store else TreeStore()
    session = _data_dir() / "sessions" / args.session
    speaker = Speaker(quiet=args.quiet)
    out = sys.stdout

    def say(line: str) -> None:
        print(f"  {line}", file=out, flush=True)
        speaker.say(line)

    manager = DialogueManager(registry, session, store=store, world_factory=_world_factory(args.scenario, args.seed, args.gui),
                              narrate=say)
    feed = InputFeed(lambda text: means_stop(manager, text))
    manager.should_stop = feed.stop_requested
    _setup_line_editing(_data_dir() / "chat_history")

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
    print(f"Scenario '{args.scenario}'. Saved trees: {store.folder}. Session: {session}.")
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


# -- demo --------------------------------------------------------------------------------------

THESIS = {  # Table 4.3 of the thesis: BTUF, and the baseline BTCF
    "phase 1": {"ac": 9.3, "tbtn": 13.8, "rc": 1, "btcf_ac": 15.8},
    "phase 2": {"ac": 1.8, "tbtn": 17, "rc": 1, "btcf_ac": 11},
}


def demo_transcripts() -> list[tuple[str, str, Path]]:
    folder = Path(__file__).resolve().parents[1] / "dialogue" / "demo"
    return [("phase 1", "base", folder / "phase1.txt"), ("phase 2", "obstacle", folder / "phase2.txt")]


def cmd_demo(args: argparse.Namespace) -> int:
    """The thesis scenario end to end: phase 1 taught by phrases, then phase 2 taught after a failure."""
    registry = _registry()
    out = Path(args.out)
    store = TreeStore(out / "store")
    for old in store.folder.glob("*.yaml*") if store.folder.exists() else ():
        old.unlink()
    rows = []
    how = "every operator line spoken by espeak-ng into PocketSphinx" if args.speech else "typed phrases"
    print(f"BTUF demo: the thesis's experiment (§4.3), {how}, on the simulated arm, headless"
          + (" (with the arm shown)" if args.gui else "") + ".\n")
    for phase, scenario, transcript in demo_transcripts():
        print(f"== {phase.capitalize()}, '{scenario}' scenario ({transcript.name}) ==")
        session = out / phase.replace(" ", "")
        if args.speech:
            manager = _spoken_session(transcript, scenario, args, store, session, registry)
        else:
            manager, result = run_transcript(transcript, scenario=scenario, seed=args.seed, store=store,
                                             session=session, registry=registry, echo=True,
                                             gui=args.gui, narrate=lambda line: print(f"    {line}"))
            if result.failures:
                raise BTUFError(f"The demo's {phase} did not go as expected: {result.failures[0]}")
        rows.append((phase, manager.summary()))
        print()
    _print_table(rows)
    print(f"\nPictures and session journals: {out}/phase1, {out}/phase2. Saved trees: {store.folder}.")
    return EXIT_OK


def _spoken_session(transcript: Path, scenario: str, args, store: TreeStore, session: Path, registry):
    """The demo's lines spoken by a scripted operator who answers the robot's questions truthfully."""
    from dialogue.speech.audio import espeak
    from dialogue.speech.listening import listen
    from dialogue.manager import DialogueManager
    from dialogue.speech.recognition import make_recognizer
    from dialogue.transcript import read_transcript

    if shutil.which("espeak-ng") is None:
        raise BTUFError("The spoken demo needs espeak-ng to speak the operator's lines (sudo apt-get install espeak-ng).")
    if session.exists():
        shutil.rmtree(session)
    manager = DialogueManager(registry, session, store=store, world_factory=_world_factory(scenario, args.seed, args.gui),
                              narrate=lambda line: print(f"    {line}", flush=True))
    recognizer = make_recognizer("pocketsphinx", manager.understanding)
    voice_dir = session / "voice"
    voice_dir.mkdir(parents=True, exist_ok=True)
    count = 0

    def say(text: str, rate: int = 150):
        nonlocal count
        count += 1
        audio = espeak(text, voice_dir / f"{count:03d}.wav", rate=rate)
        print(f"> (says) {text}", flush=True)
        heard = listen(recognizer, manager.understanding, audio, manager.tree)
        turn = manager.handle_heard(heard)
        _print_turn(None, turn)
        return heard, turn

    try:
        for line in read_transcript(transcript):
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


def _print_table(rows) -> None:
    print("Compared with the thesis (Table 4.3; AC = inputs that changed the tree, RC = runs until success):\n")
    print(f"{'':9} | {'this demo':^27} | {'thesis BTUF':^20} | {'thesis BTCF':^11}")
    print(f"{'':9} | {'AC':>4} {'turns':>5} {'TBTN':>5} {'RC':>4} {'runs':>4} | {'AC':>5} {'TBTN':>6} {'RC':>5} | {'AC':>11}")
    for phase, s in rows:
        t = THESIS[phase]
        print(f"{phase:9} | {s['ac']:>4} {s['turns']:>5} {s['tbtn']:>5} {s['rc'] or '-':>4} {s['runs']:>4} | "
              f"{t['ac']:>5} {t['tbtn']:>6} {t['rc']:>5} | {t['btcf_ac']:>11}")
    print("\nIn phase 2 the first run is the failure that makes the robot ask for help, so RC counts it.")


def add_commands(commands) -> None:
    parse = commands.add_parser("parse", help="show what a phrase means", description=cmd_parse.__doc__,
                                epilog="Exit status 3 when the phrase is not understood.")
    parse.add_argument("text", help="the phrase, in quotes")
    parse.add_argument("--tree", help="the current tree, so names can be resolved against it")
    parse.add_argument("--store", help="folder of saved trees (their names can be said)")
    parse.add_argument("--json", action="store_true", help="print one JSON object (DESIGN.md §6)")
    parse.set_defaults(func=cmd_parse)

    chat = commands.add_parser("chat", help="teach the robot by typing", description=cmd_chat.__doc__)
    _add_session_options(chat)
    chat.set_defaults(func=cmd_chat)

    voice = commands.add_parser("voice", help="teach the robot by speaking", description=cmd_voice.__doc__)
    _add_session_options(voice)
    _add_asr_options(voice)
    voice.add_argument("--push-to-talk", action="store_true",
                       help="do not find speech by itself: press Enter to start and to end each command")
    voice.set_defaults(func=cmd_voice)

    rep = commands.add_parser("replay", help="run a transcript through the dialogue", description=cmd_replay.__doc__,
                              epilog="Exit status 2 when --check finds a reply that does not match.")
    rep.add_argument("transcript", help="a text file, one operator input per line")
    rep.add_argument("--scenario", choices=("base", "obstacle"), default="base")
    rep.add_argument("--seed", type=int, default=0)
    rep.add_argument("--tree", help="the tree to start from")
    rep.add_argument("--store", help="folder for saved trees (default: your data folder)")
    rep.add_argument("--session", help="folder for the session's journal and pictures (default: out/replay/NAME)")
    rep.add_argument("--out", help="where to write the final tree (default: in the session folder)")
    rep.add_argument("--resume", action="store_true", help="continue the session in --session (after a crash, say)")
    _add_asr_options(rep)
    rep.add_argument("--check", action="store_true", help="check the '<' expected replies")
    rep.add_argument("--json", action="store_true", help="print the session report as JSON")
    rep.set_defaults(func=cmd_replay)


def _add_session_options(parser) -> None:
    """What `chat` and `voice` share: the world, the trees, the session and replies."""
    parser.add_argument("--scenario", choices=("base", "obstacle"), default="base")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--store", help="folder for saved trees (default: your data folder)")
    parser.add_argument("--session", default="default", help="a session name; reopening it restores its tree")
    parser.add_argument("--gui", action="store_true", help="show the arm in a window")
    parser.add_argument("--quiet", action="store_true", help="do not speak the replies")


def _add_asr_options(parser) -> None:
    parser.add_argument("--asr", choices=("pocketsphinx", "vosk"), default="pocketsphinx",
                        help="the recogniser for audio (default: pocketsphinx, built in)")
    parser.add_argument("--vosk-model", metavar="DIR", help="a Vosk model folder (default: $BTUF_VOSK_MODEL)")
    parser.add_argument("--speaker", metavar="NAME", help="hear with the model adapted to this speaker (btuf enrol NAME)")


def cmd_transcribe(args: argparse.Namespace) -> int:
    """Recognise WAV files with the grammar: one JSON line per file (DESIGN.md §6)."""
    from dialogue.speech.audio import AudioError, read_wav
    from dialogue.speech.endpoint import trim_to_speech
    from dialogue.speech.listening import decide
    from dialogue.speech.recognition import make_recognizer
    from dialogue.language.understanding import Understanding

    store = TreeStore(args.store) if args.store else TreeStore()
    understanding = Understanding(_registry(), store.names())
    recognizer = make_recognizer(args.asr, understanding, args.vosk_model, args.speaker)
    status = EXIT_OK
    for path in args.wav:
        try:
            hypothesis = recognizer.recognise(trim_to_speech(read_wav(path)))
        except AudioError as error:
            print(json.dumps({"file": path, "error": error.message}), flush=True)
            status = EXIT_ERROR
            continue
        heard = decide(hypothesis, understanding)
        fit, gap = (None if x is None else round(x, 4) for x in (hypothesis.fit, hypothesis.gap))
        print(json.dumps({"file": path, "text": hypothesis.text, "confidence": round(hypothesis.confidence, 4),
                          "fit": fit, "gap": gap, "intents": heard.intents, "understood_as": heard.text,
                          "decision": heard.decision}), flush=True)
    return status


def cmd_grammar(args: argparse.Namespace) -> int:
    """Print the grammar with its slots filled: as JSGF (for PocketSphinx) or as a phrase list (for Vosk)."""
    from dialogue.language.understanding import Understanding

    store = TreeStore(args.store) if args.store else TreeStore()
    grammar = Understanding(_registry(), store.names()).grammar
    if args.phrases:
        print(json.dumps([*grammar.sentences(), "[unk]"]))
    elif args.words:
        print("\n".join(sorted(grammar.words())))
    else:
        print(grammar.to_jsgf(), end="")
    return EXIT_OK


def add_transcribe(commands) -> None:
    transcribe = commands.add_parser("transcribe", help="recognise WAV files", description=cmd_transcribe.__doc__)
    transcribe.add_argument("wav", nargs="+", help="WAV files (any rate and channels)")
    _add_asr_options(transcribe)
    transcribe.add_argument("--store", help="folder of saved trees (their names can be said)")
    transcribe.add_argument("--json", action="store_true", help="one JSON line per file (the only output form)")
    transcribe.set_defaults(func=cmd_transcribe)


def add_grammar(commands) -> None:
    grammar = commands.add_parser("grammar", help="print the grammar as JSGF or a phrase list", description=cmd_grammar.__doc__)
    kind = grammar.add_mutually_exclusive_group()
    kind.add_argument("--jsgf", action="store_true", help="JSGF with every slot written out (the default)")
    kind.add_argument("--phrases", action="store_true", help="a JSON list of sentences plus [unk], for Vosk")
    kind.add_argument("--words", action="store_true", help="every word the grammar uses, one per line")
    grammar.add_argument("--store", help="folder of saved trees (their names can be said)")
    grammar.set_defaults(func=cmd_grammar)


def add_demo(commands) -> None:
    demo = commands.add_parser("demo", help="the thesis scenario end to end", description=cmd_demo.__doc__)
    demo.add_argument("--out", default="out/demo", help="folder for pictures, sessions and saved trees")
    demo.add_argument("--seed", type=int, default=0)
    demo.add_argument("--gui", action="store_true", help="show the arm in a window")
    demo.add_argument("--speech", action="store_true",
                      help="speak every operator line with espeak-ng into the recogniser (speech in the loop)")
    demo.set_defaults(func=cmd_demo)

