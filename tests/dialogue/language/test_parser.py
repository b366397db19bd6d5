"""Phrasings people use, each kind of DESIGN.md §5 many ways; typos; nonsense; a fuzz test."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from dialogue.language.understanding import Understanding

from ...conftest import phase1_tree

REACH, GRASP, FREE, LIFT = "ReachObjectWithArm", "GraspObjectWithGripper", "FreeArmFromUnderneathTable", "LiftObjectFromTableWithArm"
INSPECT, PLACE, REMOVE_OBSTACLE = "InspectObjectWhileLiftedFromTable", "PlaceObjectOnTable", "RemoveObstacleWithGripper"


@pytest.fixture(scope="module")
def understanding(registry):
    return Understanding(registry, ["pick and place", "kitchen round"])


def add(skill, at=None):
    return {"intent": "add_action", "skill": skill, "at": at}


PHRASES = {
    "add action": [
        ("add reach object", [add(REACH)]),
        ("Add the reach object.", [add(REACH)]),
        ("then grasp the object", [add(GRASP)]),
        ("next, grab the object please", [add(GRASP)]),
        ("could you please reach for the object", [add(REACH)]),
        ("now lift object", [add(LIFT)]),
        ("add the free arm step", [add(FREE)]),
        ("free the arm from under the table", [add(FREE)]),
        ("and then place the object on the table", [add(PLACE)]),
        ("um, add, uh, reach object", [add(REACH)]),
    ],
    "compound": [
        ("add free arm, reach object and grasp object", [add(FREE), add(REACH), add(GRASP)]),
        ("free the arm, reach the object and grasp the object", [add(FREE), add(REACH), add(GRASP)]),
        ("add free arm then reach object then grasp object", [add(FREE), add(REACH), add(GRASP)]),
        ("insert lift object and inspect object at position 4", [add(LIFT, {"index": 4}), add(INSPECT, {"index": 5})]),
        ("add reach object and grasp object after free arm",
         [add(REACH, {"after": FREE}), add(GRASP, {"after": REACH})]),
    ],
    "positions": [
        ("insert inspect object at position 4", [add(INSPECT, {"index": 4})]),
        ("insert inspect object at position four", [add(INSPECT, {"index": 4})]),
        ("put inspect object in the fourth position", [add(INSPECT, {"index": 4})]),
        ("add grasp object as step 3", [add(GRASP, {"index": 3})]),
        ("put lift object before inspect object", [add(LIFT, {"before": INSPECT})]),
        ("add reach object after free arm", [add(REACH, {"after": FREE})]),
        ("add free arm at the start", [add(FREE, {"index": 1})]),
        ("add free arm at the beginning", [add(FREE, {"index": 1})]),
        ("add place object at the end", [add(PLACE)]),
        ("insert grasp object before step 3", [add(GRASP, {"index": 3})]),
        ("insert grasp object after step 2", [add(GRASP, {"index": 3})]),
        ("add reach object in front of grasp object", [add(REACH, {"before": GRASP})]),
    ],
    "goal": [
        ("the task is done when the object is placed on the table", [{"intent": "add_condition", "condition": "ObjectPlacedOnTable"}]),
        ("The task is finished once the object is placed", [{"intent": "add_condition", "condition": "ObjectPlacedOnTable"}]),
        ("it's done when the object is inspected", [{"intent": "add_condition", "condition": "ObjectInspectedWhileLiftedFromTable"}]),
        ("add goal object placed", [{"intent": "add_condition", "condition": "ObjectPlacedOnTable"}]),
        ("stop when the object is placed on the table", [{"intent": "add_condition", "condition": "ObjectPlacedOnTable"}]),
        ("the task is done when the object is inspected and the object is placed",
         [{"intent": "add_condition", "condition": "ObjectInspectedWhileLiftedFromTable"},
          {"intent": "add_condition", "condition": "ObjectPlacedOnTable"}]),
    ],
    "chain": [
        ("check if obstacle removed, otherwise remove obstacle",
         [{"intent": "add_chain", "condition": "ObstacleRemoved", "actions": [REMOVE_OBSTACLE], "at": None, "replace": None}]),
        ("check whether the obstacle is removed, otherwise remove the obstacle",
         [{"intent": "add_chain", "condition": "ObstacleRemoved", "actions": [REMOVE_OBSTACLE], "at": None, "replace": None}]),
        ("if the obstacle is not removed, remove the obstacle",
         [{"intent": "add_chain", "condition": "ObstacleRemoved", "actions": [REMOVE_OBSTACLE], "at": None, "replace": None}]),
        ("if not obstacle removed then remove obstacle",
         [{"intent": "add_chain", "condition": "ObstacleRemoved", "actions": [REMOVE_OBSTACLE], "at": None, "replace": None}]),
        ("check if obstacle removed otherwise remove obstacle before reach object",
         [{"intent": "add_chain", "condition": "ObstacleRemoved", "actions": [REMOVE_OBSTACLE],
           "at": {"before": REACH}, "replace": None}]),
        ("check if the object is grasped, otherwise reach object and grasp object at position 3",
         [{"intent": "add_chain", "condition": "ObjectGraspedWithGripper", "actions": [REACH, GRASP],
           "at": {"index": 3}, "replace": None}]),
        ("make reach object robust: check if object reached otherwise reach object",
         [{"intent": "add_chain", "condition": "ObjectReachedWithArm", "actions": [REACH], "at": None,
           "replace": {"name": REACH}}]),
        ("make step 2 more robust by checking... check if object reached otherwise reach object",
         [{"intent": "add_chain", "condition": "ObjectReachedWithArm", "actions": [REACH], "at": None,
           "replace": {"step": 2}}]),
    ],
    "remove": [
        ("remove step 3", [{"intent": "remove", "target": {"step": 3}}]),
        ("delete the third step", [{"intent": "remove", "target": {"step": 3}}]),
        ("remove step 2.1", [{"intent": "remove", "target": {"step": "2.1"}}]),
        ("remove step two point one", [{"intent": "remove", "target": {"step": "2.1"}}]),
        ("remove the obstacle check", [{"intent": "remove", "target": {"name": "ObstacleRemoved"}}]),
        ("remove reach object", [{"intent": "remove", "target": {"name": REACH}}]),
        ("get rid of the last step", [{"intent": "remove", "target": {"last": True}}]),
        ("remove goal 1", [{"intent": "remove", "target": {"condition": 1}}]),
        ("remove the first condition", [{"intent": "remove", "target": {"condition": 1}}]),
        ("remove alternative 2", [{"intent": "remove", "target": {"alternative": 2}}]),
        ("take out the grasp object step", [{"intent": "remove", "target": {"name": GRASP}}]),
    ],
    "move": [
        ("move step 3 to position 1", [{"intent": "move", "target": {"step": 3}, "at": {"index": 1}}]),
        ("move lift object before inspect object", [{"intent": "move", "target": {"name": LIFT}, "at": {"before": INSPECT}}]),
        ("move the last step to the start", [{"intent": "move", "target": {"last": True}, "at": {"index": 1}}]),
        ("move step 1 to the end", [{"intent": "move", "target": {"step": 1}, "at": None}]),
    ],
    "session": [
        ("undo", [{"intent": "undo"}]),
        ("undo that", [{"intent": "undo"}]),
        ("Undo the last change, please.", [{"intent": "undo"}]),
        ("undo three times", [{"intent": "undo", "steps": 3}]),
        ("undo 2 steps", [{"intent": "undo", "steps": 2}]),
        ("redo", [{"intent": "redo"}]),
        ("redo that twice", [{"intent": "redo", "steps": 2}]),
        ("execute", [{"intent": "execute"}]),
        ("run it", [{"intent": "execute"}]),
        ("run the task", [{"intent": "execute"}]),
        ("try again", [{"intent": "execute"}]),
        ("go ahead", [{"intent": "execute"}]),
        ("stop", [{"intent": "stop"}]),
        ("stop the robot now", [{"intent": "stop"}]),
        ("halt", [{"intent": "stop"}]),
        ("save as pick and place", [{"intent": "save", "name": "pick and place"}]),
        ("save the tree as kitchen round", [{"intent": "save", "name": "kitchen round"}]),
        ("save", [{"intent": "save", "name": None}]),
        ("load pick and place", [{"intent": "load", "name": "pick and place"}]),
        ("open the tree kitchen round", [{"intent": "load", "name": "kitchen round"}]),
        ("new tree", [{"intent": "new", "name": None}]),
        ("start a new task called tidy up", [{"intent": "new", "name": "tidy up"}]),
        ("add pick and place as an alternative", [{"intent": "add_alternative", "name": "pick and place"}]),
        ("show the tree", [{"intent": "show"}]),
        ("show me the tree", [{"intent": "show"}]),
        ("what can you do", [{"intent": "list_skills"}]),
        ("What can you do?", [{"intent": "list_skills"}]),
        ("list the skills", [{"intent": "list_skills"}]),
        ("help", [{"intent": "help"}]),
        ("yes", [{"intent": "yes"}]),
        ("yes please", [{"intent": "yes"}]),
        ("ok", [{"intent": "yes"}]),
        ("no", [{"intent": "no"}]),
        ("nope", [{"intent": "no"}]),
    ],
    "mixed": [
        ("add grasp object and then run it", [add(GRASP), {"intent": "execute"}]),
        ("undo and then show the tree", [{"intent": "undo"}, {"intent": "show"}]),
        ("save as pick and place and then run it", [{"intent": "save", "name": "pick and place"}, {"intent": "execute"}]),
    ],
}
CASES = [(kind, text, intents) for kind, items in PHRASES.items() for text, intents in items]


@pytest.mark.parametrize("kind, text, intents", CASES, ids=[f"{k}: {t}" for k, t, _ in CASES])
def test_phrasings(understanding, kind, text, intents):
    result = understanding.parse(text)
    assert result.understood, result.to_json()
    assert result.intents == intents


def test_put_is_a_move_when_the_step_is_already_there(understanding, registry):
    tree = phase1_tree(registry)
    assert understanding.parse("put lift object before reach object", tree).intents == [
        {"intent": "move", "target": {"name": LIFT}, "at": {"before": REACH}}]
    assert understanding.parse("put lift object before reach object").intents == [add(LIFT, {"before": REACH})]


def test_before_the_last_step_needs_the_tree(understanding, registry):
    assert understanding.parse("add grasp object before the last step", phase1_tree(registry)).intents == [
        add(GRASP, {"index": 6})]


def test_a_slip_in_one_long_word_is_understood(understanding):
    result = understanding.parse("add reach objct")
    assert result.understood and result.intents == [add(REACH)]
    assert result.corrections == [("objct", "object", pytest.approx(5 / 6))]


def test_unsure_corrections_become_a_question(understanding):
    result = understanding.parse("add reech objct")
    assert not result.understood and result.question == "Did you mean 'add reach object'?"
    assert understanding.parse("remve stpe 3").question == "Did you mean 'remove step 3'?"


def test_nonsense_gets_suggestions_and_no_intents(understanding):
    for text in ("what is the weather like", "asdf qwerty", "banana", "", "   ", "!!!"):
        result = understanding.parse(text)
        assert not result.understood and result.intents == [] and result.suggestions, text
        assert result.to_json()["intents"] == []


def test_a_step_inside_a_chain_cannot_be_a_place_to_insert(understanding):
    result = understanding.parse("add grasp object before step 2.1")
    assert not result.understood and "given by its number or its name" in result.problem


@given(st.text(max_size=80))
def test_fuzz_random_text_never_raises(understanding, text):
    result = understanding.parse(text)
    assert isinstance(result.understood, bool)
    if not result.understood:
        assert result.intents == [] and (result.suggestions or result.question or result.problem)


WORDS = ["add", "reach", "object", "the", "remove", "step", "3", "check", "if", "otherwise", "obstacle", "and",
         "then", "undo", "run", "it", "zzz", "before", "after", "at", "position", "banana", "save", "as", ",", "."]


@given(st.lists(st.sampled_from(WORDS), max_size=14))
def test_fuzz_garbled_command_words_never_raise(understanding, words):
    result = understanding.parse(" ".join(words))
    assert result.understood or result.intents == []
