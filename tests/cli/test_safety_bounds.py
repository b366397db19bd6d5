"""Issue 15: bounded work and clean answers: the parser on long lines and junk, a full disk, hostile WAVs."""

from __future__ import annotations

import errno
import json
import random
import struct
import subprocess
import sys
import time
import tracemalloc

import pytest

from btuf import TreeStore
from dialogue.language.text import normalise
from dialogue.language.understanding import MAX_CHARACTERS, MAX_COMMANDS, Understanding

from .test_check import BTUF


@pytest.fixture(scope="module")
def understanding(registry):
    return Understanding(registry, [])


def cpu(fn):
    started = time.process_time()
    result = fn()
    return result, time.process_time() - started


def test_a_10_kb_line_parses_in_under_a_second_and_200_mb(understanding):
    line = ("add reach object" + " and add grasp object" * 600)[:10240]
    _, seconds = cpu(lambda: understanding.grammar.match(normalise(line)))  # timed without tracemalloc's slowness
    tracemalloc.start()
    try:
        understanding.grammar.match(normalise(line))
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert seconds < 1.0 and peak < 200e6, (seconds, peak)


def test_the_parser_is_linear_and_never_recurses_per_command(understanding):
    # Issue 15: x900 took 16.6 s and 2 GB; " and then add the grasp object step" x1000 was a RecursionError.
    long = understanding.grammar.parse(normalise("add reach object" + " and add grasp object" * 900))
    assert long is not None and len(long.find_all("command")) == 901
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(400)  # far less than a thousand commands would need if each one recursed
    try:
        for n in (250, 1000):
            tokens = normalise("add reach object" + " and then add the grasp object step" * n)
            match, seconds = cpu(lambda: understanding.grammar.parse(tokens))
            assert match is not None and len(match.find_all("command")) == n + 1
            assert seconds < 3.0  # 14 of these took 3.2 s before, and doubled with each one more
    finally:
        sys.setrecursionlimit(limit)


def test_the_first_parse_is_the_same_as_before(understanding):
    said = understanding.parse("add reach object, then check if obstacle removed otherwise remove obstacle before "
                               "reach object and add grasp object at position 2").to_json()["intents"]
    assert said == [
        {"intent": "add_action", "skill": "ReachObjectWithArm", "at": None},
        {"intent": "add_chain", "condition": "ObstacleRemoved", "actions": ["RemoveObstacleWithGripper"],
         "at": {"before": "ReachObjectWithArm"}, "replace": None},
        {"intent": "add_action", "skill": "GraspObjectWithGripper", "at": {"index": 2}},
    ]


def test_past_the_caps_nothing_is_done_and_the_reply_says_why(understanding):
    long = understanding.parse("add reach object " * 40)
    assert not long.understood and f"at most {MAX_CHARACTERS}" in long.problem
    many = understanding.parse(" and ".join(["undo"] * (MAX_COMMANDS + 1)))
    assert not many.understood and f"at most {MAX_COMMANDS}" in many.problem
    assert understanding.parse(" and ".join(["undo"] * MAX_COMMANDS)).understood


@pytest.mark.parametrize("junk", ["…do", "'\":`/\\undo'", "#again", "/run", "--do", "*yes*x"])
def test_punctuation_glued_to_a_command_word_is_not_a_command(understanding, junk):
    assert not understanding.parse(junk).understood


@pytest.mark.parametrize("said", ["do", "Undo!", "undo.", "'again'", "Run it!", "yes?"])
def test_a_command_word_that_stands_alone_still_acts(understanding, said):
    assert understanding.parse(said).understood


@pytest.mark.parametrize("said", ["insert reach object at position -1", "insert reach object at position 4.5",
                                  "insert reach object at position 0", "add grasp object at position \u22122"])
def test_positions_are_whole_numbers_of_at_least_one(understanding, said):
    result = understanding.parse(said)
    assert not result.understood and "whole numbers of at least 1" in result.problem


def fuzz_lines(understanding, count: int, seed: int = 15) -> list[str]:
    """Random lines of grammar words and junk; every hundredth one long (50 to 2,000 words)."""
    rng = random.Random(seed)
    words = understanding.vocabulary + ["banana", "…", "-1", "4.5", "'\"", "\\", "\x1b[2J", "\ud800", "%s", "🙂"]
    lines = []
    for i in range(count):
        if i % 100 == 0:
            lines.append(" ".join(rng.choice(words) for _ in range(rng.randint(50, 2000))))
        else:
            lines.append("".join(rng.choice([" ", "", ",", "."]) + rng.choice(words) for _ in range(rng.randint(1, 12))))
    return lines


@pytest.mark.slow
def test_fuzz_10000_random_lines_through_parse_in_process(understanding):
    lines = fuzz_lines(understanding, 10_000)
    started, worst = time.process_time(), 0.0
    for line in lines:  # timed without tracemalloc, which makes the parser about nine times slower
        result, seconds = cpu(lambda: understanding.parse(line))
        json.dumps(result.to_json())  # what `btuf parse --json` prints
        worst = max(worst, seconds)
    total = time.process_time() - started
    assert worst < 1.0 and total < 300, (worst, total)
    # Memory, traced: every long line and every tenth short one again. The peak bounds one line's work;
    # what is still held at the end would be a memo growing with the lines.
    tracemalloc.start()
    try:
        for line in lines[::10]:
            understanding.parse(line)
        held, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 200e6 and held < 5e6, (peak, held)


