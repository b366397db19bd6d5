"""The caregivers' phrasings, read as BTUF reads them in a session (tests/language/corpus.py says how they are scored).

The two tuning corpora were written by eight personas before anyone read
the grammar, and the language was built against them; the held-out corpus,
by four other personas, is only measured. `tests/benchmarks/bench_language.py`
prints the table per category.
"""

from __future__ import annotations

import pytest

from .corpus import measure

# What the language reaches on the corpora it was built against (DESIGN.md §5); a change that reads
# fewer of them as meant, or any more of them wrongly, fails here.
TUNED = {"caregivers": 0.96, "caregivers_more": 0.97}


@pytest.fixture(scope="module")
def results(registry):
    return {name: measure(name, registry) for name in (*TUNED, "heldout", "heldout_more")}


@pytest.mark.parametrize("name", sorted(TUNED))
def test_the_tuning_corpora_are_read_as_meant(results, name):
    result = results[name]
    assert result.rate("meant") >= TUNED[name], result.table() + "\n" + "\n".join(result.failures("missed")[:40])


@pytest.mark.parametrize("name", [*sorted(TUNED), "heldout", "heldout_more"])
def test_nothing_is_done_silently_that_was_not_meant(results, name):
    assert results[name].failures("wrong") == []


def test_every_stop_is_a_stop(results):
    for name, result in results.items():
        for line, reading, _ in result.lines:
            if line.category == "stop" and line.context == "running":
                # the stop is done at once; a command after it ("stop. then remove step 5") is asked about
                assert reading.intents[:1] == ('{"intent": "stop"}',), (name, line.text)
                assert reading.kind == "applied" or len(reading.intents) > 1, (name, line.text)


def test_off_topic_requests_never_act(results):
    for name, result in results.items():
        for line, reading, _ in result.lines:
            if line.expect == "refuse":
                assert reading.kind != "applied", (name, line.text, reading)
