"""Progress of long work, for people and for logs: a rich bar on a terminal, plain lines
elsewhere (CI, a pipe, a file).

    from service.progress import progress
    with progress("importing kb.ttl", total=None) as bar:
        store.import_file(path, progress=lambda done, total: bar.update(done, total))

``taskkb demo``, ``taskkb import`` and ``benchmarks/run_all.py`` use it, and so can any
command that works for long (``taskkb migrate``). On a terminal (the stream is a tty, ``$CI``
is unset and ``$TERM`` is not ``dumb``) the bar is drawn with rich, and :meth:`Bar.print`
prints text above it; anywhere else each tenth of the way (and each step with a note) is one
line, ``importing kb.ttl: 30/100 (30%)``, and the end is ``importing kb.ttl: done, 100 in
2.1 s``. ``$TASKKB_PROGRESS`` set to ``plain`` or ``bar`` overrides the choice. Progress goes to
stderr unless told otherwise, so a command's own output (stdout) stays clean.
"""

from __future__ import annotations

import os
import sys
import time
from contextlib import contextmanager
from typing import IO, Iterator


def interactive(stream: IO) -> bool:
    """Whether ``stream`` is a person's terminal (not CI, not a pipe or a file)."""
    forced = os.environ.get("TASKKB_PROGRESS", "").strip().lower()
    if forced in ("plain", "bar"):
        return forced == "bar"
    try:
        tty = stream.isatty()
    except (AttributeError, ValueError):
        tty = False
    return tty and not os.environ.get("CI") and os.environ.get("TERM", "") != "dumb"


class Bar:
    """One piece of work's progress: :meth:`advance` or :meth:`update` it, :meth:`print` text."""

    def __init__(self, description: str, total: int | None, stream: IO, rich_progress=None,
                 echo: IO | None = None) -> None:
        self.description, self.total, self.done = description, total, 0
        self.note = ""
        self._stream, self._echo = stream, echo or sys.stdout
        self._rich = rich_progress
        self._task = rich_progress.add_task(description, total=total, note="") \
            if rich_progress is not None else None
        self._t0 = time.perf_counter()
        self._shown_tenth = -1
        self._last_line = 0.0

    # ------------------------------------------------------------------ telling
    def update(self, done: int, total: int | None = None, note: str | None = None) -> None:
        """``done`` of ``total`` (None: unknown) finished; ``note`` says what is under way."""
        self.done = done
        if total is not None:
            self.total = total
        noted = note is not None and note != self.note
        if note is not None:
            self.note = note
        if self._rich is not None:
            self._rich.update(self._task, completed=done, total=self.total, note=self.note)
            return
        self._plain(force=noted)

    def advance(self, n: int = 1, note: str | None = None) -> None:
        """``n`` more units done (a step of a known number, an item of a list)."""
        self.update(self.done + n, note=note)

    def print(self, text: str = "") -> None:
        """A line of the work's own output, kept clear of the bar."""
        if self._rich is not None:
            self._rich.console.print(text, markup=False, highlight=False, soft_wrap=True)
        else:
            print(text, file=self._echo, flush=True)

    # ------------------------------------------------------------------ plain lines
    def _line(self, text: str) -> None:
        print(f"{self.description}: {text}", file=self._stream, flush=True)
        self._last_line = time.perf_counter()

    def _plain(self, force: bool = False) -> None:
        if self.total:
            tenth = int(10 * self.done / self.total)
            if force or tenth > self._shown_tenth:
                self._shown_tenth = tenth
                pct = 100 * self.done / self.total
                self._line(f"{self.done}/{self.total} ({pct:.0f}%)"
                           + (f" {self.note}" if self.note else ""))
        elif force or time.perf_counter() - self._last_line >= 10.0:
            self._line(f"{self.done}" + (f" {self.note}" if self.note else ""))

    def _finish(self) -> None:
        if self._rich is None:
            of = f"/{self.total}" if self.total and self.done != self.total else ""
            self._line(f"done, {self.done}{of} in {time.perf_counter() - self._t0:.1f} s")


@contextmanager
def progress(description: str, total: int | None = None, stream: IO | None = None,
             echo: IO | None = None, bar: bool | None = None,
             transient: bool = False) -> Iterator[Bar]:
    """Show the progress of the work inside the block; yields a :class:`Bar`.

    ``stream`` gets the progress (default stderr), ``echo`` what :meth:`Bar.print` prints in
    plain mode (default stdout); ``bar`` forces the rich bar (True) or plain lines (False)."""
    stream = stream if stream is not None else sys.stderr
    use_bar = interactive(stream) if bar is None else bar
    if not use_bar:
        b = Bar(description, total, stream, echo=echo)
        if total:
            b._plain(force=True)  # "0/N": the work has begun
        yield b
        b._finish()
        return
    from rich.console import Console
    from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                               TimeElapsedColumn)
    console = Console(file=stream, force_terminal=True if bar else None)
    columns = [TextColumn("{task.description}"), BarColumn(),
               MofNCompleteColumn() if total else TextColumn("{task.completed}"),
               TimeElapsedColumn(), TextColumn("{task.fields[note]}")]
    with Progress(*columns, console=console, transient=transient,
                  redirect_stdout=False, redirect_stderr=False) as rich_progress:
        yield Bar(description, total, stream, rich_progress)
