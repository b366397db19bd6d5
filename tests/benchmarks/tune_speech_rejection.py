"""Choose how out-of-grammar speech is told apart: the fit floor and the confidence it yields to.

Run with `.venv/bin/python tests/benchmarks/tune_speech_rejection.py`. It speaks the benchmark's
commands with *other* espeak-ng voices and rate than `bench_speech.py` uses, clean and at 10 dB,
plus room talk the benchmark does not contain, and prints, for a grid of `fit_floor` and `sure`
(`dialogue.speech.thresholds.Thresholds`), how much room talk would still be asked about as a command
and how many commands heard right would be asked again. The defaults in `Thresholds` were chosen
from this, so the benchmark stays a held-out measurement; so were the cepstral mean a recogniser
starts from (`cmn_start`: it prints where the mean settled) and the noise floor's bounds
(`floor_least`, `floor_most`). With --enrol, each voice is enrolled first (`dialogue.speech.adaptation`)
and heard with its adapted model, and it also prints the gap ceiling that such a recogniser's
hypotheses are held to and, for the gaps and scores at which its commands are applied without
asking, how many were right and wrong. docs/tuning.md keeps what it printed when the defaults were
chosen. Asserts nothing.
"""

from __future__ import annotations

import dataclasses
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_speech as bench  # noqa: E402

from dialogue.speech.audio import RATE, Audio  # noqa: E402
from dialogue.speech.endpoint import trim_to_speech  # noqa: E402
from dialogue.speech.listening import ANSWERS, DESTRUCTIVE, decide  # noqa: E402
from dialogue.speech.pocketsphinx_engine import PocketSphinxRecognizer  # noqa: E402
from dialogue.speech.thresholds import Thresholds  # noqa: E402
from dialogue.language.understanding import Understanding  # noqa: E402
from skills import load_registry  # noqa: E402

VOICES = ["en-gb-x-rp", "en-us-nyc+f2", "en-029", "en-gb-x-gbclan+m3"]
RATE_WPM = 160
DEFAULTS = Thresholds()  # the values the grids below are measured around
ROOM_TALK = [
    "shall we go for a walk after lunch", "the grandchildren are staying over this weekend",
    "i need to call the plumber about the sink", "have you fed the dog yet", "it looks like it is going to rain",
    "put the kettle on would you", "i cannot find the remote control", "what time does the pharmacy close",
    "my knee has been hurting all week", "we are out of milk and bread", "that film was far too long",
    "remember to water the plants", "the neighbours are having a party", "can you hear that noise outside",
    "i will have the soup please",
]


def main() -> None:
    enrol = "--enrol" in sys.argv  # each voice enrolled first and heard with its adapted model
    understanding = Understanding(load_registry(plugins=False), ["pick and place"])
    rng = np.random.default_rng(1)
    rows = []
    with tempfile.TemporaryDirectory(prefix="btuf-tune-") as scratch:
        folder = Path(scratch)
        if enrol:
            recognizers = {voice: bench.enrolled(voice, understanding, folder) for voice in VOICES}
        else:
            shared = PocketSphinxRecognizer(understanding.grammar)
            recognizers = {voice: shared for voice in VOICES}
        noises = {"white": rng.normal(0, 3000, RATE * 30), "babble": bench.babble_track(folder)}
        for condition in ("clean", "white", "babble"):
            for voice in VOICES:
                for i, command in enumerate(bench.COMMANDS):
                    clean = bench.speak(command, voice, RATE_WPM, folder / f"{voice}-{i}.wav").samples
                    samples = clean if condition == "clean" else bench.mix(clean, noises[condition], 10, rng)
                    rows.append(measure(recognizers[voice], understanding, Audio(samples, RATE, 1), condition, command))
        for voice in VOICES:
            for i, sentence in enumerate(ROOM_TALK):
                audio = bench.speak(sentence, voice, RATE_WPM, folder / f"talk-{voice}-{i}.wav")
                rows.append(measure(recognizers[voice], understanding, audio, "talk", None))
    if not enrol:
        print(f"the cepstral mean after these commands (Thresholds.cmn_start): {shared.decoder.get_cmn()}")
    talk = [r for r in rows if r["condition"] == "talk" and r["decision"] != "repeat"]
    print(f"room talk asked about or applied with no garbage path: {len(talk)} of {len(ROOM_TALK) * len(VOICES)}")
    if enrol:
        ceilings(rows, talk)
        applying(rows)
    for floor in np.arange(0.10, 0.52, 0.02):
        for sure in (0.4, 0.5, 0.6, 1.01):
            report(f"fit_floor {floor:.2f} sure {sure:.2f}", rows, talk,
                   lambda r: r["fit"] is not None and r["fit"] < floor and r["confidence"] < sure)


