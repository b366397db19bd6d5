"""PocketSphinx's acoustic model adapted to one speaker, from a few sentences they read aloud.

The bundled US English model was trained on other people's voices; every
voice it has not heard sits a little off its Gaussians, and noise pushes it
further. A speaker reads the enrolment sentences once (grammars/enrolment.txt,
`btuf enrol`): sphinxtrain's Baum-Welch pass (`bw`) aligns each recording with
its sentence and counts how the speaker's sounds fall on the model's
Gaussians, and `map_adapt` moves the model towards them. MAP moves each
Gaussian only as far as there is data for it, so sounds the sentences lack
stay where they were. The result is a speaker profile (`dialogue.speech.profiles`):
a model folder that `PocketSphinxRecognizer(model=...)` loads instead of the bundled one.

The recordings are trimmed and cleaned exactly as the recogniser trims and
cleans what it hears (`dialogue.speech.cleaning`), so the model learns the speech it
will be given; each is learned a second time with the speaker's own other
sentences talking over it, for rooms where people talk. The tools come from
Debian's sphinxtrain, sphinxbase-utils (`sphinx_fe`) and pocketsphinx
(`pocketsphinx_mdef_convert`) packages; they are needed to enrol, not to listen. tests/benchmarks/bench_speech.py --enrol
measures what a profile does.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import struct
import subprocess
import tempfile
from pathlib import Path
from typing import Sequence

import numpy as np

from .audio import RATE, Audio
from .cleaning import clean
from .endpoint import speech_region, trim_to_speech
from .models import bundled_models, dictionary_path, in_dictionary, pronunciation
from .profiles import enrolment_sentences, profiles_dir
from .recogniser import RecognitionError
from .thresholds import Thresholds

__all__ = ["AdaptationError", "missing_tools", "require_tools", "adapt", "MIN_RECORDINGS",
           "enrolment_sentences", "speakers_dir"]

# The command line (btuf_cli/enrol.py) imports enrolment_sentences and speakers_dir from here; both live in `profiles`.
speakers_dir = profiles_dir

MIN_RECORDINGS = 10  # fewer sentences than this move the model too little, or the wrong way
# A recording this much shorter or longer per sound than speech can be is not its sentence.
SECONDS_PER_PHONE = (0.03, 0.4)
# Which of the speaker's other sentences talk over each one (`_talked_over`), and how loud the
# sentence is above them, in dB, in turn.
OVERLAP_OTHERS = (3, 7, 11)
OVERLAP_SNRS = (20, 10, 15)
# Debian package of each tool; bw and map_adapt live in sphinxtrain's own folder, not on PATH.
TOOLS = {"sphinx_fe": "sphinxbase-utils", "pocketsphinx_mdef_convert": "pocketsphinx", "bw": "sphinxtrain",
         "map_adapt": "sphinxtrain"}
TOOL_TIMEOUT = 300  # seconds; bw waits minutes for a file it cannot find instead of failing
SPHINXTRAIN_DIRS = ("/usr/lib/sphinxtrain", "/usr/local/lib/sphinxtrain", "/usr/libexec/sphinxtrain")


class AdaptationError(RecognitionError):
    """Enrolment that cannot be done, said in words; nothing is written."""


def _tool(name: str) -> str | None:
    found = shutil.which(name)
    if found:
        return found
    for folder in SPHINXTRAIN_DIRS:
        candidate = Path(folder) / name
        if candidate.is_file() and os.access(candidate, os.X_OK):
            return str(candidate)
    return None


def missing_tools() -> list[str]:
    """The Debian packages whose tools enrolment needs and this machine lacks."""
    return sorted({package for tool, package in TOOLS.items() if _tool(tool) is None})


def require_tools() -> None:
    """Refuse, with the line that installs them, when enrolment's tools are missing."""
    missing = missing_tools()
    if missing:
        raise AdaptationError(f"Enrolment needs sphinxtrain's tools: sudo apt-get install -y {' '.join(missing)}")


