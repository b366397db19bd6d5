"""The speech engines' benchmark corpus: a neural voice (hibari-tts) and espeak-ng voices, clean and in noise.

Two halves that share no text and no delivery:

* **tuning**: commands drawn from the grammar's own sentences (every kind of
  command), hibari's af_heart at speeds 0.9 and 1.1 with seeds 11 and 12,
  espeak-ng's en-us+m3 and en-029 (rate 150), and 10 room sentences;
* **reported**: the speech benchmark's 31 commands (tests/benchmarks/bench_speech.py),
  hibari at speeds 1.0 and 1.2 with seeds 21 and 22, espeak-ng's en-gb-x-rp and
  en-us-nyc (rate 165), and bench_speech's 10 out-of-grammar sentences.

Babble is other sentences in the same kind of voice talking over each other;
white noise is Gaussian. Both are mixed at 20, 10 and 5 dB SNR with
bench_speech's `mix` (noise also before and after the speech). Everything is
made in a folder the caller gives (a temporary one); nothing is committed.
"""

from __future__ import annotations

import random
import zlib
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_speech import COMMANDS, OUT_OF_GRAMMAR, mix  # noqa: E402
from dialogue.speech.audio import RATE, espeak, resample  # noqa: E402

__all__ = ["Utterance", "Voice", "VOICES", "tuning_commands", "ROOM_TALK_TUNING", "corpus", "babble_track", "CONDITIONS", "noisy"]

ROOM_TALK_TUNING = [
    "have you fed the dog yet", "i will ring my sister after lunch", "the heating is on far too high",
    "shall we watch the news at six", "there is a parcel for you at the door", "my knee has been aching all day",
    "we are out of milk again", "the window cleaner comes on thursday", "put the kettle on would you",
    "i cannot find the remote anywhere",
]
BABBLE_SENTENCES = [
    "the weather has been awful all week", "she bought three apples at the market", "we should paint the kitchen blue",
    "the train leaves at half past seven", "nobody knows where the cat went", "he plays the piano every evening",
]
CONDITIONS = [("clean", None, None)] + [(f"{kind} {snr} dB", kind, snr) for snr in (20, 10, 5) for kind in ("white", "babble")]


@dataclass(frozen=True)
class Voice:
    kind: str  # "neural" (hibari) or "espeak"
    name: str  # hibari: "heart"; espeak: the voice
    speed: float = 1.0  # hibari's speed, or espeak's words a minute
    seed: int = 0

    @property
    def label(self) -> str:
        return f"{self.name}@{self.speed:g}" + (f"#{self.seed}" if self.kind == "neural" else "")


VOICES = {
    "tuning": [Voice("neural", "heart", 0.9, 11), Voice("neural", "heart", 1.1, 12),
               Voice("espeak", "en-us+m3", 150), Voice("espeak", "en-029", 150)],
    "reported": [Voice("neural", "heart", 1.0, 21), Voice("neural", "heart", 1.2, 22),
                 Voice("espeak", "en-gb-x-rp", 165), Voice("espeak", "en-us-nyc", 165)],
}


@dataclass(frozen=True)
class Utterance:
    text: str
    voice: Voice
    samples: np.ndarray  # 16 kHz int16, clean
    command: bool  # False for room talk


def tuning_commands(grammar, count: int = 30, seed: int = 5, reads=None) -> list[str]:
    """Commands of every kind from the grammar's sentences, none of them among the reported ones, at most 10 words.

    `reads(text)` says whether the parser understands a sentence on an empty tree: the benchmark can only tell a
    command heard right from one that is not when the words said parse to something, so the others are left out.
    """
    reported = set(COMMANDS)
    pool = [s for s in grammar.sentences(per_command=40, seed=seed)
            if s not in reported and len(s.split()) <= 10 and (reads is None or reads(s))]
    by_kind: dict[str, list[str]] = {}
    for sentence in pool:  # the sample is generated kind by kind, so the first word groups them roughly
        by_kind.setdefault(sentence.split()[0], []).append(sentence)
    rng = random.Random(seed)
    picked: list[str] = []
    kinds = sorted(by_kind)
    while len(picked) < count and any(by_kind.values()):
        for kind in kinds:
            if by_kind[kind] and len(picked) < count:
                picked.append(by_kind[kind].pop(rng.randrange(len(by_kind[kind]))))
    return picked


class Speaker:
    """Says text in a voice as 16 kHz int16 samples, cached in `folder`."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self._hibari = None

    def say(self, text: str, voice: Voice) -> np.ndarray:
        path = self.folder / f"{voice.label}-{zlib.crc32(text.encode()):08x}.npy"  # stable across processes, unlike hash()
        if path.exists():
            return np.load(path)
        if voice.kind == "neural":
            if self._hibari is None:
                from hibari import Hibari

                self._hibari = Hibari(threads=1)
            audio = self._hibari(text, speed=voice.speed, seed=voice.seed)
            samples = resample(np.asarray(audio, dtype=np.float32) * 32767 * 0.5, self._hibari.sample_rate)
        else:
            samples = espeak(text, self.folder / "espeak.wav", voice.name, int(voice.speed)).samples
        np.save(path, samples)
        return samples


def babble_track(speaker: Speaker, kind: str) -> np.ndarray:
    """Six other sentences in voices of `kind`, overlapping, each starting at a different time."""
    if kind == "neural":
        voices = [Voice("neural", "heart", 0.8 + 0.1 * i, 100 + i) for i in range(6)]
    else:
        voices = [Voice("espeak", v, 160) for v in ("en-us", "en-gb", "en-us+f2", "en-gb-x-gbclan", "en-gb-scotland", "en-us+m3")]
    tracks = [speaker.say(text, voice).astype(float) for text, voice in zip(BABBLE_SENTENCES, voices)]
    length = max(len(t) for t in tracks) * 2
    out = np.zeros(length)
    for i, track in enumerate(tracks):
        offset = (i * length // (2 * len(tracks))) % (length - len(track))
        out[offset:offset + len(track)] += track
    return out


def corpus(half: str, grammar, folder: Path, reads=None) -> tuple[list[Utterance], dict[str, np.ndarray]]:
    """The utterances of one half (commands, then room talk) and its noises by name ("white", "babble neural", ...).
    `reads` as for `tuning_commands`."""
    speaker = Speaker(folder)
    texts = tuning_commands(grammar, reads=reads) if half == "tuning" else list(COMMANDS)
    talk = ROOM_TALK_TUNING if half == "tuning" else OUT_OF_GRAMMAR
    utterances = []
    for voice in VOICES[half]:
        utterances += [Utterance(text, voice, speaker.say(text, voice), True) for text in texts]
        utterances += [Utterance(text, voice, speaker.say(text, voice), False) for text in talk]
    rng = np.random.default_rng(0 if half == "tuning" else 1)
    noises = {"white": rng.normal(0, 3000, RATE * 30), "babble neural": babble_track(speaker, "neural"),
              "babble espeak": babble_track(speaker, "espeak")}
    return utterances, noises


def noisy(utterance: Utterance, kind: str | None, snr: float | None, noises: dict[str, np.ndarray], rng: np.random.Generator) -> np.ndarray:
    if kind is None:
        return utterance.samples
    noise = noises["white"] if kind == "white" else noises[f"babble {utterance.voice.kind}"]
    return mix(utterance.samples, noise, snr, rng)