def ceilings(rows, talk) -> None:
    """For adapted models: the gap ceiling beside the fit floor (`Thresholds.adapted_gap_ceiling`), read below
    a confidence of `adapted_sure`."""
    floor, sure = DEFAULTS.fit_floor, DEFAULTS.adapted_sure
    for ceiling in np.arange(0.20, 0.42, 0.02):
        report(f"fit_floor {floor:.2f} and a gap ceiling of {ceiling:.2f} below {sure}", rows, talk,
               lambda r: r["fit"] is not None and r["confidence"] < sure and (r["fit"] < floor or r["gap"] > ceiling))


def applying(rows) -> None:
    """For adapted models: which commands are applied without asking (`Thresholds.adapted_apply`, `adapted_apply_gap`
    and `adapted_high_gap`), against the score alone at `apply` and `high`."""
    high, apply = DEFAULTS.high, DEFAULTS.apply
    asked = [r for r in rows if r["condition"] != "talk" and r["decision"] != "repeat" and not r["answer"]]

    def line(label, applied) -> None:
        right = sum(applied(r) and r["right"] for r in asked)
        print(f"{label}: of {len(asked)} commands not asked again, applied without asking {right} right and "
              f"{sum(applied(r) for r in asked) - right} wrong")

    line(f"the score alone at apply {apply} and high {high}",
         lambda r: r["confidence_decided"] >= (high if r["destructive"] else apply))
    for sure in (0.65, 0.75, 0.85):
        for gap in np.arange(0.10, 0.18, 0.02):
            for destructive_gap in (gap - 0.04, gap - 0.02, gap):
                line(f"score {sure:.2f}, gap {gap:.2f}, destructive gap {destructive_gap:.2f}",
                     lambda r: r["confidence_decided"] >= (high if r["destructive"] else sure)
                     or (r["as_heard"] and r["gap"] <= (destructive_gap if r["destructive"] else gap)))


def report(label: str, rows, talk, rejected) -> None:
    """One line: how much room talk a rule still lets be asked about, and how many commands heard right it turns away."""
    kept = sum(not rejected(r) for r in talk) / (len(ROOM_TALK) * len(VOICES))
    lost = {c: lost_share(rows, c, rejected) for c in ("clean", "white", "babble")}
    print(f"{label}: room talk still asked about {100 * kept:4.1f}% | commands heard right and turned away: "
          + ", ".join(f"{c} {100 * v:.1f}%" for c, v in lost.items()))


def measure(recognizer, understanding, audio, condition, command) -> dict:
    hypothesis = recognizer.recognise(trim_to_speech(audio))
    heard = decide(dataclasses.replace(hypothesis, fit=None), understanding)  # the decision without the garbage path
    right = command is not None and heard.intents == understanding.parse(command).intents
    kinds = {intent["intent"] for intent in heard.intents}
    return {"condition": condition, "exact": right and heard.decision != "repeat", "right": right,
            "decision": heard.decision, "confidence": hypothesis.confidence, "fit": hypothesis.fit, "gap": hypothesis.gap,
            "confidence_decided": heard.confidence, "destructive": bool(kinds & DESTRUCTIVE),
            "answer": bool(kinds) and kinds <= ANSWERS, "as_heard": heard.text == hypothesis.text}


def lost_share(rows, condition, rejected) -> float:
    right = [r for r in rows if r["condition"] == condition and r["exact"]]
    return sum(rejected(r) for r in right) / max(1, len(right))


if __name__ == "__main__":
    main()