def adapt(recordings: Sequence[tuple[Audio, str]], out: Path, thresholds: Thresholds = Thresholds()) -> dict:
    """Adapt the bundled model to the speaker of `recordings` (audio, the sentence read) into `out`.

    The recordings are cleaned with `thresholds` as the recogniser that will load the profile
    cleans what it hears. `out` is replaced only when everything worked. Returns what was measured: the sentences used,
    their seconds of speech, and the Baum-Welch pass's mean log likelihood per frame.
    """
    if len(recordings) < MIN_RECORDINGS:
        raise AdaptationError(f"Enrolment needs at least {MIN_RECORDINGS} sentences read aloud; there were "
                              f"{len(recordings)}.")
    unknown = sorted({w for _, text in recordings for w in text.split() if not in_dictionary(w)})
    if unknown:
        raise AdaptationError(f"These words have no pronunciation, so their sentences cannot be used: {', '.join(unknown)}.")
    voices = [_voice(audio, text, i) for i, (audio, text) in enumerate(recordings, 1)]
    speech = [clean(voice, thresholds=thresholds) for voice in voices]
    texts = [text for _, text in recordings]
    refuse_copies(speech, texts)
    require_tools()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="btuf-enrol-") as scratch:
        work = Path(scratch)
        base = _trainable_base(work / "base")
        talked_over = _talked_over(voices, thresholds)
        counts, frames, log_likelihood = _count(work, base, speech + talked_over, texts + texts)
        report = {"sentences": len(recordings), "speech_seconds": round(sum(len(s) for s in speech) / RATE, 1),
                  "talked_over": len(talked_over), "frames": frames, "log_likelihood_per_frame": log_likelihood}
        _write_adapted(work, base, counts, out, report)
    return report


SAME_RECORDING = 0.985  # envelope correlation; different sentences read by one voice stay well below it
_ENVELOPE_POINTS = 200


def _envelope(samples: np.ndarray) -> np.ndarray | None:
    """The loudness over time (10 ms frames, log energy), at a fixed length and normalised: level and speed aside."""
    frame = RATE // 100
    count = len(samples) // frame
    if count < 10:
        return None
    frames = samples[: count * frame].astype(np.float64).reshape(count, frame)
    energy = np.log10(np.mean(frames ** 2, axis=1) + 1.0)
    curve = np.interp(np.linspace(0, count - 1, _ENVELOPE_POINTS), np.arange(count), energy)
    spread = curve.std()
    return None if spread == 0 else (curve - curve.mean()) / spread


def refuse_copies(speech: Sequence[np.ndarray], texts: Sequence[str], threshold: float = SAME_RECORDING) -> None:
    """`AdaptationError` naming the sentences when two recordings are (near) copies of one clip.

    Twenty copies of one clip for twenty sentences teach the model wrong sounds for every
    other sentence; such recordings are compared as normalised loudness curves before training.
    """
    curves = [_envelope(np.asarray(s)) for s in speech]
    for i in range(len(curves)):
        for j in range(i + 1, len(curves)):
            a, b = curves[i], curves[j]
            if a is None or b is None:
                continue
            near_length = min(len(speech[i]), len(speech[j])) >= 0.95 * max(len(speech[i]), len(speech[j]))
            if near_length and float(np.mean(a * b)) >= threshold:
                raise AdaptationError(
                    f"Recordings {i + 1} and {j + 1} sound the same, though they should be different sentences "
                    f"('{texts[i]}' and '{texts[j]}'). Read each sentence aloud once, in order, and give those "
                    "recordings; nothing was changed.")


