"""Spoken replies through pyttsx3 (espeak-ng on Linux), or none, said once why.

Replies are always printed; speaking them is extra. A `VoiceOutput` speaks on
its own thread so a long reply never holds up the dialogue, and it does
nothing at all (after one note) when there is no audio output device, no
espeak-ng, or `--quiet`.
"""

from __future__ import annotations

import glob
import os
import queue
import shutil
import threading

__all__ = ["VoiceOutput", "Speaker", "audio_output_available"]


def audio_output_available() -> bool:
    """A sound card, or a PulseAudio/PipeWire server to play through."""
    if glob.glob("/dev/snd/pcmC*D*p"):
        return True
    runtime = os.environ.get("XDG_RUNTIME_DIR", "")
    return bool(os.environ.get("PULSE_SERVER")) or (bool(runtime) and os.path.exists(os.path.join(runtime, "pulse", "native")))


class VoiceOutput:
    """Replies spoken aloud on a thread of their own, or not at all with a `note` of why."""

    def __init__(self, quiet: bool = False) -> None:
        self.note: str | None = None  # why replies are text only, to be said once
        self._queue: queue.Queue[str | None] = queue.Queue()
        self._thread: threading.Thread | None = None
        if quiet:
            return
        if shutil.which("espeak-ng") is None and shutil.which("espeak") is None:
            self.note = "Replies are text only: espeak-ng is not installed (sudo apt-get install espeak-ng)."
        elif not audio_output_available():
            self.note = "Replies are text only: there is no audio output device."
        else:
            try:
                import pyttsx3

                engine = pyttsx3.init()
            except Exception as exc:  # a broken audio stack must not stop the dialogue
                self.note = f"Replies are text only: speech output could not start ({exc})."
            else:
                self._thread = threading.Thread(target=self._speak_loop, args=(engine,), daemon=True)
                self._thread.start()

    @property
    def speaking(self) -> bool:
        """Whether replies are spoken (else they are text only)."""
        return self._thread is not None

    def say(self, text: str) -> None:
        """Speak `text` after what is already being said; nothing when replies are text only."""
        if self._thread is not None and text:
            self._queue.put(text)

    def _speak_loop(self, engine) -> None:
        while (text := self._queue.get()) is not None:
            try:
                engine.say(text)
                engine.runAndWait()
            except Exception:  # keep the dialogue going as text
                return

    def close(self) -> None:
        """Stop speaking once what was queued has been said (waiting at most 5 s)."""
        if self._thread is not None:
            self._queue.put(None)
            self._thread.join(timeout=5)
            self._thread = None


Speaker = VoiceOutput  # btuf_cli/talk.py's name for it; "speaker" otherwise means an enrolled person
