"""Test audio spoken by espeak-ng when a test runs; tests that need it are skipped where it is missing."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from dialogue.speech.audio import espeak

needs_espeak = pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng makes the test audio; it is not installed")


def speak(text: str, wav: Path, voice: str = "en-us", rate: int | None = None) -> Path:
    """`text` said into the WAV file `wav` by espeak-ng's `voice`, at `rate` words a minute (its own 175 when None)."""
    espeak(text, wav, voice, rate)
    return wav
