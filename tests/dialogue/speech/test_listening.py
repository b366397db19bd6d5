"""From recognised words to a decision: apply, confirm or ask again; and the dialogue that follows."""

from __future__ import annotations


import numpy as np
import pytest

from btuf import NullWorld, TreeStore
from dialogue.speech.audio import RATE, read_wav
from dialogue.speech.endpoint import FRAME, trim_to_speech
from dialogue.speech.listening import Listener, decide, listen
from dialogue.speech.microphone import Endpointer, PushToTalk
from dialogue.manager import DialogueManager
from dialogue.speech.recogniser import Hypothesis
from dialogue.speech.thresholds import Thresholds
from dialogue.language.understanding import Understanding

from ...btuf.scripted import ScriptedSkills
from ...espeak import needs_espeak, speak

T = Thresholds()  # the defaults every call below decides with


@pytest.fixture(scope="module")
def understanding(registry):
    return Understanding(registry)


def test_a_confident_command_is_applied(understanding):
    heard = decide(Hypothesis("add reach object", 0.9), understanding)
    assert heard.decision == "apply" and heard.intents == [{"intent": "add_action", "skill": "ReachObjectWithArm", "at": None}]


def test_destructive_commands_need_high_confidence(understanding):
    between = (T.apply + T.high) / 2
    assert decide(Hypothesis("remove step three", between), understanding).decision == "confirm"
    assert decide(Hypothesis("add reach object", between), understanding).decision == "apply"
    assert decide(Hypothesis("remove step three", 0.95), understanding).decision == "apply"
    assert decide(Hypothesis("load pick and place", between), understanding).decision == "confirm"


def test_pocketsphinx_bundled_model_applies_only_at_its_own_levels(understanding):
    """Its confidence let wrong commands through at the shared levels on voices it was not tuned on."""
    between = (T.apply + T.pocketsphinx_apply) / 2
    assert decide(Hypothesis("add reach object", between), understanding).decision == "apply"
    assert decide(Hypothesis("add reach object", between, engine="pocketsphinx"), understanding).decision == "confirm"
    assert decide(Hypothesis("add reach object", 0.95, engine="pocketsphinx"), understanding).decision == "apply"
    sure_destructive = (T.high + T.pocketsphinx_high) / 2
    assert decide(Hypothesis("remove step three", sure_destructive), understanding).decision == "apply"
    assert decide(Hypothesis("remove step three", sure_destructive, engine="pocketsphinx"),
                  understanding).decision == "confirm"


def test_thresholds_passed_in_are_the_ones_that_decide(understanding):
    hypothesis = Hypothesis("add reach object", 0.9)
    assert decide(hypothesis, understanding, thresholds=Thresholds(apply=0.95)).decision == "confirm"
    assert decide(hypothesis, understanding, thresholds=Thresholds(apply=0.95, confirm=0.95)).decision == "repeat"
    talk = Hypothesis("add reach object", T.sure / 2, fit=0.5)
    assert decide(talk, understanding).decision != "repeat"
    assert decide(talk, understanding, thresholds=Thresholds(fit_floor=0.6)).decision == "repeat"


def test_unsure_or_empty_or_out_of_grammar_is_asked_again(understanding):
    assert decide(Hypothesis("add reach object", 0.02), understanding).decision == "repeat"
    assert decide(Hypothesis("", 0.0), understanding).decision == "repeat"
    chatter = decide(Hypothesis("so what did you have for lunch today", 0.9), understanding)
    assert chatter.decision == "repeat" and chatter.intents == []


def test_words_that_fit_the_sounds_badly_are_talk_in_the_room(understanding):
    unsure, sure = T.sure / 2, (T.sure + 1) / 2
    assert decide(Hypothesis("move step two to position one", unsure, fit=T.fit_floor / 2), understanding).decision == "repeat"
    assert decide(Hypothesis("move step two to position one", unsure, fit=T.fit_floor * 2), understanding).decision == "confirm"
    assert decide(Hypothesis("move step two to position one", sure, fit=T.fit_floor / 2), understanding).decision == "confirm"
    assert decide(Hypothesis("move step two to position one", unsure), understanding).decision == "confirm"  # no garbage path


def test_an_adapted_models_gap_also_tells_talk_from_commands(understanding):
    said, unsure, fits = "add lift object", T.sure / 2, T.fit_floor * 2
    wide, narrow = T.adapted_gap_ceiling * 2, T.adapted_gap_ceiling / 2
    assert decide(Hypothesis(said, unsure, fit=fits, gap=wide), understanding).decision == "confirm"  # the bundled model's is not read
    assert decide(Hypothesis(said, unsure, fit=fits, gap=wide, adapted=True), understanding).decision == "repeat"
    assert decide(Hypothesis(said, unsure, fit=fits, gap=narrow, adapted=True), understanding).decision == "confirm"
    assert decide(Hypothesis(said, unsure, fit=T.fit_floor / 2, gap=narrow, adapted=True), understanding).decision == "repeat"
    assert decide(Hypothesis(said, T.sure, fit=fits, gap=wide, adapted=True), understanding).decision == "repeat"  # not sure enough
    assert decide(Hypothesis(said, T.adapted_sure, fit=fits, gap=wide, adapted=True), understanding).decision != "repeat"


