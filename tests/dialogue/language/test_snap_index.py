"""The snapper's index (issue 15): the grammar's sentences made ready once must snap exactly as
SNAP_SCORER over the plain list does (same sentences, same scores, same order), only faster."""

from __future__ import annotations

import random

import pytest
from rapidfuzz import process

from dialogue.language.understanding import SNAP_SCORER, SnapIndex, Understanding, closest, snap

GAPS = [" ", " ", " ", "  ", "\t", "\xa0", "\x85", "\u3000", "\u2009", "\n"]  # NBSP and NEL are not gaps to rapidfuzz
JUNK = ["banana", "objct", "reech", "stpe", "…", "-1", "4.5", "'\"", "\\", "\x1b[2J", "🙂", "ÄÖ", ""]


@pytest.fixture(scope="module")
def sentences(registry):
    return Understanding(registry, ["pick and place", "tidy up"]).sentences


def reference(text, sentences, cutoff, limit):
    return [(s, score) for s, score, _ in process.extract(text, sentences, scorer=SNAP_SCORER, limit=limit,
                                                          score_cutoff=cutoff)]


def lines(sentences, count, seed=15):
    rng = random.Random(seed)
    words = sorted({w for s in sentences for w in s.split()}) + JUNK
    for i in range(count):
        if i % 3 == 0:  # a sentence of the grammar, slightly wrong: what snapping is for
            said = rng.choice(sentences).split()
            if len(said) > 1 and rng.random() < 0.7:
                del said[rng.randrange(len(said))]
            if rng.random() < 0.5:
                said.insert(rng.randrange(len(said) + 1), rng.choice(words))
        else:
            said = [rng.choice(words) for _ in range(rng.randint(1, 14 if i % 50 else 200))]
        yield "".join(rng.choice(GAPS) + word for word in said).strip(" ") if rng.random() < 0.5 else " ".join(said)


def test_the_index_snaps_exactly_as_the_scorer_over_the_list(sentences):
    index = SnapIndex(sentences)
    for text in lines(sentences, 600):
        for cutoff, limit in ((30, 3), (55, 3), (75, 1), (85, 5)):
            found = [(m.text, m.score) for m in index.closest(text, cutoff, limit)]
            assert found == reference(text, sentences, cutoff, limit), (text, cutoff)


def test_a_plain_list_is_snapped_the_same_way(sentences):
    for text in ("add reech object", "remove step thre", "banana", "the task is done when placed"):
        assert [(m.text, m.score) for m in closest(text, sentences, 55)] == reference(text, sentences, 55, 3)
        best = snap(text, list(sentences), 75)
        assert (best and (best.text, best.score)) == (reference(text, sentences, 75, 1) or [None])[0]


def test_a_line_longer_than_any_sentence_could_match_finds_nothing_as_the_scorer_says(sentences):
    index = SnapIndex(sentences)
    longest = max(map(len, sentences))
    for words in (40, 400, 4000):
        text = " ".join(["add reach object"] * words)
        assert len(text) > longest
        for cutoff in (55, 75):
            assert [(m.text, m.score) for m in index.closest(text, cutoff)] == reference(text, sentences, cutoff, 3)
    # at a cut-off of 0 nothing is ruled out by length: the closest are still found
    assert index.closest("add reach object " * 50, 0, 1)


def test_the_index_is_a_sequence_of_the_sentences(sentences):
    index = SnapIndex(sentences)
    assert len(index) == len(sentences) and list(index) == list(sentences) and index[0] == sentences[0]
    assert SnapIndex([]).closest("anything", 0) == []
    with pytest.raises(ValueError):
        SnapIndex(["caf\u00e9"])  # rapidfuzz splits such text its own way: a plain list snaps it
