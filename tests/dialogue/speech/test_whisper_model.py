"""The Whisper model's verification, remembered between starts, and its features and tokens read without faster-whisper."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

import dialogue.speech.whisper_model as whisper_model
from dialogue.speech.recogniser import RecognitionError
from dialogue.speech.whisper_engine import _unrepeated
from dialogue.speech.whisper_model import check_model, log_mel, verified_cache_path

WEIGHTS = b"stand-in weights " * 4096  # the check reads only the bytes, so a small file stands in for model.bin


@pytest.fixture
def model(tmp_path, monkeypatch):
    """A model folder whose model.bin is WEIGHTS, an empty cache folder, and a counter of files hashed."""
    import hashlib

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setattr(whisper_model, "_CHECKED", set())
    hashed = []
    real = whisper_model._sha256_of
    monkeypatch.setattr(whisper_model, "_sha256_of", lambda path: hashed.append(path) or real(path))
    folder = tmp_path / "model"
    folder.mkdir()
    (folder / "model.bin").write_bytes(WEIGHTS)
    return folder, hashlib.sha256(WEIGHTS).hexdigest(), hashed


def forget_this_process(monkeypatch):
    monkeypatch.setattr(whisper_model, "_CHECKED", set())  # as a new start would


def _hashed_again_and_refused(folder, sha256, hashed, monkeypatch):
    forget_this_process(monkeypatch)
    with pytest.raises(RecognitionError, match="damaged"):
        check_model(folder, sha256)
    assert len(hashed) == 2


def test_a_verified_model_is_not_hashed_again_at_the_next_start(model, monkeypatch):
    folder, sha256, hashed = model
    check_model(folder, sha256)
    assert len(hashed) == 1 and verified_cache_path().is_file()
    forget_this_process(monkeypatch)
    check_model(folder, sha256)
    assert len(hashed) == 1


def test_a_changed_model_is_hashed_again_and_refused(model, monkeypatch):
    folder, sha256, hashed = model
    check_model(folder, sha256)
    path = folder / "model.bin"
    before = path.stat()
    path.write_bytes(WEIGHTS[:-1] + b"!")  # same size, one byte different
    os.utime(path, ns=(before.st_atime_ns, before.st_mtime_ns + 1_000_000))
    _hashed_again_and_refused(folder, sha256, hashed, monkeypatch)


def test_a_replaced_file_with_the_same_size_and_time_is_hashed_again(model, monkeypatch):
    folder, sha256, hashed = model
    check_model(folder, sha256)
    path = folder / "model.bin"
    before = path.stat()
    replacement = folder / "new.bin"
    replacement.write_bytes(WEIGHTS[:-1] + b"!")
    os.utime(replacement, ns=(before.st_atime_ns, before.st_mtime_ns))
    os.replace(replacement, path)  # a new inode where the verified one was
    _hashed_again_and_refused(folder, sha256, hashed, monkeypatch)


def test_a_corrupted_copy_elsewhere_is_still_refused(model, tmp_path):
    folder, sha256, _hashed = model
    check_model(folder, sha256)
    copy = tmp_path / "copy"
    shutil.copytree(folder, copy)
    (copy / "model.bin").write_bytes(b"\0" * len(WEIGHTS))
    with pytest.raises(RecognitionError, match="damaged"):
        check_model(copy, sha256)


def test_a_refused_model_is_never_remembered(model, monkeypatch):
    folder, _sha256, hashed = model
    for _ in range(2):
        with pytest.raises(RecognitionError):
            check_model(folder, "0" * 64)
    assert len(hashed) == 2
    assert not verified_cache_path().exists()


def test_a_damaged_cache_file_only_means_hashing_again(model, monkeypatch):
    folder, sha256, hashed = model
    verified_cache_path().parent.mkdir(parents=True)
    verified_cache_path().write_text("{not json")
    check_model(folder, sha256)
    assert len(hashed) == 1
    assert json.loads(verified_cache_path().read_text())[0]["sha256"] == sha256


def test_an_unwritable_cache_still_verifies_once_per_process(model, monkeypatch, tmp_path):
    folder, sha256, hashed = model
    (tmp_path / "cache").write_text("a file where the folder should be")
    check_model(folder, sha256)
    check_model(folder, sha256)
    assert len(hashed) == 1


def test_a_link_where_the_cache_goes_is_not_followed(model, tmp_path):
    folder, sha256, hashed = model
    victim = tmp_path / "someone-elses.txt"
    victim.write_text("keep me", encoding="utf-8")
    verified_cache_path().parent.mkdir(parents=True)
    verified_cache_path().symlink_to(victim)
    check_model(folder, sha256)  # verified all the same; only not remembered
    assert victim.read_text(encoding="utf-8") == "keep me" and verified_cache_path().is_symlink()
    assert len(hashed) == 1


def test_a_relative_cache_home_is_ignored(monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/cache")
    assert verified_cache_path() == Path.home() / ".cache" / "btuf" / "verified-models.json"


def test_the_features_are_faster_whispers():
    extractor = pytest.importorskip("faster_whisper.feature_extractor")
    audio = np.random.default_rng(3).normal(0, 0.1, 16000 * 3).astype(np.float32)
    assert np.allclose(log_mel(audio, 80), extractor.FeatureExtractor(80)(audio), atol=1e-5)


def test_a_sentence_said_again_is_the_sentence_once():
    sentences = {("grab", "the", "object"), ("undo",), ("add", "lift", "object", "and", "lift", "object")}
    contains = sentences.__contains__
    assert _unrepeated(("grab", "the", "object") * 3, contains) == ("grab", "the", "object")
    assert _unrepeated(("undo", "undo"), contains) == ("undo",)
    # a repeat the grammar means ("add a and a") is kept: its half is not a sentence
    assert _unrepeated(("add", "lift", "object", "and", "lift", "object"), contains) == ("add", "lift", "object", "and", "lift", "object")
    assert _unrepeated(("grab", "the", "object", "grab"), contains) == ("grab", "the", "object", "grab")


def test_an_overruled_decode_is_less_sure_and_a_far_better_free_decode_is_talk():
    from dialogue.speech.thresholds import Thresholds
    from dialogue.speech.whisper_engine import whisper_confidence

    t = Thresholds(whisper_overruled=0.5, whisper_reject_gap=6.0)
    heard = whisper_confidence(-2.0, 4, 0.1, 0.0, t, corrected=False)
    assert whisper_confidence(-2.0, 4, 0.1, 0.0, t, corrected=True) == pytest.approx(heard * 0.5)
    assert whisper_confidence(-2.0, 4, 0.1, 6.5, t) == 0.0
    assert whisper_confidence(-2.0, 4, 0.9, 0.0, t) == 0.0  # no speech
