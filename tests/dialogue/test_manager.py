"""The dialogue manager as a state machine: inputs in, replies and effects out; no audio, no arm."""

from __future__ import annotations

import pytest

from btuf import NullWorld, TreeStore, files
from dialogue.language.intents import INTENTS, is_edit
from dialogue.manager import DialogueManager, State

from ..btuf.scripted import F, R, S, ScriptedSkills
from ..conftest import phase1_tree


def manager_for(tmp_path, skills=None, **kwargs):
    skills = skills or ScriptedSkills()
    return DialogueManager(skills.registry(), tmp_path / "session", store=TreeStore(tmp_path / "store"),
                           world_factory=NullWorld, pictures=False, **kwargs)


def test_each_edit_is_read_back_and_the_tree_shown(tmp_path):
    manager = manager_for(tmp_path)
    turn = manager.handle("add free arm and reach object")
    assert turn.changed and turn.replies == ["Added 'free arm' as step 1.", "Added 'reach object' as step 2."]
    assert "1. [free arm]" in turn.tree_text and "2. [reach object]" in turn.tree_text
    assert manager.ac == 1 and manager.turns == 1


def test_a_compound_phrase_is_one_undo_step(tmp_path):
    manager = manager_for(tmp_path)
    manager.handle("add free arm, reach object and grasp object")
    manager.handle("undo")
    assert manager.tree.tbtn == 6 and manager.ac == 2


def test_a_failing_edit_changes_nothing_and_says_why(tmp_path):
    manager = manager_for(tmp_path)
    manager.handle("add free arm")
    turn = manager.handle("add reach object and grasp object before step 5")
    assert not turn.changed and manager.tree.tbtn == 7
    assert turn.reply == "There is no position 5 in the tree: it has 1 step, so positions 1 to 2."


def test_failure_asks_for_help_and_the_fix_goes_before_the_failed_step(tmp_path):
    skills = ScriptedSkills({"ReachObjectWithArm": [F], "ObjectPlacedOnTable": [F]},
                            reasons={"ReachObjectWithArm": "I could not reach the object: an obstacle is in the way."})
    manager = manager_for(tmp_path, skills, start=phase1_tree(skills.registry()))
    turn = manager.handle("run it")
    assert turn.reply == ("Step 2 failed. I could not reach the object: an obstacle is in the way. "
                          "How should I handle this?")
    assert manager.teaching is not None
    turn = manager.handle("check if obstacle removed, otherwise remove obstacle")
    assert turn.replies[0] == "Added step 2: check 'obstacle removed', otherwise 'remove obstacle'."
    assert manager.teaching is None
    skills.scripts["ReachObjectWithArm"] = [S]
    assert manager.handle("try again").reply.startswith("Done: the task succeeded")


def test_a_fix_that_says_where_goes_there(tmp_path):
    skills = ScriptedSkills({"GraspObjectWithGripper": [F], "ObjectPlacedOnTable": [F]})
    manager = manager_for(tmp_path, skills, start=phase1_tree(skills.registry()))
    manager.handle("run it")
    turn = manager.handle("add reach object at the start")
    assert turn.replies[0] == "Added 'reach object' as step 1."


def test_stop_while_running_halts_within_a_tick(tmp_path):
    skills = ScriptedSkills({"FreeArmFromUnderneathTable": [R], "ObjectPlacedOnTable": [F]})
    asked = []

    def should_stop():
        asked.append(True)
        return len(asked) >= 3

    manager = manager_for(tmp_path, skills, start=phase1_tree(skills.registry()), should_stop=should_stop)
    turn = manager.handle("run it")
    assert turn.reply == "Stopped. The arm is holding still."
    assert manager.run_reports[-1].outcome == "stopped" and manager.run_reports[-1].ticks == 3


