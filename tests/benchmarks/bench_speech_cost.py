"""What a Whisper command costs, in CPU seconds, and what the recogniser's start costs, part by part.

    .venv/bin/python tests/benchmarks/bench_speech_cost.py [--count 40] [--threads 1] [--cache /tmp/voices]
        [--variants 2:1,3:1,5:1,10:1,5:4:always] [--half tuning]

The machine is shared, so wall time says little: this measures `time.process_time`
(CPU seconds of this process, CTranslate2's threads included, with
`intra_threads` fixed) and counts decoder calls, which the load does not change.
The variants are decoded interleaved, utterance by utterance, so a burst of load
on the machine falls on all of them alike. Utterances: the first `--count`
commands of the engines benchmark corpus (tests/benchmarks/speech_voices.py),
neural voice, half clean and half in babble at 10 dB. Asserts nothing.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1]))
sys.path.insert(0, str(HERE))

from bench_speech import percentile  # noqa: E402
from bench_speech_engines import sayable, understanding  # noqa: E402
from speech_voices import corpus, noisy  # noqa: E402
from dialogue.speech.audio import RATE, Audio  # noqa: E402
from dialogue.speech.endpoint import trim_to_speech  # noqa: E402


def cpu(action):
    began, wall = time.process_time(), time.perf_counter()
    value = action()
    return value, time.process_time() - began, time.perf_counter() - wall


def start_costs(lang, threads: int) -> None:
    """Each part of the recogniser's start, CPU and wall seconds."""
    import dialogue.speech.whisper_model as whisper_model

    _, c, w = cpu(lambda: __import__("ctranslate2"))
    print(f"| import ctranslate2 | {c:.3f} | {w:.3f} |")
    from dialogue.speech.whisper_model import WhisperTokens, _sha256_of, check_model, whisper_model_dir
    import ctranslate2
    from dialogue.speech.grammar_steering import WordAutomaton

    folder, sha256 = whisper_model_dir()
    _, c, w = cpu(lambda: _sha256_of(folder / "model.bin"))
    print(f"| SHA-256 of model.bin (first start, or after it changed) | {c:.3f} | {w:.3f} |")
    check_model(folder, sha256)
    whisper_model._CHECKED.clear()
    _, c, w = cpu(lambda: check_model(folder, sha256))
    print(f"| the verification remembered (later starts) | {c:.3f} | {w:.3f} |")
    for compute in ("int8", "float32"):
        _, c, w = cpu(lambda: ctranslate2.models.Whisper(str(folder), device="cpu", compute_type=compute, intra_threads=threads))
        print(f"| model load, {compute} | {c:.3f} | {w:.3f} |")
    _, c, w = cpu(lambda: WhisperTokens(folder / "tokenizer.json", False))
    print(f"| tokenizer | {c:.3f} | {w:.3f} |")
    _, c, w = cpu(lambda: WordAutomaton(lang.grammar))
    print(f"| grammar automaton | {c:.3f} | {w:.3f} |")
    _, c, w = cpu(lambda: lang.grammar.sentences())
    print(f"| grammar sentences for the nearest pass (read when the first command starts) | {c:.3f} | {w:.3f} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=40)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--half", default="tuning")
    parser.add_argument("--variants", default="2:1,3:1,5:1,10:1,3:1:3,5:4:always",
                        help="context seconds:corrections[:nearest sentences][:always], comma separated; "
                             "5:4:always is how it decoded before the cost was looked at")
    parser.add_argument("--cache")
    args = parser.parse_args()
    lang = understanding()
    from dialogue.speech.thresholds import Thresholds
    from dialogue.speech.whisper_engine import WhisperRecognizer, WhisperSettings

    print("| start, part | CPU s | wall s |\n|---|---|---|")
    start_costs(lang, args.threads)
    with tempfile.TemporaryDirectory() as scratch:
        utterances, noises = corpus(args.half, lang.grammar, Path(args.cache or scratch), reads=sayable(lang))
    commands = [u for u in utterances if u.command and u.voice.kind == "neural"][:args.count]
    rng = np.random.default_rng(7)
    clips = [trim_to_speech(Audio(noisy(u, *(("babble", 10) if i % 2 else (None, None)), noises, rng), RATE, 1)).samples
             for i, u in enumerate(commands)]
    variants = {}
    for spec in args.variants.split(","):
        parts = spec.split(":")
        context, corrections = float(parts[0]), int(parts[1])
        nearest = int(parts[2]) if len(parts) > 2 and parts[2].isdigit() else WhisperSettings.nearest
        always = parts[-1] == "always"
        engine = WhisperRecognizer(lang.grammar, settings=WhisperSettings(corrections=corrections, nearest_always=always,
                                                                          nearest=nearest, threads=args.threads),
                                   thresholds=Thresholds(whisper_context_seconds=context))
        engine.stream()
        engine.decode(clips[0])  # the first call allocates; not a command's cost
        variants[f"context {context:g} s, corrections {corrections}, nearest {nearest}" + (", nearest always" if always else "")] = engine
    measured = {name: [] for name in variants}
    for clip in clips:
        for name, engine in variants.items():
            encoded, encode_cpu, _ = cpu(lambda: engine.encode(clip))
            heard, total, wall = cpu(lambda: engine.decode(clip))
            measured[name].append((total, encode_cpu, engine.last.get("calls", 0), wall, heard.text))
    reference = next(iter(measured))
    print(f"\n{len(clips)} commands (neural voice, half clean, half babble 10 dB), intra_threads {args.threads}\n")
    print("| variant | CPU ms p50 / p95 / mean | encoder CPU ms p50 | decoder calls mean / max | wall ms p50 / p95 | "
          f"same words as the first variant |\n|---|---|---|---|---|---|")
    for name, rows in measured.items():
        total = [r[0] for r in rows]
        same = sum(r[4] == ref[4] for r, ref in zip(rows, measured[reference]))
        print(f"| {name} | {1000 * percentile(total, 50):.0f} / {1000 * percentile(total, 95):.0f} / "
              f"{1000 * statistics.mean(total):.0f} | {1000 * percentile([r[1] for r in rows], 50):.0f} | "
              f"{statistics.mean(r[2] for r in rows):.2f} / {max(r[2] for r in rows)} | "
              f"{1000 * percentile([r[3] for r in rows], 50):.0f} / {1000 * percentile([r[3] for r in rows], 95):.0f} | "
              f"{same} of {len(rows)} |")


if __name__ == "__main__":
    main()
