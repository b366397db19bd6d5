"""From recognised words to a decision: apply, confirm or ask again; and the dialogue that follows."""

from __future__ import annotations

import shutil
import subprocess

import pytest

from btuf import NullWorld, TreeStore
from dialogue.listening import APPLY, FIT_FLOOR, HIGH, SURE, decide
from dialogue.manager import DialogueManager
from dialogue.recognition import Hypothesis
from dialogue.understanding import Understanding

from ..btuf.scripted import ScriptedSkills


@pytest.fixture(scope="module")
def understanding(registry):
    return Understanding(registry)


def test_a_confident_command_is_applied(understanding):
    heard = decide(Hypothesis("add reach object", 0.9), understanding)
    assert heard.decision == "apply" and heard.intents == [{"intent": "add_action", "skill": "ReachObjectWithArm", "at": None}]


def test_destructive_commands_need_high_confidence(understanding):
    between = (APPLY + HIGH) / 2
    assert decide(Hypothesis("remove step three", between), understanding).decision == "confirm"
    assert decide(Hypothesis("add reach object", between), understanding).decision == "apply"
    assert decide(Hypothesis("remove step three", 0.95), understanding).decision == "apply"
    assert decide(Hypothesis("load pick and place", between), understanding).decision == "confirm"


def test_unsure_or_empty_or_out_of_grammar_is_asked_again(understanding):
    assert decide(Hypothesis("add reach object", 0.02), understanding).decision == "repeat"
    assert decide(Hypothesis("", 0.0), understanding).decision == "repeat"
    chatter = decide(Hypothesis("so what did you have for lunch today", 0.9), understanding)
    assert chatter.decision == "repeat" and chatter.intents == []


def test_words_that_fit_the_sounds_badly_are_talk_in_the_room(understanding):
    unsure, sure = SURE / 2, (SURE + 1) / 2
    assert decide(Hypothesis("move step two to position one", unsure, fit=FIT_FLOOR / 2), understanding).decision == "repeat"
    assert decide(Hypothesis("move step two to position one", unsure, fit=FIT_FLOOR * 2), understanding).decision == "confirm"
    assert decide(Hypothesis("move step two to position one", sure, fit=FIT_FLOOR / 2), understanding).decision == "confirm"
    assert decide(Hypothesis("move step two to position one", unsure), understanding).decision == "confirm"  # no garbage path


def test_words_outside_the_grammar_are_snapped_to_it(understanding):
    heard = decide(Hypothesis("remove stepp three", 0.9), understanding)  # as a free decoder might spell it
    assert heard.text == "remove step three" and heard.intents == [{"intent": "remove", "target": {"step": 3}}]
    assert heard.confidence < 0.9  # snapping costs confidence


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


@pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng makes the test audio")
def test_a_voice_session_replays_from_wav_files(tmp_path, registry):
    from btuf_cli.talk import run_transcript

    lines = {"free.wav": "add free arm reach object and grasp object", "yes.wav": "yes", "lift.wav": "add lift object",
             "show.wav": "show the tree"}
    for name, text in lines.items():
        subprocess.run(["espeak-ng", "-v", "en-us", "-s", "160", "-w", str(tmp_path / name), text], check=True)
    transcript = tmp_path / "voice.txt"
    transcript.write_text("@free.wav\n@yes.wav\n@lift.wav\n@show.wav\n")
    manager_, result = run_transcript(transcript, scenario="base", seed=0, store=TreeStore(tmp_path / "store"),
                                      session=tmp_path / "session", registry=registry)
    heard = [turn.heard for _line, turn in result.turns]
    assert len(heard) == 4 and any(heard)  # every file was a turn; what each was heard as is the benchmark's business
    steps = [n.skill for n in manager_.tree.nodes() if n.kind.value == "action" and n.skill != "Idler"]
    # What was confirmed or confident enough is in the tree, in order; nothing else is.
    assert steps in (["FreeArmFromUnderneathTable", "ReachObjectWithArm", "GraspObjectWithGripper", "LiftObjectFromTableWithArm"],
                     ["FreeArmFromUnderneathTable", "ReachObjectWithArm", "GraspObjectWithGripper"],
                     ["LiftObjectFromTableWithArm"], [])
