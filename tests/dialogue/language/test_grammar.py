"""The grammar source: reading it, parsing with it, and what it exports."""

from __future__ import annotations

import re

import pytest

from btuf import SkillKind, SkillSpec
from dialogue.errors import LanguageError
from dialogue.language import exports
from dialogue.language.grammar import Grammar, GrammarError, Match, ParseFailure, Slot, normalise, source_path
from dialogue.language.understanding import Understanding
from dialogue.language.vocabulary import slots_for
from skills import load_registry


@pytest.fixture(scope="module")
def grammar(registry):
    return Grammar.from_file(slots_for(registry, ["pick and place"]))


def test_normalise_drops_punctuation_but_keeps_step_numbers():
    assert normalise("Make REACH object robust: check if it's reached, otherwise...") == [
        "make", "reach", "object", "robust", "check", "if", "it", "is", "reached", "otherwise"]
    assert normalise("remove step 2.1.") == ["remove", "step", "2.1"]


@pytest.mark.parametrize("source, problem", [
    ("public <a> = hello <b>;", "neither defined nor slots: b"),
    ("<a> = hello;", "no public rule"),
    ("public <a> = (hello;", "missing ')'"),
    ("public <a> = hello | ;", "empty alternative"),
    ("public a = hello;", "cannot read the rule"),
])
def test_malformed_sources_are_named(source, problem):
    with pytest.raises(GrammarError, match=re.escape(problem)):
        Grammar(source, {})


def test_first_parse_in_grammar_order_wins():
    grammar = Grammar("public <s> = <long> | <short>; <long> = a [b] c; <short> = a <rest>; <rest> = b c;", {})
    assert grammar.parse("a b c".split()).children[0].rule == "long"
    assert grammar.parse("a c".split()).children[0].rule == "long"
    assert grammar.parse("a b".split()) is None


def test_slots_carry_their_values():
    grammar = Grammar("public <s> = add <thing>+;", {"thing": Slot([("red cube", "R"), ("red", "r"), ("cube", "C")])})
    match = grammar.parse("add red cube".split())
    assert [m.value for m in match.find_all("thing")] == ["R"]  # longest phrase first


def test_jsgf_export_is_complete_and_well_formed(grammar):
    jsgf = grammar.to_jsgf()
    assert jsgf.startswith("#JSGF V1.0;") and "public <utterance> =" in jsgf
    defined = set(re.findall(r"^(?:public )?<([a-z_]+)> =", jsgf, re.M))
    used = set(re.findall(r"<([a-z_]+)>", jsgf))
    assert used <= defined  # every rule used is written out, slots included
    assert "reach the object" in jsgf and "obstacle removed" in jsgf and "pick and place" in jsgf
    for line in jsgf.splitlines()[4:]:
        assert line.endswith(";") and line.count("(") == line.count(")") and line.count("[") == line.count("]")


def test_phrase_list_covers_every_skill_and_parses_back(grammar):
    sentences = grammar.sentences()
    assert 500 < len(sentences) < 20000
    text = "\n".join(sentences)
    for spec in load_registry(plugins=False):
        assert spec.name in text, spec.id
    assert all(grammar.parse(s.split()) is not None for s in sentences)
    assert grammar.sentences() == sentences  # the same list every time


def test_vocabulary_words_are_plain_lowercase(grammar):
    assert all(re.fullmatch(r"[a-z]+", w) for w in grammar.words())
    assert {"reach", "obstacle", "otherwise", "undo", "three", "third"} <= grammar.words()


def test_a_newly_registered_skill_can_be_said_at_once():
    registry = load_registry(plugins=False)
    registry.register(SkillSpec("WaveHello", SkillKind.ACTION, "wave hello", ("wave hello", "wave to me")))
    understood = Understanding(registry).parse("add wave to me after free arm")
    assert understood.intents == [{"intent": "add_action", "skill": "WaveHello", "at": {"after": "FreeArmFromUnderneathTable"}}]
    assert "wave to me" in Grammar.from_file(slots_for(registry)).to_jsgf()


def test_the_source_is_the_file_in_grammars():
    assert source_path().parent.name == "grammars" and source_path().read_text().startswith("#JSGF V1.0;")


def test_a_failed_parse_says_where_it_stopped_and_what_could_come_there(grammar):
    failure = grammar.match("add reach object banana".split())
    assert isinstance(failure, ParseFailure)
    assert (failure.position, failure.word) == (3, "banana")
    assert {"and", "then", "before", "at"} <= set(failure.expected)
    assert failure.describe().startswith("'banana' (word 4) did not fit; expected ")
    ended = grammar.match("add reach object before".split())
    assert (ended.position, ended.word) == (4, None) and "<action>" in ended.expected
    assert ended.describe().startswith("the phrase ended; expected ")
    assert isinstance(grammar.match("add reach object".split()), Match)


def test_a_failure_in_a_toy_grammar():
    grammar = Grammar("public <s> = a (b | c) d;", {})
    assert grammar.match("a x d".split()) == ParseFailure(1, "x", ("b", "c"))
    assert grammar.match("a b d e".split()) == ParseFailure(3, "e", ())  # nothing could come after
    assert grammar.match([]) == ParseFailure(0, None, ("a",))


def test_the_understanding_keeps_the_failure_of_the_words_as_given(registry):
    understood = Understanding(registry).parse("add reach object banana")
    assert not understood.understood and understood.failure.word == "banana"
    assert "failure" not in understood.to_json()  # `btuf parse --json` is as DESIGN.md §6 says


def test_every_pass_over_the_grammar_refuses_what_is_not_a_node():
    with pytest.raises(GrammarError, match="not a grammar node"):
        exports.words({"s": ("not", "a", "node")}, {})


def test_grammar_errors_are_language_errors():
    assert issubclass(GrammarError, LanguageError)