def test_questions_are_answered_by_yes_and_no_and_dropped_by_anything_else(tmp_path):
    manager = manager_for(tmp_path)
    assert manager.handle("add reech objct").reply == "Did you mean 'add reach object'?"
    assert manager.handle("no").reply == "OK, I left it as it was." and manager.tree.tbtn == 6
    manager.handle("add reech objct")
    turn = manager.handle("add free arm")  # something else: the question is dropped
    assert turn.replies == ["Added 'free arm' as step 1."]
    assert manager.handle("yes").reply == "There is nothing to confirm."


def test_loading_over_unsaved_work_asks_first(tmp_path):
    manager = manager_for(tmp_path)
    manager.handle("add free arm")
    manager.handle("save as first")
    manager.handle("new tree")
    manager.handle("add reach object")
    assert manager.handle("load first").reply == "The tree has changes that are not saved. Load 'first' anyway?"
    assert manager.tree.tbtn == 7
    assert manager.handle("yes").reply == "Loaded 'first'."
    assert [n.skill for n in manager.tree.nodes() if n.skill and n.skill != "Idler"] == ["FreeArmFromUnderneathTable"]


def test_ambiguous_names_get_a_clarifying_question(tmp_path):
    manager = manager_for(tmp_path)
    manager.handle("add reach object, grasp object and reach object")
    turn = manager.handle("remove reach object")
    assert not turn.changed
    assert turn.reply == ("'reach object' is at step 1 and step 3. Which one do you mean? "
                          "Say it with the number, for example 'remove step 3'.")


def test_unknown_saved_tree_is_a_message(tmp_path):
    manager = manager_for(tmp_path)
    assert manager.handle("load kitchen").reply == "There are no saved trees yet."
    manager.handle("add free arm")
    manager.handle("save as kitchen round")
    assert manager.handle("load garden tour").reply == "There is no saved tree called 'garden tour'. Saved trees: 'kitchen round'."
    # a name close to a saved one is asked about, never loaded by a loose match (issue 14)
    assert manager.handle("load kitchen rund").reply == "There is no saved tree called 'kitchen rund'. Did you mean 'kitchen round'?"
    assert manager.handle("yes").reply in ("Loaded 'kitchen round'.",
                                           "The tree has changes that are not saved. Load 'kitchen round' anyway?")


def test_no_robot_is_said_plainly(tmp_path):
    skills = ScriptedSkills()
    manager = DialogueManager(skills.registry(), tmp_path / "s", store=TreeStore(tmp_path / "store"), pictures=False)
    assert manager.handle("run it").reply == "There is no robot to run the task on in this session."


def test_a_reopened_session_restores_every_acknowledged_edit(tmp_path):
    first = manager_for(tmp_path)
    first.handle("add free arm, reach object and grasp object")
    first.handle("insert lift object at position 4")
    first.handle("undo")
    tree = first.tree
    del first  # a crash: nothing is closed or saved
    again = manager_for(tmp_path)
    assert again.restored == 3 and again.tree == tree
    assert again.handle("redo").replies == ["Redone: insert lift object at position 4."]


def test_pictures_are_written_to_the_session_folder(tmp_path):
    skills = ScriptedSkills()
    manager = DialogueManager(skills.registry(), tmp_path / "s", store=TreeStore(tmp_path / "store"))
    turn = manager.handle("add free arm")
    assert turn.picture is not None and turn.picture.startswith(str(tmp_path / "s" / "pictures"))


@pytest.mark.parametrize("text", ["what can you do", "help", "show the tree"])
def test_informative_inputs_change_nothing(tmp_path, text):
    manager = manager_for(tmp_path)
    turn = manager.handle(text)
    assert not turn.changed and turn.reply and manager.ac == 0


def test_the_tree_file_from_a_session_loads_back(tmp_path):
    manager = manager_for(tmp_path)
    manager.handle("the task is done when the object is placed on the table")
    manager.handle("add free arm, reach object and grasp object")
    path = files.save(manager.tree, tmp_path / "out.yaml")
    assert files.load(path).tbtn == manager.tree.tbtn == 10


