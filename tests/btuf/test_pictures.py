"""Pictures: symbols, spoken names, step numbers, run colours, no-Graphviz fallback."""

from __future__ import annotations

import os
import shutil
import tempfile

import pydot.core as pydot_core
import pytest

from btuf import BTUFError, render, text_tree, to_dot
from btuf.errors import WriteFailed
import btuf.pictures as render_module


def test_text_tree_shows_symbols_names_and_numbers(phase2, registry):
    text = text_tree(phase2, registry)
    lines = text.splitlines()
    assert lines[0] == "? pick inspect place"
    assert "│       ├── 2. ? check" in text
    assert "│       │   └── 2.1 [remove obstacle]" in text
    assert "│   │   ├── goal 1 (object placed)" in text
    assert "│       └── 7. [place object]" in text
    assert lines[-1] == "└── [reset]"


def test_text_tree_marks_last_run(phase1, registry):
    reach = next(n for n in phase1.nodes() if n.skill == "ReachObjectWithArm")
    free = next(n for n in phase1.nodes() if n.skill == "FreeArmFromUnderneathTable")
    text = text_tree(phase1, registry, {reach.id: "failure", free.id: "success"})
    assert "1. [free arm]  ✓" in text and "2. [reach object]  ✗" in text


def test_text_tree_prints_names_without_escape_sequences(phase1, registry):
    # Issue 15: ANSI escape sequences in names reached the terminal raw.
    text = text_tree(phase1.renamed("\x1b[2J\x1b]0;owned\x07pick\nplace"), registry)
    assert text.splitlines()[0] == "? pick place" and "\x1b" not in text


def test_dot_shapes_labels_and_colours(phase2, registry):
    reach = next(n for n in phase2.nodes() if n.skill == "ReachObjectWithArm")
    dot = to_dot(phase2, registry, {reach.id: "failure"}).to_string()
    assert f'{reach.id} [label="3. reach object", shape=box, fillcolor="#f4a3a3"' in dot
    assert 'label="obstacle removed", shape=ellipse' in dot
    assert 'label="2. ? check"' in dot and 'label="→ steps"' in dot


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz is not installed")
@pytest.mark.parametrize("suffix, magic", [(".png", b"\x89PNG"), (".svg", b"<?xml")])
def test_png_and_svg(phase2, registry, tmp_path, suffix, magic):
    picture = render(phase2, tmp_path / f"tree{suffix}", registry)
    assert picture.image.read_bytes().startswith(magic)
    assert picture.dot.exists()


def test_without_graphviz_writes_dot_and_says_so_once(phase1, registry, tmp_path, monkeypatch):
    monkeypatch.setattr(render_module, "graphviz_available", lambda: False)
    monkeypatch.setattr(render_module, "_warned_missing", False)
    first = render(phase1, tmp_path / "a.png", registry)
    second = render(phase1, tmp_path / "b.png", registry)
    assert first.image is None and first.dot.exists()
    assert "apt-get install graphviz" in first.note
    assert second.note == ""


@pytest.mark.parametrize("name", ["x.jpg", "x.gif", "x.bmp", "x.pdf"])
def test_other_formats_name_the_ones_btuf_writes(phase1, registry, tmp_path, name):
    # Issue 15: `--picture x.jpg` or `x.gif` crashed (exit 70).
    with pytest.raises(BTUFError, match=r"as \.png or \.svg, not \.(jpg|gif|bmp|pdf)"):
        render(phase1, tmp_path / name, registry)
    assert list(tmp_path.iterdir()) == []


def test_a_parent_that_is_a_file_is_a_message(phase1, registry, tmp_path):
    # Issue 15: `--picture somefile/x.png` crashed.
    (tmp_path / "somefile").write_text("x")
    with pytest.raises(BTUFError, match="is a file, not a folder"):
        render(phase1, tmp_path / "somefile" / "x.png", registry)


def test_a_picture_never_writes_through_a_link(phase1, registry, tmp_path):
    victim = tmp_path / "victim"
    victim.write_text("theirs")
    (tmp_path / "tree.dot").symlink_to(victim)
    with pytest.raises(BTUFError, match="symbolic link"):
        render(phase1, tmp_path / "tree.png", registry)
    assert victim.read_text() == "theirs"


