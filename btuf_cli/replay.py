"""`btuf replay` and `btuf transcribe`: a recorded session run again, and WAV files heard, for tools and tests."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import Any

from btuf import BTUFError, JournalDamaged, files
from btuf.safe_files import check_writable

from .common import (EXIT_ERROR, EXIT_FAILED, EXIT_OK, add_asr_options, add_store_option, add_world_options,
                     print_input, print_turn, registry, report_json, store, with_repair_hint)
from .live import Watch, add_view_options


def session_report(manager, result, tree_path: Path, transcript: str, scenario: str) -> dict[str, Any]:
    """The session report of `btuf replay --json` (DESIGN.md §6)."""
    summary = manager.summary()
    return {
        "transcript": transcript,
        "scenario": scenario,
        "dialogue": [dict(turn.to_json(), line=line.number) for line, turn in result.turns],
        "ac": summary["ac"], "turns": summary["turns"], "tbtn": summary["tbtn"], "runs": summary["runs"],
        "rc": summary["rc"], "outcome": summary["outcome"],
        "run_reports": [report_json(r) for r in manager.run_reports],
        "tree": str(tree_path),
        "check": {"checked": result.checked, "passed": not result.failures, "failures": result.failures},
    }


def cmd_replay(args: argparse.Namespace) -> int:
    """Replay a transcript through the dialogue manager, as 'btuf chat' would run it."""
    from dialogue.session import SessionOptions, run_transcript
    from dialogue.speech.recognition import speaker_model_for

    speaker_model_for(args.asr, args.speaker)  # said now, not at the transcript's first audio line
    if args.whisper_model:  # the session builds its recogniser later, from the environment's model
        os.environ["BTUF_WHISPER_MODEL"] = args.whisper_model
    skills = registry()
    start = files.load(args.tree, skills) if args.tree else None
    session = Path(args.session) if args.session else Path("out") / "replay" / Path(args.transcript).stem
    echo = not args.json
    if args.out:
        check_writable(args.out)  # a device, FIFO, folder or link is refused before the replay, not after it
    watch = Watch.from_args(args, skills, out=sys.stderr if args.json else sys.stdout)
    narrate = (lambda line: print(f"    {line}", flush=True)) if echo else None
    options = SessionOptions(session, scenario=args.scenario, seed=args.seed, store=store(args.store), start=start,
                             registry=skills, resume=args.resume, asr=args.asr, vosk_model=args.vosk_model,
                             speaker=args.speaker, narrate=watch.narrating(narrate), observer=watch.observer,
                             force=args.force)
    watch.begin(start, "Press Enter to start the replay.")
    try:
        manager, result = run_transcript(args.transcript, options, on_input=print_input if echo else None,
                                         on_turn=print_turn if echo else None)
        watch.end("Press Enter to close the view.")
    except JournalDamaged as error:
        raise with_repair_hint(error, f"btuf session repair --folder {session}") from None
    finally:
        watch.close()
    tree_path = files.save(manager.tree, Path(args.out) if args.out else manager.session.file("final.yaml"))
    report = session_report(manager, result, tree_path, args.transcript, args.scenario)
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
    return EXIT_FAILED if args.check and result.failures else EXIT_OK


def cmd_transcribe(args: argparse.Namespace) -> int:
    """Recognise WAV files with the grammar: one JSON line per file (DESIGN.md §6)."""
    from dialogue.language.understanding import Understanding
    from dialogue.speech.audio import read_wav
    from dialogue.speech.endpoint import trim_to_speech
    from dialogue.speech.listening import decide
    from dialogue.speech.recognition import make_recognizer

    understanding = Understanding(registry(), store(args.store).names())
    recognizer = make_recognizer(args.asr, understanding, args.vosk_model, args.speaker, whisper_model=args.whisper_model,
                                 note=lambda line: print(line, file=sys.stderr))
    status = EXIT_OK
    for path in args.wav:
        try:
            hypothesis = recognizer.recognise(trim_to_speech(read_wav(path)))
        except BTUFError as error:  # this file is said to be bad; the others are still heard
            print(json.dumps({"file": path, "error": error.message}), flush=True)
            status = EXIT_ERROR
            continue
        heard = decide(hypothesis, understanding)
        fit, gap = (None if x is None else round(x, 4) for x in (hypothesis.fit, hypothesis.gap))
        print(json.dumps({"file": path, "text": hypothesis.text, "confidence": round(hypothesis.confidence, 4),
                          "fit": fit, "gap": gap, "intents": heard.intents, "understood_as": heard.text,
                          "decision": heard.decision}), flush=True)
    return status


def add_commands(commands) -> None:
    rep = commands.add_parser("replay", help="run a transcript through the dialogue", description=cmd_replay.__doc__,
                              epilog="Exit status 2 when --check finds a reply that does not match.")
    rep.add_argument("transcript", help="a text file, one operator input per line")
    add_world_options(rep, gui=False)
    rep.add_argument("--tree", help="the tree to start from")
    add_store_option(rep, "folder for saved trees (default: your data folder)")
    rep.add_argument("--session", help="folder for the session's journal and pictures (default: out/replay/NAME); "
                                       "a new folder, or one BTUF made: nothing else in it is ever removed")
    rep.add_argument("--out", help="where to write the final tree (default: in the session folder)")
    rep.add_argument("--resume", action="store_true", help="continue the session in --session (after a crash, say)")
    rep.add_argument("--force", action="store_true", help="saving over a saved tree replaces it without asking")
    add_asr_options(rep)
    rep.add_argument("--check", action="store_true", help="check the '<' expected replies")
    add_view_options(rep)
    rep.add_argument("--json", action="store_true", help="print the session report as JSON")
    rep.set_defaults(func=cmd_replay)

    transcribe = commands.add_parser("transcribe", help="recognise WAV files", description=cmd_transcribe.__doc__)
    transcribe.add_argument("wav", nargs="+", help="WAV files (any rate and channels)")
    add_asr_options(transcribe)
    add_store_option(transcribe)
    transcribe.add_argument("--json", action="store_true", help="one JSON line per file (the only output form)")
    transcribe.set_defaults(func=cmd_transcribe)
