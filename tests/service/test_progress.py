"""service/progress.py: plain lines off a terminal, a rich bar on one, the choice overridable."""

from __future__ import annotations

import io

from service.progress import interactive, progress


def test_plain_lines_each_tenth_and_at_the_end(monkeypatch):
    monkeypatch.delenv("TASKKB_PROGRESS", raising=False)
    err, out = io.StringIO(), io.StringIO()
    with progress("importing x.ttl", total=200, stream=err, echo=out) as bar:
        for _ in range(200):
            bar.advance()
        bar.print("a line of the work's own")
    lines = err.getvalue().splitlines()
    assert lines[0] == "importing x.ttl: 0/200 (0%)"
    assert lines[1:11] == [f"importing x.ttl: {20 * k}/200 ({10 * k}%)" for k in range(1, 11)]
    assert lines[-1].startswith("importing x.ttl: done, 200 in ") and lines[-1].endswith(" s")
    assert out.getvalue() == "a line of the work's own\n"


def test_a_step_with_a_note_is_always_a_line():
    err = io.StringIO()
    with progress("demo", total=40, stream=err, echo=io.StringIO()) as bar:
        bar.advance(note="dialog")
        bar.advance(note="lab")
        bar.advance()  # no new note, not a new tenth: no line
    assert err.getvalue().splitlines()[1:3] == ["demo: 1/40 (2%) dialog", "demo: 2/40 (5%) lab"]
    assert len(err.getvalue().splitlines()) == 4  # 0/40, two notes, done


def test_unknown_total_gives_a_start_and_an_end_line():
    err = io.StringIO()
    with progress("loading", stream=err) as bar:
        bar.update(5, note="first chunk")
        bar.update(9)
    lines = err.getvalue().splitlines()
    assert lines[0] == "loading: 5 first chunk"
    assert lines[-1].startswith("loading: done, 9 in ")


def test_rich_bar_on_a_terminal():
    err = io.StringIO()
    with progress("importing", total=4, stream=err, bar=True) as bar:
        for _ in range(4):
            bar.advance()
        bar.print("between the lines")
    shown = err.getvalue()
    assert "━" in shown and "4/4" in shown and "between the lines" in shown


def test_the_choice(monkeypatch):
    class Tty(io.StringIO):
        def isatty(self):
            return True
    monkeypatch.delenv("TASKKB_PROGRESS", raising=False)
    monkeypatch.delenv("CI", raising=False)
    monkeypatch.setenv("TERM", "xterm")
    assert interactive(Tty()) and not interactive(io.StringIO())
    monkeypatch.setenv("CI", "true")
    assert not interactive(Tty())  # CI logs get plain lines even on a pseudo-terminal
    monkeypatch.setenv("TASKKB_PROGRESS", "bar")
    assert interactive(io.StringIO())
    monkeypatch.setenv("TASKKB_PROGRESS", "plain")
    monkeypatch.delenv("CI")
    assert not interactive(Tty())
