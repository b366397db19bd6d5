"""Where speech starts and ends in audio: voice-activity endpointing with WebRTC's VAD.

A microphone session uses it to cut utterances from the stream; recognising
files uses it to trim what is not speech (noise before and after), which
keeps a grammar search from fitting words to the noise.
"""

from __future__ import annotations

import numpy as np

from .audio import RATE, Audio

__all__ = ["speech_region", "trim_to_speech", "FRAME"]

FRAME = RATE * 30 // 1000  # WebRTC's VAD takes 10, 20 or 30 ms frames
MARGIN_FRAMES = 8  # keep 240 ms either side of the speech found


def _vad(aggressiveness: int):
    import webrtcvad

    return webrtcvad.Vad(aggressiveness)


def speech_region(samples: np.ndarray, aggressiveness: int = 2) -> tuple[int, int] | None:
    """First and last sample of speech (with a margin), or None when there is none."""
    vad = _vad(aggressiveness)
    count = len(samples) // FRAME
    voiced = [vad.is_speech(samples[i * FRAME:(i + 1) * FRAME].astype("<i2").tobytes(), RATE) for i in range(count)]
    # Speech is at least three voiced frames in a row; single clicks do not start an utterance.
    runs = [i for i in range(count - 2) if voiced[i] and voiced[i + 1] and voiced[i + 2]]
    if not runs:
        return None
    first, last = runs[0], runs[-1] + 2
    return max(0, (first - MARGIN_FRAMES) * FRAME), min(len(samples), (last + 1 + MARGIN_FRAMES) * FRAME)


def trim_to_speech(audio: Audio, aggressiveness: int = 2) -> Audio:
    """`audio` cut to its speech and the margin either side; all of it when no speech is found."""
    region = speech_region(audio.samples, aggressiveness)
    if region is None:
        return audio
    start, end = region
    return Audio(audio.samples[start:end], audio.source_rate, audio.source_channels)
