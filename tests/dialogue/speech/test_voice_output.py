"""Spoken replies degrade to text, and say why once."""

from __future__ import annotations

from dialogue.speech import voice_output as voice_module
from dialogue.speech.voice_output import VoiceOutput


def test_quiet_says_nothing_and_gives_no_note():
    quiet = VoiceOutput(quiet=True)
    quiet.say("hello")
    assert not quiet.speaking and quiet.note is None
    quiet.close()


def test_no_audio_device_means_text_only_with_a_note(monkeypatch):
    monkeypatch.setattr(voice_module, "audio_output_available", lambda: False)
    monkeypatch.setattr(voice_module.shutil, "which", lambda name: "/usr/bin/" + name)
    silent = VoiceOutput()
    silent.say("hello")  # does nothing, raises nothing
    assert not silent.speaking and silent.note == "Replies are text only: there is no audio output device."


def test_no_espeak_means_text_only_with_the_install_line(monkeypatch):
    monkeypatch.setattr(voice_module.shutil, "which", lambda name: None)
    assert "sudo apt-get install espeak-ng" in VoiceOutput().note


def test_a_broken_speech_engine_does_not_stop_the_dialogue(monkeypatch):
    import pyttsx3

    def broken():
        raise RuntimeError("no driver")

    monkeypatch.setattr(voice_module, "audio_output_available", lambda: True)
    monkeypatch.setattr(voice_module.shutil, "which", lambda name: "/usr/bin/" + name)
    monkeypatch.setattr(pyttsx3, "init", broken)
    assert VoiceOutput().note == "Replies are text only: speech output could not start (no driver)."
