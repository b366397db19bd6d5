"""`btuf demo`: the thesis's experiment end to end, and its numbers beside Table 4.3's.

The two phases' transcripts ship with the `dialogue` package (`dialogue/demo/`),
so the demo runs the same from a checkout and from an installed wheel.
"""

from __future__ import annotations

import argparse
from importlib import resources
from pathlib import Path

from btuf import BTUFError, OwnedFolder, TreeStore

from .common import EXIT_OK, print_input, print_turn, registry

THESIS = {  # Table 4.3 of the thesis: BTUF, and the baseline BTCF
    "phase 1": {"ac": 9.3, "tbtn": 13.8, "rc": 1, "btcf_ac": 15.8},
    "phase 2": {"ac": 1.8, "tbtn": 17, "rc": 1, "btcf_ac": 11},
}


def demo_transcripts() -> list[tuple[str, str, Path]]:
    """(phase, scenario, transcript) for the two phases, in order."""
    folder = Path(str(resources.files("dialogue").joinpath("demo")))
    return [("phase 1", "base", folder / "phase1.txt"), ("phase 2", "obstacle", folder / "phase2.txt")]


def cmd_demo(args: argparse.Namespace) -> int:
    """The thesis scenario end to end: phase 1 taught by phrases, then phase 2 taught after a failure."""
    from dialogue.session import SessionOptions, run_transcript, speak_transcript

    skills = registry()
    out = Path(args.out)
    owned = OwnedFolder.claim(out)  # new, or made by an earlier demo; anything else there is refused
    owned.clean()  # only what an earlier demo wrote here goes; other files stay
    trees = TreeStore(out / "store", owned=owned.folder("store"))
    rows = []
    how = f"every operator line spoken by espeak-ng into the recogniser ({args.asr})" if args.speech else "typed phrases"
    print(f"BTUF demo: the thesis's experiment (§4.3), {how}, on the simulated arm, headless"
          + (" (with the arm shown)" if args.gui else "") + ".\n")
    for phase, scenario, transcript in demo_transcripts():
        print(f"== {phase.capitalize()}, '{scenario}' scenario ({transcript.name}) ==")
        owned.folder(phase.replace(" ", ""))  # recorded as the demo's, so the next demo cleans it
        options = SessionOptions(out / phase.replace(" ", ""), scenario=scenario, seed=args.seed, store=trees,
                                 gui=args.gui, registry=skills, asr=args.asr,
                                 narrate=lambda line: print(f"    {line}", flush=True), force=True)
        if args.speech:
            manager = speak_transcript(transcript, options,
                                       on_say=lambda text: print(f"> (says) {text}", flush=True),
                                       on_turn=lambda turn: print_turn(None, turn))
        else:
            manager, result = run_transcript(transcript, options, on_input=print_input, on_turn=print_turn)
            if result.failures:
                raise BTUFError(f"The demo's {phase} did not go as expected: {result.failures[0]}")
        rows.append((phase, manager.summary()))
        print()
    _print_table(rows)
    print(f"\nPictures and session journals: {out}/phase1, {out}/phase2. Saved trees: {trees.folder}.")
    return EXIT_OK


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
    demo = commands.add_parser("demo", help="the thesis scenario end to end", description=cmd_demo.__doc__)
    demo.add_argument("--out", default="out/demo", help="folder for pictures, sessions and saved trees: a new folder, or "
                                                         "one an earlier demo made (only its own files are replaced)")
    demo.add_argument("--seed", type=int, default=0, help="varies where the object and obstacle stand (default: 0)")
    demo.add_argument("--gui", action="store_true", help="show the arm in a window")
    demo.add_argument("--speech", action="store_true",
                      help="speak every operator line with espeak-ng into the recogniser (speech in the loop)")
    demo.add_argument("--asr", choices=("auto", "whisper", "pocketsphinx", "vosk"), default="auto",
                      help="the recogniser --speech hears with (default: auto, whisper when installed)")
    demo.set_defaults(func=cmd_demo)
