"""Names: limits checked when a name is taken in; session names are names, not paths; safe printing."""

from __future__ import annotations

import pytest

from btuf import AddAlternative, EditError, History, Journal, apply, new_tree
from btuf.errors import InvalidName
from btuf.model import MAX_NAME_LENGTH, check_tree_name
from btuf.names import printable, session_folder, session_name


def test_a_tree_name_over_the_limit_is_refused_when_given():
    # Issue 15: `new tree called aaaa…` (over 200 characters) made the session impossible to reopen.
    with pytest.raises(InvalidName, match=f"is 201 characters long; a tree name is at most {MAX_NAME_LENGTH}"):
        new_tree("a" * 201)
    with pytest.raises(InvalidName, match="at most"):
        new_tree().renamed("b" * (MAX_NAME_LENGTH + 1))
    with pytest.raises(InvalidName, match="needs a name"):
        new_tree("   ")
    with pytest.raises(InvalidName, match="not text"):
        check_tree_name("caf\udce9")  # an undecodable input byte, as surrogateescape gives it


def test_a_name_at_the_limit_journals_and_reopens(tmp_path):
    name = "n" * MAX_NAME_LENGTH
    path = tmp_path / "journal.jsonl"
    with Journal.open(path) as journal:
        History.recover(journal, new_tree()).commit(new_tree(name), "new tree")
    with Journal.open(path) as journal:
        assert History.recover(journal, new_tree()).current.name == name


def test_an_alternative_name_over_the_limit_is_an_edit_error(registry):
    with pytest.raises(EditError, match="at most"):
        apply(new_tree(), AddAlternative("x" * 300, new_tree("saved")), registry)


@pytest.mark.parametrize("text, why", [
    ("../../x", "is a path"),
    ("/etc", "is a path"),
    ("a/b", "is a path"),
    ("a\\b", "is a path"),
    ("..", "is a path"),
    (".", "is a path"),
    ("", "needs a name"),
    ("  ", "needs a name"),
    ("s" * 300, "300 characters long; a session name is at most 100"),
    ("bell\x07", "control characters"),
])
def test_session_names_are_names_not_paths(text, why):
    # Issue 15: `chat --session ../../x` and absolute paths escaped the sessions folder; '' used the folder itself.
    with pytest.raises(InvalidName, match=why):
        session_name(text)


def test_a_session_folder_is_one_level_inside(tmp_path):
    assert session_folder(tmp_path, "monday") == tmp_path / "monday"
    with pytest.raises(InvalidName):
        session_folder(tmp_path, "../monday")


def test_printable_strips_escapes_and_control_characters():
    # Issue 15: ANSI escape sequences in names reached the terminal raw.
    assert printable("\x1b[2J\x1b[31mpick\x1b[0m place") == "pick place"
    assert printable("title\x1b]0;owned\x07 ok") == "title ok"
    assert printable("a\x00b\x07c\x9b2Jd") == "abcd"
    assert printable("line\nbreak\ttab") == "line break tab"
    assert printable("evil\u202etxt.exe") == "eviltxt.exe"
    assert printable("lone \ud800") == "lone \ufffd"
    assert printable("pick & place ✓") == "pick & place ✓"
