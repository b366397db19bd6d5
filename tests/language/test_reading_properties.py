"""Properties of the reading: every sentence made from the lexicon is read; nothing without a skill or command word acts."""

from __future__ import annotations

import pytest
from hypothesis import assume, given, settings, strategies as st

from btuf import new_tree
from dialogue.language.reading import AMBIGUOUS, Reader, Situation
from skills import load_registry

REGISTRY = load_registry(plugins=False)
READER = Reader(REGISTRY, ("pick and place",))
TREE = new_tree("new task")
POLITE = ["", "please ", "could you ", "ok so ", "right, ", "now "]
THINGS = {thing: [w for w in words if " " not in w] for thing, words in REGISTRY.things.items()}


def _orders():
    """(sentence, skill): an action's verb with what it acts on, as people join them."""
    found = []
    for spec in REGISTRY.actions():
        for verb in spec.lexicon.verbs:
            if verb in ("check", "look", "put on") or len(verb.split()) > 4:
                continue  # frame words and destinations: read with what follows them, tested in the corpora
            if tuple(verb.split()) in AMBIGUOUS:
                continue  # "reset" alone asks whether a step or the scene is meant (tested below)
            thing = spec.lexicon.acts_on
            found.append((verb, thing, spec.id))
    return found


ORDERS = _orders()


@settings(max_examples=150, deadline=None)
@given(st.sampled_from(ORDERS), st.sampled_from(POLITE), st.integers(min_value=0, max_value=5), st.booleans())
def test_every_order_made_from_the_lexicon_is_read_as_its_skill(order, polite, which, it):
    verb, thing, skill = order
    words = THINGS.get(thing) or ["object"]
    said_thing = "it" if it else f"the {words[which % len(words)]}"
    first, _, rest = verb.partition(" ")
    if thing in ("", "arm"):
        said = verb
    elif rest.startswith(("on ", "onto ", "back on ")):  # "set the cup on the table": what, then where
        said = f"{first} {said_thing} {rest}"
    else:
        said = f"{verb} {said_thing}"
    command = READER.tolerant.session.command(said.split(), ())
    assume(command is None or command[1])  # "go for it" is an idiom for "run it", said whole
    read = READER.read(polite + said, TREE)
    intents = read.intents if read.understood else read.pending
    # to pick something up is to grasp it, then lift it
    expected = ["GraspObjectWithGripper", skill] if verb == "pick up" else [skill]
    assert [i.to_json() for i in intents] == [{"intent": "add_action", "skill": s, "at": None} for s in expected], said


COMMAND_AND_SKILL_WORDS = READER.tolerant.domain
EVERYDAY = sorted({
    "weather", "tomorrow", "kitchen", "garden", "flowers", "music", "sister", "doctor", "pills", "television", "biscuit",
    "lovely", "sunny", "raining", "tired", "hungry", "walk", "park", "bus", "letter", "phone", "birthday", "cake",
    "knitting", "newspaper", "radio", "window", "curtains", "dinner", "soup", "granddaughter", "holiday", "seaside",
} - COMMAND_AND_SKILL_WORDS)
GLUE = ["the", "a", "is", "was", "my", "your", "and", "it", "to", "in", "of", "very", "so", "we", "you", "i"]


@settings(max_examples=200, deadline=None)
@given(st.lists(st.sampled_from(EVERYDAY + GLUE), min_size=1, max_size=12), st.booleans(), st.booleans())
def test_talk_without_a_skill_or_command_word_never_acts(words, running, asking):
    read = READER.read(" ".join(words), TREE, Situation(running=running, asking=asking))
    assert not (read.understood and read.intents), (words, read.intents)


@pytest.mark.parametrize("said", ["halt, stop right now", "hold on, stop the arm", "STOP", "wait!", "freeze", "whoa whoa",
                                  "please be stopping now", "enough!", "pause", "no no no", "abort", "nooo!"])
def test_a_stop_is_never_refused_while_the_arm_moves(said):
    read = READER.read(said, TREE, Situation(running=True))
    assert read.understood and [i.name for i in read.intents][:1] == ["stop"]


@pytest.mark.parametrize("said", ["", "...", "?", "!!"])
def test_punctuation_alone_does_nothing_while_the_arm_moves(said):
    read = READER.read(said, TREE, Situation(running=True))
    assert not (read.understood and read.intents), read.intents


@pytest.mark.parametrize("said", ["reset", "Reset, please.", "start over", "ok start again"])
def test_words_that_mean_two_things_are_asked_about_never_done(said):
    read = READER.read(said, TREE)
    assert not read.understood and not read.pending and read.question and "scene" in read.question
