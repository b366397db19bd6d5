"""`btuf check` as a user runs it: exit 0, or exit 1 with one message."""

from __future__ import annotations

import os
import pickle
import subprocess
import sys

import pytest

from btuf import files

from ..btuf.test_files import HOSTILE

BTUF = [sys.executable, "-m", "btuf_cli"]


def btuf(*args, cwd=None):
    return subprocess.run([*BTUF, *map(str, args)], capture_output=True, text=True, timeout=60, cwd=cwd)


def test_valid_tree(phase2, tmp_path):
    path = files.save(phase2, tmp_path / "ok.yaml")
    result = btuf("check", path)
    assert result.returncode == 0, result.stderr
    assert "OK — 'pick inspect place', guided tree, 16 nodes." in result.stdout


@pytest.mark.parametrize("case", ["empty", "binary", "pickle", "python-tag", "alias-bomb", "deep-yaml",
                                  "truncated-yaml", "wrong-types", "huge", "not-guided"])
def test_hostile_files(case, tmp_path):
    raw, _pattern = HOSTILE[case]
    path = tmp_path / f"{case}.yaml"
    path.write_bytes(raw)
    result = btuf("check", path)
    assert result.returncode == 1
    assert "Traceback" not in result.stderr + result.stdout
    assert result.stderr.startswith(f"btuf: {path}")
    assert len(result.stderr.strip().splitlines()) == 1


def test_pickle_is_never_opened(tmp_path):
    marker = tmp_path / "owned"

    class Exploit:
        def __reduce__(self):
            return (os.system, (f"touch {marker}",))

    path = tmp_path / "tree.yaml"
    path.write_bytes(pickle.dumps(Exploit()))
    result = btuf("check", path)
    assert result.returncode == 1 and "pickle" in result.stderr
    assert not marker.exists()


def test_folder_and_missing_file(tmp_path):
    assert btuf("check", tmp_path).stderr.strip() == f"btuf: {tmp_path} is a folder, not a tree file."
    assert btuf("check", tmp_path / "x.yaml").returncode == 1


def test_every_command_has_help():
    import argparse

    from btuf_cli.main import build_parser

    subparsers = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    assert {"check", "show", "demo"} <= set(subparsers.choices)
    helps = {choice.dest: choice.help for choice in subparsers._choices_actions}
    for command, parser in subparsers.choices.items():
        assert helps.get(command), f"{command} has no summary"
        result = btuf(command, "--help")
        assert result.returncode == 0 and parser.description, command
        assert " ".join(parser.description.split()) in " ".join(result.stdout.split()), command


def test_no_arguments_explains_itself():
    result = btuf()
    assert result.returncode == 0 and "teaches a robot arm" in result.stdout
