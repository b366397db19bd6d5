"""Issue 15: WAVs cut off mid-sample or mid-frame, or with lying headers, at the command line.

They crashed `transcribe` (exit 70, and the files after the bad one were never heard), a replay's
`@file` lines and `enrol`. Each one is now read to its last whole frame, or refused in one line, and
the files after it are still heard. `test_safety_bounds` runs 100 random ones (slow); these are the
named cases, fast.
"""

from __future__ import annotations

import json
import struct
import wave
from pathlib import Path

import pytest

from .test_check import btuf

AUDIO = Path(__file__).resolve().parents[1] / "dialogue" / "speech" / "audio"


def pcm(path: Path) -> tuple[bytes, int, int]:
    """The frames, rate and channel count of a committed 16-bit recording."""
    with wave.open(str(path), "rb") as clip:
        return clip.readframes(clip.getnframes()), clip.getframerate(), clip.getnchannels()


def wav(frames: bytes, rate: int, channels: int, *, bits: int = 16, data_size: int | None = None, tag: int = 1) -> bytes:
    block = channels * bits // 8
    fmt = struct.pack("<HHIIHH", tag, channels, rate, (rate * block) & 0xFFFFFFFF, block, bits)
    size = len(frames) if data_size is None else data_size
    body = b"WAVE" + b"fmt " + struct.pack("<I", len(fmt)) + fmt + b"data" + struct.pack("<I", size) + frames
    return b"RIFF" + struct.pack("<I", len(body)) + body


def hostile(tmp_path: Path) -> list[Path]:
    """Named cases of the issue, made from a real recording."""
    frames, rate, channels = pcm(AUDIO / "run_it.wav")
    assert channels == 1
    mono = struct.unpack(f"<{len(frames) // 2}h", frames)
    stereo = struct.pack(f"<{2 * len(mono)}h", *(s for sample in mono for s in (sample, sample)))
    cases = {
        "mid-sample": wav(frames, rate, 1)[:-1],  # the last sample lost its second byte
        "mid-frame": wav(stereo, rate, 2)[:-2],  # the last frame lost its right channel
        "claims-more": wav(frames[:1001], rate, 1, data_size=0xFFFFFFF0),  # claims 4 GB, holds half a second
        "rate-ffffffff": wav(bytes(4_000_000), 0xFFFFFFFF, 1, data_size=4_000_000),  # took 80 s
        "header-only": wav(b"", rate, 1)[:30],
        # 64-bit floats far past float32's range: numpy's overflow warning reached the user
        "float64-huge": wav(struct.pack("<4d", 1e300, -1e300, float("inf"), float("nan")) * 4000, rate, 1, bits=64, tag=3),
    }
    paths = []
    for name, raw in cases.items():
        path = tmp_path / f"{name}.wav"
        path.write_bytes(raw)
        paths.append(path)
    return paths


def clean(result) -> None:
    assert result.returncode in (0, 1), result.stderr
    assert "Traceback" not in result.stderr and "something went wrong" not in result.stderr.lower(), result.stderr
    assert "Warning" not in result.stderr, result.stderr


def test_transcribe_answers_every_file_after_a_cut_or_lying_one(tmp_path):
    paths = [*hostile(tmp_path), AUDIO / "run_it.wav"]
    result = btuf("transcribe", *paths, "--json")
    clean(result)
    answers = {a["file"]: a for a in map(json.loads, result.stdout.splitlines())}
    assert list(answers) == [str(p) for p in paths]  # none skipped, in order
    for name in ("mid-sample", "mid-frame", "claims-more", "float64-huge"):  # read to the last whole frame, and heard
        assert "error" not in answers[str(tmp_path / f"{name}.wav")], answers
    assert "4294967295 Hz" in answers[str(tmp_path / "rate-ffffffff.wav")]["error"]
    assert "error" not in answers[str(AUDIO / "run_it.wav")]


def test_a_replay_hears_cut_wav_lines_as_turns_and_goes_on(tmp_path):
    paths = hostile(tmp_path)
    lines = tmp_path / "t.txt"
    lines.write_text("".join(f"@{p}\n" for p in paths) + "add reach object\n", encoding="utf-8")
    result = btuf("replay", lines, "--session", tmp_path / "s", "--store", tmp_path / "store", "--json")
    clean(result)
    report = json.loads(result.stdout)
    assert len(report["dialogue"]) == len(paths) + 1
    assert report["dialogue"][-1]["reply"].startswith("Added 'reach object'"), report["dialogue"][-1]


@pytest.mark.parametrize("case", ["mid-sample", "mid-frame"])
def test_enrol_reads_cut_recordings_and_refuses_copies_in_one_line(tmp_path, monkeypatch, case):
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "data"))
    cut = next(p for p in hostile(tmp_path) if p.stem == case)
    copies = []
    for i in range(10):  # ten copies of one cut clip: each one read, then refused before any training
        copy = tmp_path / f"{case}-{i}.wav"
        copy.write_bytes(cut.read_bytes())
        copies.append(copy)
    result = btuf("enrol", "mum", *copies)
    assert result.returncode == 1 and "Traceback" not in result.stderr, result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and "Nothing was changed" in result.stderr, result.stderr
    assert not (tmp_path / "data").exists() or not any((tmp_path / "data").rglob("*.wav"))
