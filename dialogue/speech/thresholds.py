"""Every tuned number of the speech side, in one frozen value passed in where it is used.

`Thresholds()` holds the defaults; a test or a benchmark varies one with
`Thresholds(fit_floor=0.3)` or `dataclasses.replace(...)` and hands it to
`decide`, `listen`, `Listener`, the recognisers, the cleaner and the
endpointer. Each default has one line of why here; the measurements that chose
them, and the script that made them (tests/benchmarks/tune_speech_rejection.py),
are in docs/tuning.md.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Thresholds"]


@dataclass(frozen=True)
class Thresholds:
    """The numbers that turn sound into a decision; see docs/tuning.md for how each was chosen."""

    # Deciding on a hypothesis (`dialogue.speech.listening.decide`).
    high: float = 0.85  # destructive commands (remove, move, load, new) are applied without asking only above this
    apply: float = 0.55  # other commands are applied without asking at or above this
    # PocketSphinx's bundled model, on voices it was not tuned on, applied 8-11% wrong at the levels above; these were
    # chosen on the engines benchmark's tuning half (docs/tuning_whisper.md). An adapted model keeps its own rule below.
    pocketsphinx_high: float = 0.9
    pocketsphinx_apply: float = 0.85
    confirm: float = 0.05  # below this the command is asked again, never confirmed
    # an answer (yes, no, okay) is taken at or above this, else asked again (never confirmed): Whisper heard espeak-ng's
    # "done when object is reached" as "no" at 0.06-0.10, PocketSphinx "emergency stop" as "affirmative" at 0.51-0.55
    # (the engines benchmark's tuning half, docs/tuning_whisper.md)
    answer: float = 0.6
    snap: int = 75  # how close (rapidfuzz ratio) misheard words must be to a grammar sentence to be snapped to it
    fit_floor: float = 0.25  # words fitting the free phones worse than this are talk in the room...
    sure: float = 0.5  # ...unless the recogniser was at least this sure
    adapted_gap_ceiling: float = 0.32  # an adapted model's words this far behind free phones are talk too...
    adapted_sure: float = 0.6  # ...unless it was at least this sure (it hears room talk's phones better as well)
    adapted_apply: float = 0.75  # an adapted model's score that applies a non-destructive command on its own
    adapted_apply_gap: float = 0.14  # an adapted model's words heard as said apply at or below this gap...
    adapted_high_gap: float = 0.12  # ...and destructive ones at or below this

    # Decoding (`dialogue.speech.pocketsphinx_engine`).
    # Where the cepstral mean starts: where it settled on the tuning voices, near speech at a usual level.
    cmn_start: str = "64.36,-5.78,-4.85,7.34,-3.98,-1.82,3.67,-9.07,-7.36,-4.61,-1.96,-0.03,-9.81"
    cmn_settled: float = 1.5  # a mean whose energy moved more than this in one utterance is still settling
    settling_utterances: int = 3  # only a session's first utterances are decoded a second time
    phone_loop_weight: float = 2.0  # the phone loop's language weight: free phones, lightly held by the bigram

    # Whisper (`dialogue.speech.whisper_engine`), chosen on the tuning half of bench_speech_engines (docs/tuning_whisper.md).
    whisper_context_seconds: float = 3.0  # log-mels padded to at least this (2 s lost babble commands); longer: length + 0.5 s
    whisper_sharpness: float = 0.25  # confidence = exp(sharpness x mean token log-probability) x (1 - no-speech prob.)
    whisper_reject_gap: float = 12.0  # nats the free decode may beat the grammar's sentence by before it is talk
    whisper_no_speech: float = 0.6  # above this no-speech probability nothing was said
    whisper_overruled: float = 0.5  # confidence times this when the grammar had to overrule the free decoder

    # Cleaning (`dialogue.speech.cleaning`).
    over_subtraction: float = 1.5  # how many times the noise spectrum is taken away
    keep: float = 0.05  # never below this share of a frame's magnitude, which keeps musical noise down
    floor_least: float = 1 / 27  # the noise floor is at least this share of the speech's level (29 dB under)...
    floor_most: float = 1 / 9  # ...and at most this (19 dB under), to mask what denoising leaves
    learn_seconds: float = 1.0  # the room and the voice are learned from this much of an utterance's start

    # Cutting utterances from a microphone (`dialogue.speech.microphone`).
    vad_aggressiveness: int = 2  # WebRTC VAD's mode (0 to 3): 2 hears soft speech without firing on hum
    start_frames: int = 3  # voiced 30 ms frames in a row that start an utterance; single clicks do not
    end_silence_frames: int = 20  # 600 ms of silence ends one
    kept_silence_frames: int = 8  # 240 ms of that silence stay with it, as trimming a recording keeps them
    lead_frames: int = 8  # 240 ms before the speech started stay with it too
    longest_seconds: float = 12.0  # an utterance the endpointer cuts ends here however it goes on
    too_noisy_after: int = 2  # utterances in a row that only the length limit ended: time for push-to-talk
    voiced_over_floor: float = 4.0  # a voiced frame is this many times the room's noise level...
    voiced_margin: float = 60.0  # ...plus this, since WebRTC's VAD also fires on steady hiss
    push_to_talk_seconds: float = 20.0  # an utterance between two key presses ends here

    # The noisy room (`dialogue.speech.room`): below these speech-to-noise ratios the engine is not reliable
    # (the engines benchmark, docs/tuning_whisper.md), so `btuf voice` switches to push-to-talk.
    whisper_too_noisy_db: float = 7.0  # Whisper, neural voice, held out: 90% / 76% at 10 dB, 79% / 50% at 5 dB (white / babble)
    pocketsphinx_too_noisy_db: float = 20.0  # PocketSphinx on the neural voice: 77% white, 46% babble at 20 dB (issue 16)
    usual_speech_level: float = 2000.0  # RMS of speech at a usual distance from the microphone, until some is heard
    room_settle_frames: int = 66  # 2 s of frames before the room's level is judged
    repeats_before_push_to_talk: int = 2  # commands in a row asked again
