"""`btuf parse`, `replay`, `chat` and `demo` as a user runs them."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest

from btuf import files

from ..espeak import needs_espeak, speak
from .test_check import BTUF, btuf

ROOT = Path(__file__).resolve().parents[2]
TRANSCRIPTS = ROOT / "tests" / "transcripts"


def test_parse_json_is_the_design_shape():
    result = btuf("parse", "add reach object, then check if obstacle removed otherwise remove obstacle before reach object", "--json")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["understood"] is True
    assert data["intents"] == [
        {"intent": "add_action", "skill": "ReachObjectWithArm", "at": None},
        {"intent": "add_chain", "condition": "ObstacleRemoved", "actions": ["RemoveObstacleWithGripper"],
         "at": {"before": "ReachObjectWithArm"}, "replace": None},
    ]


def test_parse_not_understood_exits_3_with_suggestions():
    result = btuf("parse", "what is the weather like", "--json")
    assert result.returncode == 3
    data = json.loads(result.stdout)
    assert data["understood"] is False and data["intents"] == [] and data["suggestions"]


def test_parse_with_a_tree_resolves_names_against_it():
    tree = ROOT / "trees" / "pick_inspect_place.yaml"
    result = btuf("parse", "put lift object before reach object", "--tree", tree, "--json")
    assert json.loads(result.stdout)["intents"] == [
        {"intent": "move", "target": {"name": "LiftObjectFromTableWithArm"}, "at": {"before": "ReachObjectWithArm"}}]


def test_replay_json_report(tmp_path):
    result = btuf("replay", TRANSCRIPTS / "phase2.txt", "--scenario", "obstacle", "--tree", ROOT / "trees" / "pick_inspect_place.yaml",
                  "--store", tmp_path / "store", "--session", tmp_path / "session", "--out", tmp_path / "final.yaml",
                  "--check", "--json")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert (report["ac"], report["turns"], report["tbtn"], report["runs"], report["outcome"]) == (1, 4, 16, 2, "success")
    assert [r["outcome"] for r in report["run_reports"]] == ["failure", "success"]
    assert report["run_reports"][0]["failed_skill"] == "ReachObjectWithArm"
    assert report["check"]["passed"] and report["check"]["checked"] == 6
    assert [turn["said"] for turn in report["dialogue"]][:2] == ["run it", "check if obstacle removed, otherwise remove obstacle"]
    assert files.load(report["tree"]).tbtn == 16


def test_replay_check_reports_a_wrong_expectation(tmp_path):
    transcript = tmp_path / "wrong.txt"
    transcript.write_text("add reach object\n< Added 'grasp object'\n")
    result = btuf("replay", transcript, "--store", tmp_path / "store", "--session", tmp_path / "s", "--check")
    assert result.returncode == 2
    assert "line 2: expected \"Added 'grasp object'\"" in result.stdout


def test_replay_of_a_missing_audio_file_is_a_message(tmp_path):
    transcript = tmp_path / "voice.txt"
    transcript.write_text("@hello.wav\n")
    result = btuf("replay", transcript, "--store", tmp_path / "store", "--session", tmp_path / "s")
    # one failed turn, and the replay goes on (issue 15): said in the dialogue, never a traceback
    assert result.returncode == 0 and "Traceback" not in result.stderr
    assert f"There is no audio file {tmp_path / 'hello.wav'}." in result.stdout


def test_demo_tells_the_thesis_story(tmp_path):
    result = btuf("demo", "--out", tmp_path)
    assert result.returncode == 0, result.stderr
    out = result.stdout
    assert "How should I handle this?" in out and out.count("Done: the task succeeded") == 2
    assert "phase 1   |    2     4    13" in out and "phase 2   |    1     5    16" in out
    assert (tmp_path / "store" / "pick-inspect-place-with-obstacle.yaml").exists()
    assert list((tmp_path / "phase2" / "pictures").glob("*.dot"))


def chat(tmp_path, *args):
    env = dict(os.environ, XDG_DATA_HOME=str(tmp_path / "data"), HOME=str(tmp_path))
    return subprocess.Popen([*BTUF, "chat", "--quiet", "--store", str(tmp_path / "store"), *args], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)


def test_chat_typed_session(tmp_path):
    process = chat(tmp_path)
    out, err = process.communicate("add free arm and reach object\nremove step 5\nwhat can you do\nquit\n", timeout=120)
    assert process.returncode == 0, err
    assert "Added 'reach object' as step 2." in out and "There is no step 5" in out and "I can do these actions" in out
    assert "Traceback" not in out + err


def test_chat_killed_and_reopened_restores_every_acknowledged_edit(tmp_path):
    process = chat(tmp_path, "--session", "crashy")
    for line in ("add free arm, reach object and grasp object", "insert lift object at position 4"):
        process.stdin.write(line + "\n")
        process.stdin.flush()
    deadline = time.time() + 60
    seen = ""
    while "Added 'lift object' as step 4." not in seen and time.time() < deadline:
        seen += process.stdout.readline()  # the reply is printed after the edit is journaled
    process.send_signal(signal.SIGKILL)
    process.wait(timeout=30)
    assert "Added 'lift object' as step 4." in seen
    reopened = chat(tmp_path, "--session", "crashy")
    out, err = reopened.communicate("show the tree\nquit\n", timeout=120)
    assert "Welcome back: I restored your last session (2 changes)." in out
    assert "4. [lift object]" in out and "This is 'new task': 4 steps" in out


def test_no_arguments_lists_the_dialogue_commands():
    result = btuf("--help")
    for command in ("chat", "replay", "parse", "run", "demo", "check", "show"):
        assert command in result.stdout


@needs_espeak
def test_transcribe_prints_one_json_line_per_file(tmp_path):
    wav = tmp_path / "undo.wav"
    speak("undo", wav)
    bad = tmp_path / "bad.wav"
    bad.write_text("not audio")
    result = btuf("transcribe", wav, bad, "--json")
    assert result.returncode == 1 and "Traceback" not in result.stderr
    first, second = (json.loads(line) for line in result.stdout.splitlines())
    assert first["file"] == str(wav) and {"text", "confidence", "fit", "intents"} <= first.keys()
    assert second == {"file": str(bad), "error": f"{bad} is not a WAV file."}


@pytest.mark.parametrize("options", [[], ["--push-to-talk"]], ids=["endpointing", "push-to-talk"])
def test_voice_without_a_microphone_says_so_and_takes_typing(tmp_path, options):
    env = dict(os.environ, XDG_DATA_HOME=str(tmp_path / "data"), HOME=str(tmp_path))
    result = subprocess.run([*BTUF, "voice", "--quiet", *options, "--store", str(tmp_path / "store")],
                            input="\nadd free arm\n\nquit\n",
                            capture_output=True, text=True, timeout=120, env=env)
    assert result.returncode == 0, result.stderr
    out = result.stdout
    assert ("I will take typed phrases." in out) or ("Listening on" in out)
    assert "Added 'free arm' as step 1." in out and "Traceback" not in out + result.stderr


def test_transcribe_committed_recordings():
    """Two short commands recorded with espeak-ng and committed, so this runs without espeak-ng."""
    audio = ROOT / "tests" / "dialogue" / "speech" / "audio"
    # In this order: PocketSphinx adapts its cepstral mean from one utterance to the next (which is
    # worth 30 points of accuracy), so the first utterance of a session is heard less well.
    result = btuf("transcribe", audio / "remove_step_three.wav", audio / "run_it.wav", "--json")
    assert result.returncode == 0, result.stderr
    remove, run_it = (json.loads(line) for line in result.stdout.splitlines())
    assert run_it["intents"] == [{"intent": "execute"}]
    assert remove["intents"] == [{"intent": "remove", "target": {"step": 3}}]
    assert remove["decision"] == "confirm"  # destructive, and not heard with high confidence: it is asked about