def test_an_adapted_model_applies_words_that_fit_the_sound_without_asking(understanding):
    unsure, fits = T.sure / 2, T.fit_floor * 2
    between = (T.adapted_high_gap + T.adapted_apply_gap) / 2

    def decision(text, gap, adapted=True, confidence=unsure):
        return decide(Hypothesis(text, confidence, fit=fits, gap=gap, adapted=adapted), understanding).decision

    assert decision("add lift object", T.adapted_apply_gap) == "apply"
    assert decision("add lift object", T.adapted_apply_gap, adapted=False) == "confirm"  # the bundled model's gap is not read
    assert decision("add lift object", T.adapted_apply_gap * 1.1) == "confirm"
    assert decision("remove step three", between) == "confirm"  # destructive: a closer fit is needed
    assert decision("remove step three", T.adapted_high_gap) == "apply"
    assert decision("add lift objec", T.adapted_high_gap) == "confirm"  # a guess from the words is not what was heard
    # Without the gap, the score: its own apply level (tuned on enrolled voices), the same high.
    assert decision("add lift object", T.adapted_gap_ceiling, confidence=T.adapted_apply * 0.95) == "confirm"
    assert decision("add lift object", T.adapted_gap_ceiling, confidence=T.adapted_apply) == "apply"
    assert decision("remove step three", T.adapted_gap_ceiling, confidence=T.high) == "apply"


def test_words_outside_the_grammar_are_snapped_to_it(understanding):
    heard = decide(Hypothesis("remove stepp three", 0.9), understanding)  # as a free decoder might spell it
    assert heard.text == "remove step three" and heard.intents == [{"intent": "remove", "target": {"step": 3}}]
    assert heard.confidence < 0.9  # snapping costs confidence


def test_a_destructive_command_is_never_applied_on_a_guess(understanding):
    sure = Thresholds(high=0.5, apply=0.5)  # however sure the recogniser was of the words it misspelt
    guessed = decide(Hypothesis("remove stepp three", 0.999), understanding, thresholds=sure)
    assert guessed.text == "remove step three" and guessed.decision == "confirm"
    assert decide(Hypothesis("remove step three", 0.999), understanding, thresholds=sure).decision == "apply"
    assert decide(Hypothesis("add reech object", 0.999), understanding, thresholds=sure).decision == "apply"


def manager(tmp_path):
    skills = ScriptedSkills()
    return DialogueManager(skills.registry(), tmp_path / "s", store=TreeStore(tmp_path / "store"),
                           world_factory=NullWorld, pictures=False)


def test_confirmation_yes_applies_no_drops(tmp_path, understanding):
    session = manager(tmp_path)
    turn = session.handle_heard(decide(Hypothesis("add free arm and reach object", 0.3), understanding))
    assert turn.reply == "Did you say 'add free arm and reach object'?" and not turn.changed
    turn = session.handle_heard(decide(Hypothesis("yes", 0.8), understanding))
    assert turn.changed and turn.replies == ["Added 'free arm' as step 1.", "Added 'reach object' as step 2."]
    session.handle_heard(decide(Hypothesis("remove step one", 0.6), understanding))
    assert session.handle_heard(decide(Hypothesis("no", 0.8), understanding)).reply == "OK, I left it as it was."
    assert session.tree.tbtn == 8 and session.ac == 1


def test_repeat_changes_nothing_and_cancels_a_question(tmp_path, understanding):
    session = manager(tmp_path)
    session.handle_heard(decide(Hypothesis("add free arm", 0.3), understanding))
    turn = session.handle_heard(decide(Hypothesis("blah blah", 0.2), understanding))
    assert turn.reply == "Sorry, I did not catch that. Could you say it again?"
    assert session.handle_heard(decide(Hypothesis("yes", 0.9), understanding)).reply == "There is nothing to confirm."


