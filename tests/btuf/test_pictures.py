"""Pictures: symbols, spoken names, step numbers, run colours, no-Graphviz fallback."""

from __future__ import annotations

import shutil

import pytest

from btuf import render, text_tree, to_dot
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
