"""Hypothesis properties: random edits keep a valid guided tree, undo is exact,
save -> load is the identity, and no input makes the loader raise anything but
the project's error type."""

from __future__ import annotations

import json

import pytest
from hypothesis import given, strategies as st

from btuf import (
    AddAction, AddAlternative, AddChain, AddCondition, After, Alternative, Before, BTUFError, Condition, History,
    Index, Last, Move, Named, Remove, Step, TreeFileError, apply, files, new_tree,
)
from btuf.validate import check_tree
from skills import load_registry

REGISTRY = load_registry(plugins=False)
ACTIONS = [s.id for s in REGISTRY.actions()]
CONDITIONS = [s.id for s in REGISTRY.conditions()]

small = st.integers(min_value=0, max_value=8)
behaviour = st.integers(min_value=0, max_value=1)
steps = st.builds(lambda a, b, beh: Step(*((a,) if b == 0 else (a, b)), behaviour=beh), small, st.integers(0, 3), behaviour)
targets = st.one_of(
    steps,
    st.builds(Condition, small, behaviour),
    st.builds(Alternative, st.integers(0, 2)),
    st.builds(Named, st.sampled_from(ACTIONS + CONDITIONS), behaviour),
    st.builds(Last, behaviour),
)
positions = st.one_of(st.none(), st.builds(Index, small, behaviour), st.builds(Before, targets), st.builds(After, targets))
saved = new_tree("saved")
edits = st.one_of(
    st.builds(AddAction, st.sampled_from(ACTIONS + CONDITIONS[:1]), positions, behaviour),
    st.builds(AddCondition, st.sampled_from(CONDITIONS), behaviour),
    st.builds(AddChain, st.sampled_from(CONDITIONS), st.lists(st.sampled_from(ACTIONS), max_size=3).map(tuple),
              positions, st.one_of(st.none(), targets), behaviour),
    st.builds(Remove, targets),
    st.builds(Move, targets, positions),
    st.just(AddAlternative("saved", saved)),
)


def run_edits(sequence):
    """Apply what applies; refused edits must leave the tree exactly as it was."""
    history = History(new_tree("prop"))
    for edit in sequence:
        before = history.current
        try:
            history.apply([edit], REGISTRY)
        except BTUFError:
            assert history.current is before
    return history


@given(st.lists(edits, max_size=25))
def test_random_edits_leave_a_valid_guided_tree(sequence):
    history = run_edits(sequence)
    check_tree(history.current, REGISTRY)
    ids = [n.id for n in history.current.nodes()]
    assert len(ids) == len(set(ids))


@given(st.lists(edits, max_size=20), st.data())
def test_undo_k_steps_restores_the_tree_k_steps_back(sequence, data):
    history = History(new_tree("prop"))
    seen = [history.current]
    for edit in sequence:
        try:
            history.apply([edit], REGISTRY)
        except BTUFError:
            continue
        seen.append(history.current)
    k = data.draw(st.integers(0, len(seen) - 1))
    if k:
        history.undo(k)
    assert history.current == seen[len(seen) - 1 - k]
    if k:
        history.redo(k)
    assert history.current == seen[-1]


@given(st.lists(edits, max_size=20), st.sampled_from(["yaml", "json"]))
def test_save_then_load_is_the_identity(sequence, fmt):
    tree = run_edits(sequence).current
    assert files.loads(files.dumps(tree, fmt), REGISTRY) == tree


@given(st.binary(max_size=2000))
def test_random_bytes_raise_only_tree_file_errors(raw):
    try:
        files.loads(raw, REGISTRY)
    except TreeFileError:
        pass


json_values = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False) | st.text(max_size=20),
    lambda children: st.lists(children, max_size=4) | st.dictionaries(st.text(max_size=10), children, max_size=4),
    max_leaves=30,
)
node_keys = st.sampled_from(["kind", "id", "skill", "role", "label", "policy", "children", "btuf_tree", "name", "root"])
tree_like = st.recursive(
    st.sampled_from(["sequence", "fallback", "action", "condition", "n1", "Idler", "root", 1, None]),
    lambda children: st.lists(children, max_size=3) | st.dictionaries(node_keys, children, max_size=6),
    max_leaves=40,
)


@given(st.one_of(json_values, tree_like), st.sampled_from(["json", "yaml"]))
def test_random_documents_raise_only_tree_file_errors(value, fmt):
    import yaml

    text = json.dumps(value) if fmt == "json" else yaml.safe_dump(value)
    try:
        files.loads(text, REGISTRY)
    except TreeFileError:
        pass


@given(st.lists(edits, max_size=15), st.integers(0, 3000))
def test_truncated_tree_files_raise_only_tree_file_errors(sequence, cut):
    text = files.dumps(run_edits(sequence).current)
    try:
        files.loads(text[:cut], REGISTRY)
    except TreeFileError:
        pass


def test_edit_on_any_tree_reports_in_words():
    # A sanity anchor for the properties above: refusals are messages, not crashes.
    with pytest.raises(BTUFError, match=r"^There is no step 3; the tree has no steps yet\.$"):
        apply(new_tree(), Remove(Step(3)), REGISTRY)