def test_the_state_follows_questions_and_failures(tmp_path):
    skills = ScriptedSkills({"ReachObjectWithArm": [F], "ObjectPlacedOnTable": [F]})
    manager = manager_for(tmp_path, skills, start=phase1_tree(skills.registry()))
    assert manager.state is State.EDITING
    manager.handle("add reech objct")
    assert manager.state is State.ASKING
    manager.handle("no")
    assert manager.state is State.EDITING
    manager.handle("run it")
    assert manager.state is State.TEACHING
    manager.handle("chek if obstcle removed, otherwise remove obstacle")  # a question while teaching ...
    assert manager.state is State.ASKING
    manager.handle("show the tree")  # ... dropped: still teaching
    assert manager.state is State.TEACHING and manager.teaching is not None
    manager.handle("check if obstacle removed, otherwise remove obstacle")
    assert manager.state is State.EDITING and manager.teaching is None


def test_a_question_asked_while_teaching_keeps_the_fix_before_the_failed_step(tmp_path):
    skills = ScriptedSkills({"ReachObjectWithArm": [F], "ObjectPlacedOnTable": [F]})
    manager = manager_for(tmp_path, skills, start=phase1_tree(skills.registry()))
    manager.handle("run it")
    assert manager.handle("chek if obstcle removed, otherwise remove obstacle").reply.startswith("Did you mean")
    turn = manager.handle("yes")
    assert turn.replies[0] == "Added step 2: check 'obstacle removed', otherwise 'remove obstacle'."
    assert manager.state is State.EDITING


def test_every_intent_that_is_not_an_edit_has_one_handler(tmp_path):
    manager = manager_for(tmp_path)
    assert set(manager.handlers) == {kind for kind in INTENTS if not is_edit(kind)}


def test_turns_print_their_intents_as_section_6_json(tmp_path):
    turn = manager_for(tmp_path).handle("add free arm and then undo")
    assert turn.to_json()["intents"] == [{"intent": "add_action", "skill": "FreeArmFromUnderneathTable", "at": None},
                                         {"intent": "undo"}]


from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

GARBLE = ["add", "reach", "objct", "remove", "step", "9", "undo", "zap", "check", "if", "otherwise", "the", "move",
          "to", "position", "banana", "grasp", "save", "as", "load", "new", "tree", "yes", "no", ",", "?"]


@settings(max_examples=40, deadline=None)
@given(st.lists(st.one_of(st.text(max_size=30), st.lists(st.sampled_from(GARBLE), max_size=10).map(" ".join)),
                min_size=1, max_size=6))
def test_fuzz_lines_always_get_a_reply_and_change_nothing_unless_understood(tmp_path_factory, lines):
    manager = manager_for(tmp_path_factory.mktemp("fuzz"))
    for line in lines:
        before = manager.tree
        parsed = manager.reader.read(line, before, manager.situation())  # how the dialogue reads it
        turn = manager.handle(line)
        assert turn.reply  # always an answer
        if manager.tree != before:
            # only a command that was understood (or a "yes" to a question) changes the tree
            assert parsed.understood


def test_after_save_as_the_tree_is_shown_under_its_saved_name(tmp_path, registry):
    # Issue 14's chat polish: after "save as X" the tree's header still said "new task".
    manager = DialogueManager(registry, tmp_path / "session", store=TreeStore(tmp_path / "store"), pictures=False)
    manager.handle("add free arm")
    assert manager.handle("show the tree").tree_text.splitlines()[0].startswith("? new task")
    assert manager.handle("save as cup check").reply.startswith("Saved as 'cup check'")
    turn = manager.handle("show the tree")
    assert turn.tree_text.splitlines()[0].startswith("? cup check")
    assert turn.replies[-1] == "This is 'cup check': 1 step, 7 nodes."
    assert manager.handle("add reach object").tree_text.splitlines()[0].startswith("? cup check")
    assert TreeStore(tmp_path / "store").load("cup check", registry).name == "cup check"
