"""The canonical phrase of an edit parses back to the same intents (the history shows it; it can be typed again)."""

from __future__ import annotations

import pytest

from dialogue.canonical import canonical_phrase
from dialogue.language.understanding import Understanding

from ..conftest import phase2_tree

PHRASES = [
    "add reach object", "then grasp the object", "add free arm, reach object and grasp object",
    "insert inspect object at position 4", "put lift object before inspect object", "put lift object after grasp object",
    "the task is done when the object is placed on the table", "check if obstacle removed, otherwise remove obstacle",
    "make reach object robust: check if object reached otherwise reach object", "remove step 3",
    "remove the obstacle check", "remove the last step", "remove goal 1", "move step 2 to position 4",
    "move reach object to the end", "remove the obstacle first", "add free arm and then remove step 3",
]


@pytest.mark.parametrize("phrase", PHRASES)
def test_the_canonical_phrase_means_what_was_said(phrase, registry):
    understanding = Understanding(registry)
    tree = phase2_tree(registry)
    said = understanding.parse(phrase, tree)
    assert said.understood
    canonical = canonical_phrase(said.intents, registry)
    again = understanding.parse(canonical, tree)
    assert again.understood and again.intents == said.intents, canonical


def test_it_reads_like_the_grammar(registry):
    intents = Understanding(registry).parse("if the obstacle is not removed then remove obstacle before reach object").intents
    assert canonical_phrase(intents, registry) == "check if obstacle removed, otherwise remove obstacle before reach object"