def _talked_over(voices: list[np.ndarray], thresholds: Thresholds = Thresholds()) -> list[np.ndarray]:
    """Each recording again with three of the speaker's other sentences spoken over it, cleaned as heard.

    The model then also learns the voice as it comes through the cleaner in a room where people
    talk, which helps in babble and costs nothing in quiet (docs/tuning.md has the measurement).
    """
    out = []
    for i, voice in enumerate(voices):
        picked = dict.fromkeys((i + k) % len(voices) for k in OVERLAP_OTHERS)  # in order, each once
        others = [voices[j].astype(float) for j in picked if j != i]  # never the sentence itself
        talk = np.zeros(max(len(o) for o in others) + RATE)
        for j, other in enumerate(others):  # each starts a third of a second after the one before
            start = (j * RATE // 3) % (len(talk) - len(other))
            talk[start:start + len(other)] += other
        pad = RATE // 4  # the talk is heard before and after the sentence too, as the cleaner needs
        signal = np.concatenate([np.zeros(pad), voice.astype(float), np.zeros(pad)])
        noise = np.resize(talk, len(signal))
        snr = OVERLAP_SNRS[i % len(OVERLAP_SNRS)]
        noise *= np.sqrt(np.mean(voice.astype(float) ** 2) / 10 ** (snr / 10) / max(np.mean(noise ** 2), 1e-9))
        mixed = np.clip(np.round(signal + noise), -32768, 32767).astype(np.int16)
        out.append(clean(trim_to_speech(Audio(mixed, RATE, 1)).samples, thresholds=thresholds))
    return out


def _count(work: Path, base: Path, speech: list[np.ndarray], texts: list[str]) -> tuple[Path, int, float]:
    """Features of each recording (sphinx_fe), then the Baum-Welch counts of the model on them (bw)."""
    counts = work / "counts"
    counts.mkdir()
    ids = [f"s{i:03d}" for i in range(len(speech))]
    for utterance, samples in zip(ids, speech):
        samples.astype("<i2").tofile(counts / f"{utterance}.raw")
    (counts / "ids").write_text("\n".join(ids) + "\n")
    (counts / "words").write_text("".join(f"<s> {text} </s> ({utterance})\n" for utterance, text in zip(ids, texts)))
    _run(work, "sphinx_fe", "-argfile", base / "feat.params", "-samprate", str(RATE), "-c", counts / "ids",
         "-di", counts, "-do", counts, "-ei", "raw", "-eo", "mfc", "-raw", "yes")
    if not all((counts / f"{utterance}.mfc").is_file() for utterance in ids):
        raise AdaptationError("sphinx_fe did not make the features of every recording; nothing was changed.")
    log = _run(work, "bw", "-hmmdir", base, "-moddeffn", base / "mdef.txt", "-ts2cbfn", ".ptm.",
               "-feat", "1s_c_d_dd", "-svspec", "0-12/13-25/26-38", "-cmn", "current", "-agc", "none",
               "-dictfn", dictionary_path(), "-fdictfn", base / "noisedict", "-ctlfn", counts / "ids",
               "-lsnfn", counts / "words", "-cepdir", counts, "-cepext", "mfc", "-accumdir", counts)
    aligned = re.search(r"overall> stats (\d+) \(-?\d+\) (\S+)", log)
    if aligned is None or int(aligned.group(1)) == 0:
        raise AdaptationError("None of the recordings could be aligned with its sentence; nothing was changed.")
    return counts, int(aligned.group(1)), float(aligned.group(2))


def _write_adapted(work: Path, base: Path, counts: Path, out: Path, report: dict) -> None:
    """The MAP-adapted model (map_adapt) as a whole profile in `out`, which changes only once it is complete."""
    new = Path(tempfile.mkdtemp(prefix=f".{out.name}-", dir=out.parent))
    old = out.with_name(f".{out.name}-old")
    try:
        _run(work, "map_adapt", "-moddeffn", base / "mdef.txt", "-ts2cbfn", ".ptm.", "-meanfn", base / "means",
             "-varfn", base / "variances", "-mixwfn", base / "mixture_weights", "-tmatfn", base / "transition_matrices",
             "-accumdir", counts, "-mapmeanfn", new / "means", "-mapvarfn", new / "variances",
             "-mapmixwfn", new / "mixture_weights", "-maptmatfn", new / "transition_matrices")
        for name in ("mdef", "feat.params", "noisedict"):
            shutil.copy(base / name, new / name)
        (new / "speaker.json").write_text(json.dumps(report, indent=2) + "\n")
        shutil.rmtree(old, ignore_errors=True)
        if out.exists():
            out.rename(old)  # kept until the new profile is in place
        new.rename(out)
    finally:
        shutil.rmtree(new, ignore_errors=True)
        shutil.rmtree(old, ignore_errors=True)


def _voice(audio: Audio, text: str, number: int) -> np.ndarray:
    """A recording trimmed to its speech, as the recogniser would hear it, checked to be its sentence's length."""
    region = speech_region(audio.samples)
    if region is None:
        raise AdaptationError(f"Recording {number} ('{text}') has no speech in it; nothing was changed.")
    samples = audio.samples[region[0]:region[1]]
    phones = sum(len(pronunciation(w)) for w in text.split())
    seconds = len(samples) / RATE
    shortest, longest = (phones * s for s in SECONDS_PER_PHONE)
    if not shortest <= seconds <= longest + 1.0:
        raise AdaptationError(f"Recording {number} is {seconds:.1f} s long, which does not fit '{text}' "
                              f"({shortest:.1f} to {longest + 1.0:.1f} s); was it read in order? Nothing was changed.")
    return samples


def _run(work: Path, tool: str, *arguments) -> str:
    """Run one sphinxtrain tool; its chatter goes to a log, and only a failure is said."""
    command = [_tool(tool), *map(str, arguments)]
    try:
        done = subprocess.run(command, cwd=work, capture_output=True, text=True, errors="replace", timeout=TOOL_TIMEOUT)
    except subprocess.TimeoutExpired:
        raise AdaptationError(f"{tool} took longer than {TOOL_TIMEOUT} s and was stopped; nothing was changed.") from None
    log = done.stdout + done.stderr
    (work / f"{tool}.log").write_text(log)
    if done.returncode != 0:
        last = next((line for line in reversed(log.splitlines()) if "ERROR" in line or "FATAL" in line), "")
        raise AdaptationError(f"{tool} failed ({last.strip() or f'exit status {done.returncode}'}); nothing was changed.")
    return log


def _trainable_base(folder: Path) -> Path:
    """The bundled model with what sphinxtrain needs and PocketSphinx ships packed: a text mdef, float mixture weights."""
    shutil.copytree(bundled_models() / "en-us", folder)
    _run(folder.parent, "pocketsphinx_mdef_convert", "-text", folder / "mdef", folder / "mdef.txt")
    _write_s3_3d(folder / "mixture_weights", _read_sendump(folder / "sendump"))
    return folder


def _read_sendump(path: Path) -> np.ndarray:
    """PocketSphinx's 8-bit mixture weights as probabilities (senones x streams x Gaussians).

    Each byte is a weight's negative log in base 1.0001, shifted right by mixw_shift bits; a port
    of sphinxtrain's python/cmusphinx/sendump.py.
    """
    data = path.read_bytes()
    pos, shift, streams = 0, 10, 0

    def string() -> str | None:
        nonlocal pos
        (size,) = struct.unpack_from("<I", data, pos)
        pos += 4
        text = data[pos:pos + size].rstrip(b"\0").decode("ascii", "replace") if size else None
        pos += size
        return text

    string()  # the title
    while (header := string()) is not None:
        key, _, value = header.partition(" ")
        if key == "mixw_shift":
            shift = int(value)
        elif key == "feature_count":
            streams = int(value)
        elif key == "cluster_count" and int(value) != 0:
            raise AdaptationError(f"{path} holds clustered mixture weights, which enrolment cannot read.")
    gaussians, senones = struct.unpack_from("<II", data, pos)
    pos += 8
    quantised = np.frombuffer(data, np.uint8, streams * gaussians * senones, pos).reshape(streams, gaussians, senones)
    weights = np.power(1.0001, -(quantised.astype(np.float64) * (1 << shift))).transpose(2, 0, 1)
    return (weights / weights.sum(axis=2, keepdims=True)).astype(np.float32)


def _write_s3_3d(path: Path, array: np.ndarray) -> None:
    """A Sphinx-III binary parameter file (s3 header, byte-order mark, three sizes, floats)."""
    with open(path, "wb") as handle:
        handle.write(b"s3\nversion 1.0\n")
        misaligned = (handle.tell() + len(b"endhdr\n")) & 3
        handle.write(b" " * (4 - misaligned) if misaligned else b"")  # the floats start on a 4-byte boundary
        handle.write(b"endhdr\n")
        handle.write(struct.pack("=i", 0x11223344))
        handle.write(struct.pack("=IIII", *array.shape, array.size))
        handle.write(np.ascontiguousarray(array, dtype="=f4").tobytes())