@needs_espeak
def test_a_voice_session_replays_from_wav_files(tmp_path, registry):
    from dialogue.session import SessionOptions, run_transcript

    lines = {"free.wav": "add free arm reach object and grasp object", "yes.wav": "yes", "lift.wav": "add lift object",
             "show.wav": "show the tree"}
    for name, text in lines.items():
        speak(text, tmp_path / name, rate=160)
    transcript = tmp_path / "voice.txt"
    transcript.write_text("@free.wav\n@yes.wav\n@lift.wav\n@show.wav\n")
    manager_, result = run_transcript(transcript, SessionOptions(tmp_path / "session", store=TreeStore(tmp_path / "store"),
                                                                 registry=registry))
    heard = [turn.heard for _line, turn in result.turns]
    assert len(heard) == 4 and any(heard)  # every file was a turn; what each was heard as is the benchmark's business
    steps = [n.skill for n in manager_.tree.nodes() if n.kind.value == "action" and n.skill != "Idler"]
    # What was confirmed or confident enough is in the tree, in order; nothing else is.
    assert steps in (["FreeArmFromUnderneathTable", "ReachObjectWithArm", "GraspObjectWithGripper", "LiftObjectFromTableWithArm"],
                     ["FreeArmFromUnderneathTable", "ReachObjectWithArm", "GraspObjectWithGripper"],
                     ["LiftObjectFromTableWithArm"], [])


class RecordingRecognizer:
    """A recogniser that hears nothing but keeps what each stream was given, and when."""

    def __init__(self) -> None:
        self.streams: list[dict] = []
        self.open = 0

    def stream(self, on_partial=None):
        assert self.open == 0, "a new utterance was started before the last one ended"
        self.open += 1
        record = {"pieces": [], "finished": False}
        self.streams.append(record)
        recognizer = self

        class Stream:
            def feed(self, samples):
                assert not record["finished"]
                record["pieces"].append(np.array(samples))

            def finish(self):
                record["finished"] = True
                recognizer.open -= 1
                return Hypothesis("", 0.0)

        return Stream()

    def recognise(self, audio):
        stream = self.stream()
        stream.feed(audio.samples)
        return stream.finish()


def quiet(seconds: float, rng=np.random.default_rng(5)) -> np.ndarray:
    return rng.normal(0, 30, int(RATE * seconds)).astype(np.int16)


def frames_of(samples: np.ndarray):
    return [samples[i * FRAME:(i + 1) * FRAME] for i in range(len(samples) // FRAME)]


@needs_espeak
def test_the_listener_decodes_while_the_person_speaks_and_hears_what_listen_would(tmp_path, understanding):
    from dialogue.speech.pocketsphinx_engine import PocketSphinxRecognizer

    said = []
    for text in ("add reach object", "run it"):
        wav = tmp_path / f"{len(said)}.wav"
        speak(text, wav)
        said.append(trim_to_speech(read_wav(wav)).samples)
    frames = frames_of(np.concatenate([quiet(0.5), said[0], quiet(1.0), said[1], quiet(1.0)]))

    recognizer = PocketSphinxRecognizer(understanding.grammar)
    streamed_at_end = []
    real_stream = recognizer.stream

    def watched_stream(on_partial=None):
        stream = real_stream(on_partial)
        feed, finish = stream.feed, stream.finish
        log = []
        stream.feed = lambda samples: (log.append(len(samples)), feed(samples))[1]
        stream.finish = lambda: (streamed_at_end.append((sum(log[:-1]), log[-1])), finish())[1]
        return stream

    recognizer.stream = watched_stream
    listener = Listener(Endpointer(), recognizer, understanding)
    heard = [h for h in (listener.feed(f) for f in frames) if h is not None]

    cutter, batch = Endpointer(), PocketSphinxRecognizer(understanding.grammar)
    utterances = [u for u in (cutter.feed(f) for f in frames) if u is not None]
    assert [h.heard for h in heard] == [listen(batch, understanding, u).heard for u in utterances]
    assert [h.heard for h in heard] == ["add reach object", "run it"]
    assert listener.redecoded == 0
    for before, last in streamed_at_end:  # when the utterance ended, the stream had nearly all of it already
        assert before > 10 * last


def test_a_key_press_in_the_middle_of_speech_starts_the_utterance_again(understanding):
    t = np.arange(int(RATE * 1.0)) / RATE
    voice = (8000 * np.sin(2 * np.pi * 220 * t) * (1 + 0.5 * np.sin(2 * np.pi * 3 * t))).astype(np.int16)
    recognizer = RecordingRecognizer()
    key = PushToTalk(Endpointer())
    listener = Listener(key, recognizer, understanding)
    for frame in frames_of(np.concatenate([quiet(0.5), voice[: RATE // 2]])):
        assert listener.feed(frame) is None
    assert recognizer.open == 1  # the endpointer heard speech start, and it is being decoded
    key.toggle()
    pressed = frames_of(voice)
    assert all(listener.feed(f) is None for f in pressed)
    key.toggle()
    heard = listener.feed(np.zeros(FRAME, dtype=np.int16))
    assert heard is not None and heard.decision == "repeat" and recognizer.open == 0
    first, last = recognizer.streams[0], recognizer.streams[-1]
    assert first["finished"]  # the half-heard utterance was ended, not left open
    assert np.array_equal(np.concatenate(last["pieces"]), np.concatenate(pressed)[: sum(len(p) for p in last["pieces"])])