@pytest.mark.slow
def test_fuzz_lines_through_the_btuf_parse_command_never_crash_or_hang(understanding):
    lines = fuzz_lines(understanding, 300, seed=70)[::15]  # 20 lines, two of them long
    for i, line in enumerate(lines):
        arg = line.encode("utf-8", "surrogatepass")  # as a shell passes bytes; a lone surrogate is not UTF-8
        result = subprocess.run([*BTUF, "parse", arg, *(["--json"] if i % 2 else [])], capture_output=True, timeout=120)
        assert result.returncode in (0, 3), (line[:80], result.returncode, result.stderr[-500:])
        assert b"Traceback" not in result.stderr and len(result.stdout.splitlines()) >= 1


# -- a full disk -------------------------------------------------------------------------------------


def test_a_full_disk_on_the_picture_write_is_said_and_the_chat_goes_on(tmp_path, registry, monkeypatch):
    import btuf.safe_files as safe_files
    from dialogue.session import SessionOptions, open_session

    manager = open_session(SessionOptions(tmp_path / "s", store=TreeStore(tmp_path / "store"), registry=registry))
    real_write = safe_files._write_all

    def full(fd, data):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(safe_files, "_write_all", full)
    turn = manager.handle("add reach object")
    assert turn.changed and "no space left on the disk (the change was kept in the journal)" in turn.reply
    monkeypatch.setattr(safe_files, "_write_all", real_write)
    assert manager.handle("add grasp object").changed
    manager.close()
    again = open_session(SessionOptions(tmp_path / "s", store=TreeStore(tmp_path / "store"), registry=registry))
    assert again.restored == 2  # both acknowledged edits are there
    again.close()


# -- hostile WAVs ------------------------------------------------------------------------------------


def _wav(rng: random.Random) -> bytes:
    """Most of them plausible (a format BTUF reads, then one lie or a cut): decoding must survive those;
    the others lie in every field: the header checks must refuse those before allocating."""
    if rng.random() < 0.6:
        tag = rng.choice([1, 1, 3, 0xFFFE])
        channels, rate = rng.choice([1, 1, 2]), rng.choice([8000, 16000, 44100])
        bits = {1: rng.choice([8, 16, 24, 32]), 3: 32, 0xFFFE: rng.choice([16, 32])}[tag]
        lie = rng.choice(["none", "none", "none", "rate", "channels", "size"])
        rate = 0xFFFFFFFF if lie == "rate" else rate
        channels = 0xFFFF if lie == "channels" else channels
    else:
        tag = rng.choice([1, 1, 3, 0xFFFE, 0x55, 0])
        channels = rng.choice([0, 1, 2, 33, 0xFFFF])
        rate = rng.choice([0, 8000, 16000, 44100, 192001, 0xFFFFFFFF])
        bits = rng.choice([0, 8, 12, 16, 24, 32, 64])
        lie = "size"
    block = max(1, channels * bits // 8) & 0xFFFF
    fmt = struct.pack("<HHIIHH", tag, channels, rate, (rate * block) & 0xFFFFFFFF, block, bits)
    if tag == 0xFFFE:
        fmt += struct.pack("<HHI", 22, bits, 0) + struct.pack("<H", rng.choice([1, 3, 2])) + bytes(14)
    # odd sizes end mid-sample or mid-frame; 4 MB behind a rate of 0xFFFFFFFF took 80 s before
    frames = rng.randbytes(rng.choice([0, 1, 3, 999, 16000, 16001, 64003, 64003, 4_000_000 if rng.random() < 0.1 else 1001]))
    size = rng.choice([len(frames), 0xFFFFFFFF, 2_000_000 * 4]) if lie == "size" else len(frames)
    body = b"WAVE" + b"fmt " + struct.pack("<I", len(fmt)) + fmt + b"data" + struct.pack("<I", size) + frames
    raw = b"RIFF" + struct.pack("<I", len(body)) + body
    return raw[: rng.randint(0, len(raw))] if rng.random() < 0.3 else raw


@pytest.mark.slow
def test_100_hostile_wavs_through_transcribe_never_crash_or_hang(tmp_path):
    rng = random.Random(15)
    paths = []
    for i in range(100):
        path = tmp_path / f"{i:03d}.wav"
        path.write_bytes(_wav(rng))
        paths.append(path)
    started = time.time()
    result = subprocess.run([*BTUF, "transcribe", *map(str, paths), "--json"], capture_output=True, text=True, timeout=600)
    assert result.returncode in (0, 1), result.stderr
    assert "Traceback" not in result.stderr and "something went wrong" not in result.stderr
    assert "Warning" not in result.stderr, result.stderr  # numpy's overflow in a cast reached the user once
    answers = [json.loads(line) for line in result.stdout.splitlines()]
    assert [a["file"] for a in answers] == [str(p) for p in paths]  # one answer per file, none skipped
    heard = [a for a in answers if "error" not in a]
    assert len(heard) >= 25, len(heard)  # so decoding cut and odd files is tried, not only refusing headers
    assert time.time() - started < 600