def test_a_full_disk_is_a_message_not_a_crash(phase1, registry, tmp_path, monkeypatch):
    # Issue 15: a full disk killed the chat on the picture write.
    def full(fd, data):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "write", full)
    with pytest.raises(WriteFailed, match="no space left on the disk"):
        render(phase1, tmp_path / "tree.png", registry)


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz is not installed")
def test_no_temp_files_are_made(phase1, registry, tmp_path, monkeypatch):
    # Issue 15: pydot's temp files were left behind; pictures are now drawn in memory.
    def no_temp(*args, **kwargs):
        raise AssertionError("render made a temp file")

    monkeypatch.setattr(pydot_core.tempfile, "TemporaryDirectory", no_temp)
    monkeypatch.setattr(pydot_core.tempfile, "NamedTemporaryFile", no_temp)
    monkeypatch.setattr(tempfile, "mkstemp", no_temp)
    picture = render(phase1, tmp_path / "tree.svg", registry)
    assert picture.image.read_bytes().startswith(b"<?xml")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tree.dot", "tree.svg"]


# -- a run as the picture shows it: the legend, the root by the outcome, halted steps done ----------------


def by_skill(tree, skill):
    return next(n for n in tree.nodes() if n.skill == skill)


def roles(tree):
    from btuf.model import Role

    return {role: next(n for n in tree.nodes() if n.role is role) for role in (Role.BEHAVIOUR, Role.GOAL, Role.STEPS)}


def test_the_picture_has_the_legend_of_symbols_and_colours(phase1, registry):
    from btuf.pictures import LEGEND_COLOURS, LEGEND_SYMBOLS

    dot = to_dot(phase1, registry).to_string()
    assert "Legend" in dot
    for symbol, meaning in LEGEND_SYMBOLS:
        assert meaning in dot
    for status, colour, meaning in LEGEND_COLOURS:
        assert f'BGCOLOR="{colour}"' in dot and meaning in dot
    assert "Legend" not in to_dot(phase1, registry, legend=False).to_string()


def test_a_failed_run_is_never_green_at_the_top(phase1, registry):
    from btuf.model import Role

    behaviour = roles(phase1)[Role.BEHAVIOUR]
    reset = [n for n in phase1.root.children if n is not behaviour][0]
    reach = by_skill(phase1, "ReachObjectWithArm")
    # what the runner records: the reset catches the failure, so the root itself succeeded
    statuses = {phase1.root.id: "success", behaviour.id: "failure", reach.id: "failure", reset.id: "success"}
    dot = to_dot(phase1, registry, statuses).to_string()
    assert f'{phase1.root.id} [label="? pick inspect place", shape=box, fillcolor="#f4a3a3"' in dot
    assert text_tree(phase1, registry, statuses).splitlines()[0] == "? pick inspect place  ✗"
    assert render_module.shown_statuses(phase1, statuses, "failure")[phase1.root.id] == "failure"
    assert render_module.shown_statuses(phase1, {**statuses, behaviour.id: "success"})[phase1.root.id] == "success"


def test_a_step_halted_because_the_goal_came_true_is_shown_done(phase1, registry):
    from btuf.model import Role

    parts = roles(phase1)
    goal_check = parts[Role.GOAL].children[0]
    place = by_skill(phase1, "PlaceObjectOnTable")
    statuses = {phase1.root.id: "running", parts[Role.BEHAVIOUR].id: "success", parts[Role.GOAL].id: "success",
                goal_check.id: "success", parts[Role.STEPS].id: "running", place.id: "running"}
    shown = render_module.shown_statuses(phase1, statuses, "success")
    assert shown[place.id] == shown[parts[Role.STEPS].id] == shown[phase1.root.id] == "success"
    assert "6. [place object]  ✓" in text_tree(phase1, registry, {**statuses, phase1.root.id: "success"})


def test_a_stopped_or_unfinished_run_keeps_running_as_running(phase1, registry):
    place = by_skill(phase1, "PlaceObjectOnTable")
    statuses = {phase1.root.id: "running", place.id: "running"}
    assert render_module.shown_statuses(phase1, statuses) == statuses  # still going
    assert render_module.shown_statuses(phase1, statuses, "stopped")[place.id] == "running"


def test_outlined_nodes_get_a_thick_outline(phase2, registry):
    chain = next(n for n in phase2.nodes() if n.skill == "RemoveObstacleWithGripper")
    graph = to_dot(phase2, registry, outlined={chain.id})
    outlined = [n for n in graph.get_nodes() if n.get("penwidth") == "3"]
    assert [n.get_name().strip('"') for n in outlined] == [chain.id]
