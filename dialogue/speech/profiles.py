"""Speaker profiles: the enrolled people, where their adapted models live, and the sentences they read.

A profile is a model folder that `dialogue.speech.adaptation` wrote when a
person read the enrolment sentences (`btuf enrol NAME`); `PocketSphinxRecognizer(model=...)`
loads it instead of the bundled model. Profiles live beside the saved trees,
one folder per person, each with a speaker.json of what enrolment measured.
This module only finds and checks them: no engine imports it, and it imports
no engine.
"""

from __future__ import annotations

from pathlib import Path

from btuf.store import default_store_dir, slug

from .recogniser import RecognitionError

__all__ = ["ProfileError", "PROFILE_FILES", "enrolment_sentences", "profiles_dir", "profile_names", "profile_model",
           "profile_model_for"]

# What a whole profile holds: the adapted model's parameters and what PocketSphinx needs beside them.
PROFILE_FILES = ("mdef", "means", "variances", "mixture_weights", "transition_matrices", "feat.params", "noisedict")


class ProfileError(RecognitionError):
    """A speaker profile that cannot be found or used, said in words."""


def enrolment_sentences() -> list[str]:
    """The sentences a person reads aloud to enrol (grammars/enrolment.txt), none of them a command."""
    from importlib import resources  # the sentences ship in the `grammars` package, in a checkout or a wheel

    lines = resources.files("grammars").joinpath("enrolment.txt").read_text(encoding="utf-8").splitlines()
    return [line.strip() for line in lines if line.strip() and not line.startswith("#")]


def profiles_dir() -> Path:
    """Where speaker profiles live: beside the saved trees, $XDG_DATA_HOME/btuf/speakers (~/.local/share/btuf/speakers)."""
    return default_store_dir().parent / "speakers"


def profile_names(folder: Path | None = None) -> list[str]:
    """The names of the people enrolled in `folder` (the profiles folder when None), sorted."""
    folder = folder or profiles_dir()
    if not folder.is_dir():
        return []
    return sorted(p.name for p in folder.iterdir() if not p.name.startswith(".") and (p / "speaker.json").is_file())


def profile_model(name: str, folder: Path | None = None) -> Path:
    """The model folder of the speaker called `name`, checked to be a whole profile."""
    folder = folder or profiles_dir()
    path = folder / slug(name)
    if not slug(name) or not (path / "speaker.json").is_file():
        known = profile_names(folder)
        hint = f" The speakers enrolled are: {', '.join(known)}." if known else " Nobody has enrolled yet."
        raise ProfileError(f"There is no speaker called '{name}': enrol them with 'btuf enrol {name}'.{hint}")
    lacking = [f for f in PROFILE_FILES if not (path / f).is_file()]
    if lacking:
        raise ProfileError(f"The speaker profile in {path} is incomplete (it lacks {', '.join(lacking)}); "
                           f"enrol '{name}' again.")
    return path


def profile_model_for(asr: str, speaker: str | None) -> Path | None:
    """The adapted model folder of the enrolled `speaker` (`btuf enrol`), checked to be usable by `asr`; None for none.

    Callers that build their recogniser late (a microphone that opens later, a transcript's first
    audio line) call this first, so a wrong name is said at once.
    """
    if speaker is None:
        return None
    if asr not in ("pocketsphinx", "auto"):  # "auto" with a speaker means PocketSphinx
        raise ProfileError(f"Speaker profiles adapt PocketSphinx's model; {asr.capitalize()} cannot use them.")
    return profile_model(speaker)
