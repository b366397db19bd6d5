"""Whole voice sessions: each ``@said/...wav`` line is spoken by espeak-ng into PocketSphinx.

The transcripts in ``voice/`` name their audio by its words
(``@said/run_it.wav`` is "run it"); the test speaks each one with espeak-ng
(en-us, 150 words a minute) into a copy of the transcript's folder, then
replays the session exactly as ``btuf replay`` would, checking the ``<``
replies: confirmations asked and answered by voice, talk in the room asked
again, and the thesis's two phases taught by voice.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from test_transcripts import replay_file
from tests.espeak import needs_espeak, speak

HERE = Path(__file__).resolve().parent / "voice"
TRANSCRIPTS = sorted(HERE.glob("*.txt"))

pytestmark = needs_espeak


def spoken_copy(transcript: Path, folder: Path) -> Path:
    """The transcript in `folder`, with every audio file it names spoken there."""
    folder.mkdir(parents=True, exist_ok=True)
    copy = folder / transcript.name
    shutil.copy(transcript, copy)
    for line in transcript.read_text(encoding="utf-8").splitlines():
        if line.startswith("@"):
            wav = folder / line[1:].strip()
            if not wav.exists():
                wav.parent.mkdir(parents=True, exist_ok=True)
                words = wav.stem.replace("_", " ")
                speak(words, wav, rate=150)
    return copy


@pytest.fixture(scope="module")
def replayed(tmp_path_factory, registry):
    """Each voice transcript spoken and replayed once, shared by the tests that look at it."""
    sessions = {}

    def replay(name: str):
        if name not in sessions:
            folder = tmp_path_factory.mktemp(name)
            sessions[name] = replay_file(spoken_copy(HERE / f"{name}.txt", folder / "audio"), folder, registry)
        return sessions[name]

    return replay


@pytest.mark.parametrize("path", TRANSCRIPTS, ids=[p.stem for p in TRANSCRIPTS])
def test_voice_transcript(path, replayed):
    manager, result = replayed(path.stem)
    assert result.checked > 0
    assert not result.failures, "\n".join(f"line {f['line']}: expected {f['expected']!r}, got {f['reply']!r}"
                                          for f in result.failures)


def test_the_phases_by_voice_keep_the_typed_targets(replayed):
    """Answering the robot's questions is not an edit: AC stays 2 and 1, as typed."""
    phase1, _ = replayed("phase1")
    phase2, _ = replayed("phase2")
    assert phase1.ac == 2 and phase1.tree.tbtn == 13
    assert phase2.ac == 1 and phase2.run_reports[-1].outcome == "success"
