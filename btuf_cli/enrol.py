"""`btuf enrol NAME`: a speaker reads the enrolment sentences once, and PocketSphinx learns their voice.

The recordings come from the microphone (each sentence shown, then heard
until the speaker stops), from WAV files read in the sentences' order, or
from an espeak-ng voice (to try it, and for the speech benchmark). The
adapting is `dialogue.speech.adaptation`'s; this only gathers and reports.
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
from pathlib import Path

from btuf import BTUFError
from btuf.store import slug

from .common import EXIT_OK


def cmd_enrol(args: argparse.Namespace) -> int:
    """Adapt the recogniser to one speaker's voice from the enrolment sentences, read aloud once."""
    from dialogue.speech.adaptation import adapt, enrolment_sentences, require_tools, speakers_dir

    if not slug(args.name):
        raise BTUFError("A speaker needs a name with at least one letter or digit.")
    require_tools()  # said before anyone reads twenty sentences for nothing
    sentences = enrolment_sentences()
    with tempfile.TemporaryDirectory(prefix="btuf-enrol-") as scratch:
        if args.wav:
            recordings = _from_files(args.wav, sentences)
        elif args.espeak:
            recordings = _from_espeak(args.espeak, sentences, Path(scratch))
        else:
            recordings = _from_microphone(sentences)
        out = speakers_dir() / slug(args.name)
        print(f"Adapting the model to {len(recordings)} sentences ...", flush=True)
        report = adapt(recordings, out)
    print(f"Speaker '{args.name}' enrolled from {report['sentences']} sentences ({report['speech_seconds']} s of speech), "
          f"saved in {out}.\nUse it with: btuf voice --speaker {args.name}")
    return EXIT_OK


def _from_files(paths: list[str], sentences: list[str]):
    from dialogue.speech.audio import read_wav

    if len(paths) > len(sentences):
        raise BTUFError(f"There are {len(sentences)} enrolment sentences but {len(paths)} recordings; "
                        "give one WAV per sentence, in order ('btuf enrol --sentences' lists them).")
    return [(read_wav(path), sentence) for path, sentence in zip(paths, sentences)]


def _from_espeak(voice: str, sentences: list[str], folder: Path):
    from dialogue.speech.audio import espeak

    if shutil.which("espeak-ng") is None:
        raise BTUFError("--espeak needs espeak-ng (sudo apt-get install espeak-ng).")
    return [(espeak(sentence, folder / f"{i:02d}.wav", voice, 160), sentence) for i, sentence in enumerate(sentences)]


def _from_microphone(sentences: list[str]):
    from dialogue.speech.microphone import Endpointer, Microphone, MicrophoneError

    try:
        microphone = Microphone()
    except MicrophoneError as error:
        raise BTUFError(f"{error.message.split(';')[0]}. Record the sentences elsewhere ('btuf enrol --sentences' "
                        "lists them) and give the WAV files in order: btuf enrol NAME 01.wav 02.wav ...") from None
    print(f"Listening on '{microphone.name}'. Read each sentence aloud when it is shown, in your usual voice.\n")
    recordings, endpointer, frames = [], Endpointer(), microphone.frames()
    for number, sentence in enumerate(sentences, 1):
        print(f"{number}/{len(sentences)}: {sentence}", flush=True)
        endpointer.reset()
        for frame in frames:
            utterance = endpointer.feed(frame)
            if utterance is not None:
                print(f"  (heard {utterance.seconds:.1f} s)", flush=True)
                recordings.append((utterance, sentence))
                break
        else:
            raise BTUFError(f"The microphone stopped before sentence {number} was read; nothing was changed.")
    return recordings


def cmd_sentences() -> int:
    """Print the enrolment sentences, numbered, in the order they are read."""
    from dialogue.speech.adaptation import enrolment_sentences

    for number, sentence in enumerate(enrolment_sentences(), 1):
        print(f"{number:2}. {sentence}")
    return EXIT_OK


def add_commands(commands) -> None:
    enrol = commands.add_parser("enrol", help="teach the recogniser one speaker's voice",
                                description=cmd_enrol.__doc__,
                                epilog="Needs Debian's sphinxtrain, sphinxbase-utils and pocketsphinx packages.")
    enrol.add_argument("name", nargs="?", help="the speaker's name, given later as --speaker NAME")
    enrol.add_argument("wav", nargs="*", help="recordings of the sentences, in order (default: the microphone)")
    enrol.add_argument("--espeak", metavar="VOICE", help="let an espeak-ng voice read the sentences instead")
    enrol.add_argument("--sentences", action="store_true", help="only print the sentences to read")
    enrol.set_defaults(func=lambda args: cmd_sentences() if args.sentences else _named(args))


def _named(args: argparse.Namespace) -> int:
    if not args.name:
        raise BTUFError("Give the speaker a name: btuf enrol NAME (or btuf enrol --sentences to see what to read).")
    return cmd_enrol(args)
