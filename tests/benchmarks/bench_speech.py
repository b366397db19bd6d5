"""Speech benchmark: commands of every phrase kind, spoken by espeak-ng voices, clean and in noise.

Run with `make bench-speech` (or `.venv/bin/python tests/benchmarks/bench_speech.py [--quick] [--asr vosk] [--enrol]`).
With --enrol each voice first reads the enrolment sentences (grammars/enrolment.txt, clean, at
160 words a minute; none is a command) and is heard with its own adapted model (`btuf enrol`).
The corpus is made here, in a temporary folder, not committed:

* every command below, by 4 espeak-ng voices at 2 rates;
* each clean, and mixed with white noise and with babble (other espeak voices
  talking over each other) at 20, 10 and 5 dB SNR;
* out-of-grammar sentences (people talking in the room), clean.

Per condition it reports command accuracy (intents and every slot exact), how
often the decision was to apply, confirm or ask again, the real-time factor of
decoding, and the latency from the end of the utterance to the decision (p50,
p95): each utterance is fed to the recogniser 30 ms at a time on a clock that
runs as the speech does, as `btuf voice` feeds it from the microphone, so the
latency is the work left when the utterance has ended (see `as_spoken`). The
utterance ends 240 ms after the speech, where trimming puts it; the endpointer
waits 360 ms more before it is sure, which is not counted here. A command is
right when its intents and every slot are exact and it is applied or asked
about (not asked again). For
out-of-grammar speech: how often it would have become an edit (applied, or
asked about) and how often it was applied without asking. Asserts nothing.

Targets (issue 5): >= 97% clean, >= 93% at 10 dB, >= 85% at 5 dB; out-of-grammar
speech accepted as an edit <= 5% and never applied without a confirmation;
end of the utterance to reply p95 < 300 ms.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from dialogue.speech.audio import RATE, Audio, espeak, read_wav  # noqa: E402
from dialogue.speech.endpoint import FRAME, trim_to_speech  # noqa: E402
from dialogue.speech.listening import EDIT_KINDS, decide  # noqa: E402
from dialogue.speech.recognition import make_recognizer  # noqa: E402
from dialogue.language.understanding import Understanding  # noqa: E402
from skills import load_registry  # noqa: E402

COMMANDS = [
    "add reach object", "then grasp the object", "add free arm reach object and grasp object",
    "insert inspect object at position four", "put lift object before inspect object",
    "the task is done when the object is placed on the table", "check if obstacle removed otherwise remove obstacle",
    "make reach object robust check if object reached otherwise reach object", "remove step three",
    "remove the obstacle check", "undo", "redo", "execute", "run it", "try again", "stop", "save as pick and place",
    "load pick and place", "new tree", "show the tree", "what can you do", "yes", "no",
    "add place object further away", "move step two to position one", "add lift object", "add inspect object",
    "add place object", "help", "remove the last step", "add pick and place as an alternative",
]
OUT_OF_GRAMMAR = [
    "what a lovely day it is today", "did you see the football last night", "i think the kettle is boiling",
    "could you pass me the newspaper", "my daughter is coming to visit on sunday", "the bus was late again this morning",
    "where did i put my glasses", "let us have some tea in the garden", "the doctor said it was nothing serious",
    "turn the radio down a little",
]
BABBLE = [
    "the weather has been awful all week", "she bought three apples at the market", "we should paint the kitchen blue",
    "the train leaves at half past seven", "nobody knows where the cat went", "he plays the piano every evening",
]
VOICES = ["en-us", "en-gb", "en-us+f3", "en-gb-scotland"]
RATES = [140, 175]
SNRS = [20, 10, 5]
ENDPOINT = "--no-endpoint" not in sys.argv


def speak(text: str, voice: str, rate: int, path: Path) -> Audio:
    return read_wav(path) if path.exists() else espeak(text, path, voice, rate)


def mix(speech: np.ndarray, noise: np.ndarray, snr_db: float, rng: np.random.Generator) -> np.ndarray:
    """Speech plus a random stretch of `noise`, scaled to `snr_db`, with the noise also before and after."""
    pad = RATE // 4
    signal = np.concatenate([np.zeros(pad), speech.astype(float), np.zeros(pad)])
    start = rng.integers(0, max(1, len(noise) - len(signal)))
    piece = np.resize(noise[start:start + len(signal)].astype(float), len(signal))
    power = np.mean(speech.astype(float) ** 2)
    scale = np.sqrt(power / (10 ** (snr_db / 10)) / max(np.mean(piece ** 2), 1e-9))
    return np.clip(np.round(signal + piece * scale), -32768, 32767).astype(np.int16)


def babble_track(folder: Path) -> np.ndarray:
    voices = ["en-us", "en-gb", "en-us+f2", "en-gb-x-rp", "en-029", "en-us+m3"]
    tracks = [speak(text, voice, 160, folder / f"babble-{i}.wav").samples.astype(float)
              for i, (text, voice) in enumerate(zip(BABBLE, voices))]
    length = max(len(t) for t in tracks) * 2
    out = np.zeros(length)
    for i, track in enumerate(tracks):  # overlapping talkers, each starting at a different time
        offset = (i * length // (2 * len(tracks))) % (length - len(track))
        out[offset:offset + len(track)] += track
    return out


def enrolled(voice: str, understanding, folder: Path):
    """A PocketSphinx recogniser adapted to `voice` from the enrolment sentences (none is a command here)."""
    from dialogue.speech.adaptation import adapt
    from dialogue.speech.pocketsphinx_engine import PocketSphinxRecognizer
    from dialogue.speech.profiles import enrolment_sentences

    recordings = [(speak(sentence, voice, 160, folder / f"enrol-{voice}-{i}.wav"), sentence)
                  for i, sentence in enumerate(enrolment_sentences())]
    report = adapt(recordings, folder / f"speaker-{voice}")
    print(f"enrolled {voice}: {report}", file=sys.stderr, flush=True)
    return PocketSphinxRecognizer(understanding.grammar, folder / f"speaker-{voice}")


def as_spoken(recognizer, understanding, audio: Audio):
    """Decode `audio` as a microphone delivers it, 30 ms at a time, on a clock that runs as the speech does.

    Frame k arrives when the speaker has said it; its work starts then or when the work before it
    is done, whichever is later (so a recogniser that falls behind shows it). The latency is from
    the last sample's arrival to the decision: the last frames, the decoders' final step, a second
    pass when there is one, and deciding. Returns the hypothesis, the decision, the latency and
    the seconds of work in all.
    """
    stream, clock, busy = recognizer.stream(), 0.0, 0.0
    for start in range(0, len(audio.samples), FRAME):
        frame = audio.samples[start:start + FRAME]
        began = time.perf_counter()
        stream.feed(frame)
        took = time.perf_counter() - began
        clock, busy = max(clock, (start + len(frame)) / RATE) + took, busy + took
    began = time.perf_counter()
    hypothesis = stream.finish()
    heard = decide(hypothesis, understanding)
    took = time.perf_counter() - began
    end = len(audio.samples) / RATE
    return hypothesis, heard, max(clock, end) + took - end, busy + took


def percentile(values: list[float], p: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(p / 100 * (len(ordered) - 1)))] if ordered else float("nan")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--asr", choices=("pocketsphinx", "vosk"), default="pocketsphinx")
    parser.add_argument("--vosk-model")
    parser.add_argument("--quick", action="store_true", help="2 voices, 1 rate, clean and 10 dB only")
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--no-endpoint", action="store_true", help="decode whole files, noise before and after included")
    parser.add_argument("--enrol", action="store_true",
                        help="enrol each voice first (the enrolment sentences, clean, at 160 words a minute) and hear it "
                             "with its adapted model")
    args = parser.parse_args()
    voices, rates, snrs = (VOICES[:2], RATES[:1], [10]) if args.quick else (VOICES, RATES, SNRS)

    understanding = Understanding(load_registry(plugins=False), ["pick and place"])
    rng = np.random.default_rng(0)
    results: dict[str, dict] = {}
    with tempfile.TemporaryDirectory(prefix="btuf-speech-") as scratch:
        folder = Path(scratch)
        if args.enrol:
            recognizers = {voice: enrolled(voice, understanding, folder) for voice in voices}
        else:
            shared = make_recognizer(args.asr, understanding, args.vosk_model)
            recognizers = {voice: shared for voice in voices}
        white = rng.normal(0, 3000, RATE * 30)
        babble = babble_track(folder)
        conditions = [("clean", None, None)] + [(f"{kind} {snr} dB", noise, snr) for snr in snrs
                                                for kind, noise in (("white", white), ("babble", babble))]
        for name, noise, snr in conditions:
            rows = []
            for voice in voices:
                for rate in rates:
                    for i, command in enumerate(COMMANDS):
                        clean = speak(command, voice, rate, folder / f"{voice}-{rate}-{i}.wav")
                        samples = clean.samples if noise is None else mix(clean.samples, noise, snr, rng)
                        audio = trim_to_speech(Audio(samples, RATE, 1)) if ENDPOINT else Audio(samples, RATE, 1)
                        hypothesis, heard, latency, busy = as_spoken(recognizers[voice], understanding, audio)
                        want = understanding.parse(command).intents
                        # Right: taken as the command that was said, applied or asked about; asked again is not right.
                        rows.append({"voice": voice, "rate": rate, "command": command, "heard": hypothesis.text,
                                     "exact": heard.decision != "repeat" and heard.intents == want,
                                     "decision": heard.decision, "rtf": busy / audio.seconds, "latency": latency})
            results[name] = summarise(rows)
            results[name]["by_voice"] = {v: round(100 * statistics.mean(r["exact"] for r in rows if r["voice"] == v), 1)
                                         for v in voices}
            results[name]["misheard"] = [(r["command"], r["heard"]) for r in rows if not r["exact"]][:8]
            if not args.json:
                report(name, results[name])
        oog = []
        for voice in voices:
            for i, sentence in enumerate(OUT_OF_GRAMMAR):
                audio = speak(sentence, voice, rates[0], folder / f"oog-{voice}-{i}.wav")
                heard = decide(recognizers[voice].recognise(trim_to_speech(audio) if ENDPOINT else audio), understanding)
                is_edit = bool({intent["intent"] for intent in heard.intents} & EDIT_KINDS)
                oog.append({"heard": heard.heard, "decision": heard.decision, "edit": is_edit})
        results["out of grammar"] = {
            "n": len(oog),
            "accepted_as_edit_pct": round(100 * sum(o["edit"] and o["decision"] != "repeat" for o in oog) / len(oog), 1),
            "applied_edit_without_asking_pct": round(100 * sum(o["edit"] and o["decision"] == "apply" for o in oog) / len(oog), 1),
            "any_command_applied_pct": round(100 * sum(o["decision"] == "apply" for o in oog) / len(oog), 1),
        }
    if args.json:
        print(json.dumps(results))
    else:
        o = results["out of grammar"]
        print(f"\nout of grammar ({o['n']} sentences): accepted as an edit {o['accepted_as_edit_pct']}% "
              f"(target <= 5%), edits applied without asking {o['applied_edit_without_asking_pct']}% (target 0%), "
              f"any command applied {o['any_command_applied_pct']}%")


def summarise(rows: list[dict]) -> dict:
    n = len(rows)
    return {
        "n": n,
        "accuracy_pct": round(100 * sum(r["exact"] for r in rows) / n, 1),
        "apply_pct": round(100 * sum(r["decision"] == "apply" for r in rows) / n, 1),
        "confirm_pct": round(100 * sum(r["decision"] == "confirm" for r in rows) / n, 1),
        "repeat_pct": round(100 * sum(r["decision"] == "repeat" for r in rows) / n, 1),
        "wrong_applied_pct": round(100 * sum(r["decision"] == "apply" and not r["exact"] for r in rows) / n, 1),
        "rtf_median": round(statistics.median(r["rtf"] for r in rows), 3),
        "latency_p50_ms": round(1000 * percentile([r["latency"] for r in rows], 50)),
        "latency_p95_ms": round(1000 * percentile([r["latency"] for r in rows], 95)),
    }


def report(name: str, s: dict) -> None:
    voices = ", ".join(f"{v} {p}%" for v, p in s["by_voice"].items())
    print(f"{name:>14}: accuracy {s['accuracy_pct']:5.1f}% of {s['n']} ({voices}) | apply {s['apply_pct']}%, "
          f"confirm {s['confirm_pct']}%, repeat {s['repeat_pct']}%, wrong and applied {s['wrong_applied_pct']}% | "
          f"RTF {s['rtf_median']} | latency p50 {s['latency_p50_ms']} ms, p95 {s['latency_p95_ms']} ms", flush=True)


if __name__ == "__main__":
    main()
