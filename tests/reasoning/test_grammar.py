"""The teaching-language grammar itself (reasoning/grammar.lark, seed 000 Tables I and II):
its readings, the help phrases, and the copy shown in docs/dialog.md."""

from __future__ import annotations

from pathlib import Path

import pytest

from kb import examples
from reasoning import grammar
from reasoning.dialog import Session, help_text
from reasoning.utterance import interpret
from sim.worlds.lab import SCENARIO

ROOT = Path(__file__).resolve().parents[2]


def test_docs_show_the_grammar_whole():
    doc = (ROOT / "docs" / "dialog.md").read_text(encoding="utf-8")
    assert grammar.GRAMMAR_FILE.read_text(encoding="utf-8") in doc


def test_every_keyphrase_of_tables_i_and_ii_is_in_the_grammar():
    kinds = {"If you see Kevin": "if", "Otherwise": "otherwise", "before": "before",
             "While Kevin is here": "while", "After that": "after_that",
             "Meanwhile if you see Paul": "meanwhile", "Exit task": "exit",
             "The task has failed": "fail", "Describe patrol the lab": "describe",
             "What did you say?": "repeat", "Can you repeat that?": "repeat",
             "Where was I?": "where", "When I say T": "teach",
             "Let me show you what to do when I say T": "teach_observe",
             "Let's make a to-do list called L": "todolist", "Thank you": "thanks",
             "Is that understood?": "understood"}
    for text, kind in kinds.items():
        assert kind in [c.kind for r in grammar.readings(text) for c in r], text


def test_free_text_keeps_every_reading():
    # "then" inside what to say, or between two commands: both readings come back
    got = {tuple((c.kind, c.words) for c in r) for r in grammar.readings("say hi then go home")}
    assert (("action", "say hi"), ("action", "go home")) in got
    assert (("action", "say hi then go home"),) in got


def test_a_quotation_is_one_token():
    text, toks = grammar.tokenize("say 'Where is Kevin?' before looking for Paul")
    assert [t.norm for t in toks][:2] == ["say", "\x00quote"]
    assert text[toks[1].start:toks[1].end] == "'Where is Kevin?'"


def test_not_a_sentence_is_a_parse_failure():
    with pytest.raises(grammar.ParseFailure):
        grammar.readings(", ,")
    with pytest.raises(grammar.ParseFailure):
        grammar.readings("word " * (grammar.MAX_TOKENS + 1))


@pytest.fixture
def session(kb):
    kb.save(examples.sound_the_alert())
    return Session(kb, SCENARIO["locations"])


def test_every_help_phrase_is_understood(session):
    for _, phrases in grammar.HELP:
        for phrase in phrases:
            it = interpret(phrase, session, SCENARIO["locations"])
            assert not it.refusal and not it.ambiguous, phrase
            kinds = [u.kind for u in it.commands]
            # "looking for Paul" is no stored task here: it may be offered, nothing else may
            assert kinds.count("unrecognised") <= (1 if "looking for" in phrase or
                                                  "clean up" in phrase else 0), phrase


def test_help_lists_the_phrases_by_kind():
    text = help_text("training")
    for kind, phrases in grammar.HELP:
        assert kind.capitalize() in text
        assert all(p in text for p in phrases)


def _utterances() -> list[str]:
    """Every utterance the tests and the benchmark teach with: the phrase corpus, the paper's
    transcripts (figs. 6, 7, 11-13), the benchmark's varied wording and the help phrases."""
    import importlib

    from benchmarks.bench_dialog import VARIED
    from tests.reasoning.test_phrase_corpus import CORPUS
    transcripts = importlib.import_module("service.scenarios.05_dialog").TRANSCRIPTS
    texts = [t for t, _ in CORPUS] + [t for _, _, lines in transcripts for t, _ in lines]
    texts += VARIED + [p for _, ps in grammar.HELP for p in ps]
    return list(dict.fromkeys(texts))


def _reading_set(text: str, prune: bool, **kw) -> set[str] | str:
    try:
        return {repr(r) for r in grammar.readings(text, prune=prune, **kw)}
    except grammar.ParseFailure:
        return "not a sentence"


@pytest.mark.parametrize("text", [
    # every fourth in the fast loop, the rest with the slow tests: the whole grammar takes
    # ~0.1 s an utterance, and all of them were the fast loop's largest cost (11-22 s of CPU)
    pytest.param(t, marks=() if n % 4 == 0 else pytest.mark.slow)
    for n, t in enumerate(_utterances())])
def test_the_pruned_parser_reads_like_the_whole_grammar(text):
    """The fast path (:class:`reasoning.grammar.Pruner`: Earley over the rules the sentence can
    use) against the reference (Earley over the whole grammar): the same readings, strict and
    lenient, for every utterance the tests teach with."""
    for lenient in (False, True):
        grammar.parse_sentence.cache_clear()  # each side parses for itself
        fast = _reading_set(text, True, lenient=lenient)
        slow = _reading_set(text, False, lenient=lenient)
        assert fast == slow, (text, lenient)
    assert _reading_set(text, True, start="cond") == _reading_set(text, False, start="cond")


def test_the_fixed_phrase_fast_path_agrees_with_the_parser():
    table = grammar.fixed_phrases()
    assert table["thank you"] == "thanks" and table["otherwise"] == "otherwise"
    assert table["is that understood"] == "understood" and table["come here"] == "come_here"
    for phrase, kind in sorted(table.items())[::7]:  # every 7th: the parser is slow
        slow = grammar.parse_sentence(phrase, fast=False)
        assert (kind,) in [tuple(c.kind for c in r) for r in slow], phrase
