"""The typed intents: their §6 JSON, their classification, and the one snapper."""

from __future__ import annotations

import copy
import dataclasses
import json

import pytest

from dialogue.language import intents as said
from dialogue.language.understanding import Snapped, Understanding, closest, snap

REACH, GRASP = "ReachObjectWithArm", "GraspObjectWithGripper"
SECTION_6 = [  # DESIGN.md §6, one of each shape
    (said.AddAction(REACH), {"intent": "add_action", "skill": REACH, "at": None}),
    (said.AddAction(REACH, said.AtIndex(4)), {"intent": "add_action", "skill": REACH, "at": {"index": 4}}),
    (said.AddChain("ObstacleRemoved", ("RemoveObstacleWithGripper",), said.BeforeSkill(REACH)),
     {"intent": "add_chain", "condition": "ObstacleRemoved", "actions": ["RemoveObstacleWithGripper"],
      "at": {"before": REACH}, "replace": None}),
    (said.AddChain("ObjectReachedWithArm", (REACH,), replace=said.SkillName(REACH)),
     {"intent": "add_chain", "condition": "ObjectReachedWithArm", "actions": [REACH], "at": None,
      "replace": {"name": REACH}}),
    (said.AddCondition("ObjectPlacedOnTable"), {"intent": "add_condition", "condition": "ObjectPlacedOnTable"}),
    (said.Remove(said.StepNumber((3,))), {"intent": "remove", "target": {"step": 3}}),
    (said.Remove(said.StepNumber((2, 1))), {"intent": "remove", "target": {"step": "2.1"}}),
    (said.Remove(said.ConditionNumber(1)), {"intent": "remove", "target": {"condition": 1}}),
    (said.Remove(said.AlternativeNumber(2)), {"intent": "remove", "target": {"alternative": 2}}),
    (said.Remove(said.LastStep()), {"intent": "remove", "target": {"last": True}}),
    (said.Move(said.StepNumber((1,)), said.AfterSkill(GRASP)),
     {"intent": "move", "target": {"step": 1}, "at": {"after": GRASP}}),
    (said.AddAlternative("pick and place"), {"intent": "add_alternative", "name": "pick and place"}),
    (said.Undo(), {"intent": "undo"}),
    (said.Undo(3), {"intent": "undo", "steps": 3}),
    (said.Redo(2), {"intent": "redo", "steps": 2}),
    (said.New(), {"intent": "new", "name": None}),
    (said.Save("kitchen"), {"intent": "save", "name": "kitchen"}),
    (said.Load("kitchen"), {"intent": "load", "name": "kitchen"}),
    *[(kind(), {"intent": kind.name}) for kind in (said.Execute, said.Stop, said.Show, said.ListSkills, said.Help,
                                                   said.Yes, said.No)],
]


@pytest.mark.parametrize("intent, expected", SECTION_6, ids=[json.dumps(e) for _, e in SECTION_6])
def test_to_json_is_the_section_6_object(intent, expected):
    assert json.dumps(intent.to_json()) == json.dumps(expected)  # the key order too: it is what `parse --json` prints
    assert intent.name == expected["intent"] == type(intent).name


def test_every_section_6_intent_has_a_class():
    assert [kind.name for kind in said.INTENTS] == [
        "add_action", "add_condition", "add_chain", "remove", "move", "add_alternative", "undo", "redo", "new", "save",
        "load", "execute", "stop", "show", "list_skills", "help", "yes", "no", "reset_scene", "history"]


def test_intents_are_frozen_values():
    intent = said.AddAction(REACH, said.AtIndex(2))
    with pytest.raises(dataclasses.FrozenInstanceError):
        intent.skill = GRASP
    with pytest.raises(TypeError):
        intent["skill"] = GRASP
    assert intent == said.AddAction(REACH, said.AtIndex(2)) and hash(intent) == hash(said.AddAction(REACH, said.AtIndex(2)))
    assert copy.deepcopy(intent) == intent and said.Undo() != said.Redo()


def test_the_classification_is_said_once():
    edits = {k.name for k in said.INTENTS if said.is_edit(k)}
    assert edits == {"add_action", "add_condition", "add_chain", "remove", "move", "add_alternative"}
    assert {k.name for k in said.INTENTS if said.changes_tree(k)} == edits | {"undo", "redo", "new", "load"}
    assert {k.name for k in said.INTENTS if said.is_destructive(k)} == {"remove", "move", "load", "new"}
    assert said.is_edit(said.Remove(said.LastStep())) and not said.is_edit(said.Undo())
    assert said.is_answer(said.Yes()) and not said.is_answer(said.Stop())


def test_one_snapper_for_typed_and_heard_lines():
    sentences = ["add reach object", "remove step three", "undo"]
    assert snap("add reech object", sentences, 75) == Snapped("add reach object", 93.75)
    assert snap("banana", sentences, 75) is None
    found = closest("remove step thre", sentences, 30)
    assert found[0].text == "remove step three" and found[0].confidence == pytest.approx(found[0].score / 100)
    assert [s.score for s in found] == sorted((s.score for s in found), reverse=True)


def test_understood_to_json_prints_intents_as_section_6(registry):
    understood = Understanding(registry).parse("add reach object and then grasp the object")
    assert understood.intents == [said.AddAction(REACH), said.AddAction(GRASP)]
    assert understood.to_json() == {"understood": True, "confidence": 1.0, "intents": [
        {"intent": "add_action", "skill": REACH, "at": None}, {"intent": "add_action", "skill": GRASP, "at": None}]}
