"""Every speech engine side by side on one corpus: a neural voice and espeak-ng voices, clean and in noise.

    .venv/bin/python tests/benchmarks/bench_speech_engines.py [--half tuning|reported] [--engines whisper,pocketsphinx]
        [--vosk-model DIR] [--conditions "clean,babble 10 dB"] [--voices neural|espeak|all]
        [--whisper-context 5] [--whisper-steering constrained|rescore] [--tune]

The corpus is tests/benchmarks/speech_voices.py's, made in a temporary folder.
Each engine runs in its own process (so its ready time and peak memory are its
own), hearing each utterance as `btuf voice` would (bench_speech's `as_spoken`,
trimmed to its speech), and the existing decision (`dialogue.speech.listening.decide`)
says apply, confirm or ask again. Per condition and kind of voice it reports:
right (the intents and every slot exact, applied or confirmed), applied right,
confirmed, asked again, wrong and applied; for room talk (clean and babble 10 dB),
how often it became an edit question and how often anything was applied;
the real-time factor, end of speech to decision p50 / p95, ready time and
peak memory. `--tune` (tuning half only) chooses Whisper's confidence
sharpness and rejection gap from the raw scores. Asserts nothing.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1]))
sys.path.insert(0, str(HERE))

from bench_speech import as_spoken, percentile  # noqa: E402
from speech_voices import CONDITIONS, VOICES, corpus, noisy  # noqa: E402
from dialogue.speech.audio import RATE, Audio  # noqa: E402
from dialogue.speech.endpoint import trim_to_speech  # noqa: E402
from dialogue.speech.listening import EDIT_KINDS, decide  # noqa: E402
from dialogue.speech.recogniser import Hypothesis  # noqa: E402
from dialogue.speech.thresholds import Thresholds  # noqa: E402
from dialogue.language.understanding import Understanding  # noqa: E402
from skills import load_registry  # noqa: E402

TALK_CONDITIONS = ("clean", "babble 10 dB")


def understanding() -> Understanding:
    return Understanding(load_registry(plugins=False), ["pick and place"])


def sayable(lang: Understanding):
    """Whether a tuning sentence can be told right from wrong and said to a recogniser: the parser reads it on an empty
    tree (else the benchmark would want no intents of a right command), and it is a sentence of the speech grammar,
    which leaves out the joiners and politeness ("after that reach for the object") as both recognisers do."""
    from dialogue.speech.grammar_steering import WordAutomaton

    automaton = WordAutomaton(lang.grammar)
    return lambda text: bool(lang.parse(text).intents) and automaton.contains(text.split())


def make_engine(name: str, args, grammar_source: Understanding):
    if name == "whisper":
        from dialogue.speech.whisper_engine import WhisperRecognizer, WhisperSettings

        chosen = {"steering": args.whisper_steering, "nearest_always": args.whisper_nearest_always or None,
                  "corrections": args.whisper_corrections,
                  "threads": args.whisper_threads}
        settings = WhisperSettings(**{k: v for k, v in chosen.items() if v is not None})
        thresholds = Thresholds(**({"whisper_context_seconds": args.whisper_context} if args.whisper_context else {}))
        return WhisperRecognizer(grammar_source.grammar, args.whisper_model, settings, thresholds)
    from dialogue.speech.recognition import make_recognizer

    return make_recognizer(name, grammar_source, args.vosk_model)


def worker(args) -> None:
    """Decode the whole corpus with one engine; one JSON object out (rows, ready seconds, peak memory)."""
    lang = understanding()
    began, began_cpu = time.perf_counter(), time.process_time()
    engine = make_engine(args.worker, args, lang)
    ready, ready_cpu = time.perf_counter() - began, time.process_time() - began_cpu
    with tempfile.TemporaryDirectory(prefix="btuf-voices-") as scratch:
        utterances, noises = corpus(args.half, lang.grammar, Path(args.cache or scratch), reads=sayable(lang))
    wanted_voices = {"all": ("neural", "espeak"), "neural": ("neural",), "espeak": ("espeak",)}[args.voices]
    conditions = [c for c in CONDITIONS if not args.conditions or c[0] in args.conditions.split(",")]
    rows = []
    for name, kind, snr in conditions:
        rng = np.random.default_rng(sum(map(ord, name)))  # the same noise draws for every engine
        for u in utterances:
            if u.voice.kind not in wanted_voices or (not u.command and name not in TALK_CONDITIONS):
                continue
            audio = trim_to_speech(Audio(noisy(u, kind, snr, noises, rng), RATE, 1))
            hypothesis, heard, latency, busy = as_spoken(engine, lang, audio)
            row = {"condition": name, "kind": u.voice.kind, "voice": u.voice.label, "text": u.text, "command": u.command,
                   "heard": hypothesis.text, "decision": heard.decision, "latency": latency, "rtf": busy / max(audio.seconds, 0.1),
                   "intents": heard.intents, "want": lang.parse(u.text).intents if u.command else None}
            row["hyp"] = {"text": hypothesis.text, "confidence": hypothesis.confidence, "fit": hypothesis.fit,
                          "gap": hypothesis.gap, "adapted": hypothesis.adapted, "engine": hypothesis.engine}
            if args.worker == "whisper":
                row["raw"] = dict(engine.last) if hypothesis.text else None
                row["cpu"], row["calls"] = engine.last.get("cpu"), engine.last.get("calls")
            rows.append(row)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    json.dump({"engine": args.worker, "ready_s": ready, "ready_cpu_s": ready_cpu, "peak_mb": peak, "rows": rows}, sys.stdout, default=str)


def right(row) -> bool:
    return row["decision"] != "repeat" and row["intents"] == row["want"]


def _with_engines(results: dict) -> dict:
    """Runs saved before hypotheses named their engine: each named after the worker that heard it."""
    for name, data in results.items():
        for row in data["rows"]:
            if row.get("hyp"):
                row["hyp"].setdefault("engine", data.get("engine", name))
    return results


def redecide(rows: list[dict], lang: Understanding, t: Thresholds) -> list[dict]:
    """Rows decided again with other thresholds, from what the engine heard (Whisper's confidence from its raw scores)."""
    from dialogue.speech.whisper_engine import whisper_confidence

    out = []
    for row in rows:
        hyp = row.get("hyp")
        if hyp is None or not hyp["text"]:
            out.append(row)
            continue
        raw = row.get("raw")
        confidence = (whisper_confidence(raw["score"], raw["tokens"], raw["no_speech"], raw["gap"], t, raw.get("corrected", True)) if raw
                      else hyp["confidence"])
        heard = decide(Hypothesis(hyp["text"], confidence, fit=hyp["fit"], gap=hyp["gap"], adapted=hyp["adapted"],
                                  engine=hyp.get("engine", "")), lang,
                       thresholds=t)
        out.append(dict(row, decision=heard.decision, intents=json.loads(json.dumps(heard.intents, default=str))))
    return out


def summary(rows: list[dict]) -> dict:
    commands = [r for r in rows if r["command"]]
    talk = [r for r in rows if not r["command"]]
    n = max(len(commands), 1)
    pct = lambda k: round(100 * k / n, 1)  # noqa: E731
    out = {"n": len(commands),
           "right": pct(sum(right(r) for r in commands)),
           "applied_right": pct(sum(right(r) and r["decision"] == "apply" for r in commands)),
           "confirmed": pct(sum(r["decision"] == "confirm" for r in commands)),
           "asked_again": pct(sum(r["decision"] == "repeat" for r in commands)),
           "wrong_applied": pct(sum(r["decision"] == "apply" and not right(r) for r in commands)),
           "rtf": round(statistics.median(r["rtf"] for r in rows), 3) if rows else None,
           "p50_ms": round(1000 * percentile([r["latency"] for r in rows], 50)),
           "p95_ms": round(1000 * percentile([r["latency"] for r in rows], 95))}
    cpu = [r["cpu"] for r in rows if r.get("cpu") is not None]
    if cpu:  # CPU seconds of the decode itself (time.process_time): what the load on the machine does not change
        out["cpu_ms"] = f"{round(1000 * percentile(cpu, 50))} / {round(1000 * percentile(cpu, 95))}"
        out["calls"] = round(statistics.mean(r["calls"] for r in rows if r.get("calls") is not None), 2)
    if talk:
        edit = lambda r: bool({i["intent"] for i in r["intents"]} & EDIT_KINDS)  # noqa: E731
        out["talk_n"] = len(talk)
        out["talk_asked"] = round(100 * sum(r["decision"] != "repeat" and edit(r) for r in talk) / len(talk), 1)
        out["talk_applied"] = round(100 * sum(r["decision"] == "apply" for r in talk) / len(talk), 1)
    return out


def table(results: dict) -> str:
    lines = ["| engine | voice | condition | n | right | applied right | confirmed | asked again | wrong & applied | room talk asked / applied | RTF | p50 / p95 ms | CPU ms p50 / p95 | decoder calls |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for engine, data in results.items():
        rows = data["rows"]
        for kind in ("neural", "espeak"):
            for name, _k, _s in CONDITIONS:
                part = [r for r in rows if r["kind"] == kind and r["condition"] == name]
                if not part:
                    continue
                s = summary(part)
                talk = f"{s['talk_asked']}% / {s['talk_applied']}% of {s['talk_n']}" if "talk_n" in s else ""
                lines.append(f"| {engine} | {kind} | {name} | {s['n']} | {s['right']}% | {s['applied_right']}% | {s['confirmed']}% | "
                             f"{s['asked_again']}% | {s['wrong_applied']}% | {talk} | {s['rtf']} | {s['p50_ms']} / {s['p95_ms']} | "
                             f"{s.get('cpu_ms', '')} | {s.get('calls', '')} |")
        lines.append(f"| {engine} | ready {data['ready_s']:.2f} s ({data.get('ready_cpu_s', float('nan')):.2f} s CPU), peak memory "
                     f"{data['peak_mb']:.0f} MB | | | | | | | | | | | | |")
    return "\n".join(lines)


def worst_wrong_applied(rows: list[dict]) -> float:
    """The highest wrong-and-applied rate of any condition and kind of voice."""
    parts = {(r["condition"], r["kind"]) for r in rows if r["command"]}
    return max(summary([r for r in rows if (r["condition"], r["kind"]) == p])["wrong_applied"] for p in parts)


class Remembered:
    """An Understanding whose parses on an empty tree are remembered: deciding again under other thresholds parses the
    same words every time, and the grids below decide the same rows some hundred times."""

    def __init__(self, lang: Understanding) -> None:
        self._lang, self._parses = lang, {}

    def parse(self, text, tree=None):
        if tree is not None:
            return self._lang.parse(text, tree)
        if text not in self._parses:
            self._parses[text] = self._lang.parse(text)
        return self._parses[text]

    def __getattr__(self, name):
        return getattr(self._lang, name)


def tune(results: dict, lang: Understanding) -> Thresholds:
    """Thresholds chosen on the tuning half: the shared apply / high levels (and PocketSphinx's fit floor) that keep
    PocketSphinx's wrong-and-applied at most 1% in every condition and kind of voice, with the level an answer is
    taken at; then Whisper's sharpness, its factor for an overruled decode, its rejection gap and (no lower) the
    answer level under them; among those that also keep room talk never
    applied and asked at most 5%, the one that hears the most commands right, then applies the most (if none keeps to all that, the one
    with the lowest worst wrong-and-applied)."""
    lang = Remembered(lang)

    def fits(rows, t):
        decided = redecide(rows, lang, t)
        s, worst = summary(decided), worst_wrong_applied(decided)
        ok = worst <= 1.0 and s.get("talk_applied", 0) == 0 and s.get("talk_asked", 0) <= 5.0
        return ((True, s["right"], s["applied_right"]) if ok else (False, -worst, s["right"])), s, worst

    def search(engine, grid):
        best = None
        for t in grid:
            key, s, worst = fits(results[engine]["rows"], t)
            print(f"{engine} {changed(t)}: right {s['right']}% applied right {s['applied_right']}% "
                  f"worst wrong&applied {worst}% talk {s.get('talk_asked')}/{s.get('talk_applied')}", file=sys.stderr)
            if best is None or key > best[0]:
                best = (key, t)
        return best[1]

    base = Thresholds()
    if "pocketsphinx" in results:
        base = search("pocketsphinx", [dataclasses.replace(base, pocketsphinx_apply=apply, pocketsphinx_high=high,
                                                           fit_floor=floor, answer=answer)
                                       for apply in (0.55, 0.65, 0.75, 0.85, 0.9, 0.95) for high in (0.85, 0.9, 0.95, 0.98)
                                       for floor in (0.2, 0.25, 0.3) for answer in (0.05, 0.2, 0.5, 0.6, 0.7, 0.8) if high >= apply])
    if "whisper" in results:
        base = search("whisper", [dataclasses.replace(base, whisper_sharpness=sharpness, whisper_reject_gap=gap,
                                                      whisper_overruled=overruled, answer=answer)
                                  for sharpness in (0.0, 0.1, 0.25, 0.5, 1.0) for gap in (4.0, 6.0, 8.0, 10.0, 12.0)
                                  for overruled in (0.3, 0.5, 0.7, 1.0)
                                  for answer in (0.05, 0.2, 0.5, 0.6, 0.7, 0.8) if answer >= base.answer])
    return base


def changed(t: Thresholds) -> str:
    return ", ".join(f"{f.name}={getattr(t, f.name)}" for f in dataclasses.fields(t) if getattr(t, f.name) != f.default)


def retune(tuning: str, reported: str) -> None:
    """Thresholds chosen on a saved tuning run; both runs' tables, as decided with the defaults and with the choice."""
    lang = understanding()
    tuned, held_out = (_with_engines(json.loads(Path(path).read_text())) for path in (tuning, reported))
    chosen = tune(tuned, lang)
    print(f"Chosen on the tuning half: {changed(chosen) or 'the defaults'}\n")
    for title, results in (("Tuning half (chosen on these)", tuned), ("Reported half (held out)", held_out)):
        for label, t in (("defaults", Thresholds()), ("chosen", chosen)):
            decided = {engine: dict(data, rows=redecide(data["rows"], lang, t)) for engine, data in results.items()}
            print(f"### {title}, thresholds: {label}\n\n{table(decided)}\n")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--half", choices=("tuning", "reported"), default="reported")
    parser.add_argument("--engines", default="whisper,pocketsphinx")
    parser.add_argument("--vosk-model")
    parser.add_argument("--whisper-model")
    parser.add_argument("--whisper-context", type=float)
    parser.add_argument("--whisper-steering", choices=("constrained", "rescore", "both"))
    parser.add_argument("--whisper-nearest-always", action="store_true",
                        help="score the nearest sentences even when the constrained decode needed no correction")
    parser.add_argument("--whisper-corrections", type=int, help="tokens the constrained decode may overrule (default 1)")
    parser.add_argument("--whisper-threads", type=int, help="CTranslate2's intra_threads (default 2)")
    parser.add_argument("--conditions", default="")
    parser.add_argument("--voices", choices=("all", "neural", "espeak"), default="all")
    parser.add_argument("--tune", action="store_true")
    parser.add_argument("--cache", help="keep the synthesised corpus in this folder (reused between runs)")
    parser.add_argument("--save", help="write every row as JSON here")
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    parser.add_argument("--retune", nargs=2, metavar=("TUNING_JSON", "REPORTED_JSON"),
                        help="no decoding: choose thresholds on a saved tuning run, and report a saved reported run with them")
    args = parser.parse_args()
    if args.retune:
        return retune(*args.retune)
    if args.worker:
        return worker(args)
    engines = [e for e in args.engines.split(",") if e != "vosk" or args.vosk_model]
    results = {}
    scratch = tempfile.TemporaryDirectory(prefix="btuf-voices-")
    passed = sys.argv[1:] + ([] if args.cache else ["--cache", scratch.name])
    for engine in engines:
        done = subprocess.run([sys.executable, __file__, "--worker", engine, *passed], capture_output=True, text=True)
        if done.returncode != 0:
            print(f"{engine} failed:\n{done.stderr[-2000:]}", file=sys.stderr)
            continue
        results[engine] = json.loads(done.stdout)
    scratch.cleanup()
    lang = understanding()
    if args.tune:
        chosen = tune(results, lang)
        print(f"chosen on the tuning half: {changed(chosen)}")
        for engine in list(results):
            results[f"{engine} (tuned)"] = dict(results[engine], rows=redecide(results[engine]["rows"], lang, chosen))
    if args.save:
        Path(args.save).write_text(json.dumps(results, default=str))
    print(table(results))


if __name__ == "__main__":
    main()
