"""Every command explains itself (sqlite-utils' habit), `btuf skills` lists the manifest, and errors stay one line."""

from __future__ import annotations

import argparse
import json

from btuf_cli.main import build_parser

from .test_check import btuf
from .test_run import TREES


def subcommands() -> dict[str, argparse.ArgumentParser]:
    action = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def test_every_option_of_every_command_says_what_it_does():
    missing = [f"{name} {action.option_strings or action.dest}"
               for name, parser in subcommands().items() for action in parser._actions
               if not isinstance(action, argparse._HelpAction) and not action.help]
    assert missing == []


def test_every_command_has_a_description_in_process():
    for name, parser in subcommands().items():
        assert parser.description and parser.description.strip(), name
        assert name in parser.format_help()


def test_skills_json_is_the_manifest(registry):
    result = btuf("skills", "--json")
    assert result.returncode == 0, result.stderr
    listed = json.loads(result.stdout)["skills"]
    assert [s["id"] for s in listed] == [s.id for s in registry]
    reach = next(s for s in listed if s["id"] == "ReachObjectWithArm")
    assert reach == {"id": "ReachObjectWithArm", "kind": "action", "name": "reach object",
                     "spoken": ["reach object", "reach the object", "reach for the object"],
                     "description": registry.spec("ReachObjectWithArm").description,
                     "needs": ["not ArmBlockedByTable", "ObstacleRemoved"], "achieves": ["ObjectReachedWithArm"],
                     "lexicon": registry.spec("ReachObjectWithArm").to_json()["lexicon"]}
    assert "reach for" in reach["lexicon"]["verbs"] and reach["lexicon"]["acts_on"] == "object"  # how people say it


def test_skills_for_people():
    result = btuf("skills")
    assert result.returncode == 0 and result.stdout.startswith("Actions:")
    assert "ReachObjectWithArm — " in result.stdout and "said as: reach object, reach the object" in result.stdout
    assert "Conditions:" in result.stdout


def test_a_picture_it_cannot_draw_is_one_line_not_a_bug(tmp_path):
    result = btuf("show", TREES / "subtask1.yaml", "--picture", tmp_path / "x.jpg")
    assert result.returncode == 1, result.stderr
    assert result.stderr.startswith("btuf: ") and ".png" in result.stderr  # says what it can draw
    assert len(result.stderr.strip().splitlines()) == 1 and "went wrong inside" not in result.stderr
