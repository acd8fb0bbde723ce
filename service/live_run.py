"""Runs watched as they happen: ``POST /run`` with ``Accept: text/event-stream``.

A :class:`LiveRun` runs :func:`sim.runner.run` in a thread of its own and hands what happens to
the HTTP stream through a queue, as Server-Sent Events (the WHATWG HTML standard, section
"Server-sent events"):

* ``event: run`` first: ``{"run": ID, "activity", "max_time", "world": {locations, obstacles,
  people, targets}}`` -- the id to stop it by and the map to draw the path on;
* unnamed messages (``data:`` only, an ``EventSource``'s ``message``): each transcript EVENT
  the moment it happens, ``{"t", "event", ...}`` as in the answer's ``transcript``;
* ``event: progress``: ``{"t", "x", "y", "max_time"}``, the robot's place every half sim second;
* ``event: result`` last: the answer a plain ``POST /run`` gives (``picture`` included when
  asked for).

A run ends by itself, when ``max_time`` is reached, when the client goes away (the stream is
closed: the next write fails and the run is told to stop), or on ``DELETE /run/{ID}``. A stopped
run's result has status ``fail`` and reason ``stopped``. Bad requests (unknown activity, bad
world) fail before the stream opens, with the usual 4xx; beyond :data:`MAX_LIVE` runs streaming
at once, a new one is a 503 (each is a thread with a simulator of its own).
"""

from __future__ import annotations

import asyncio
import json
import queue
import threading
import uuid
from typing import Any, AsyncIterator, Callable

from ontology.errors import BusyError, NotFoundError

#: live runs by id, so ``DELETE /run/{id}`` can reach them
_RUNS: dict[str, "LiveRun"] = {}
_LOCK = threading.Lock()
POLL = 0.02  # seconds between looks at the queue: a stream is a few dozen events a second
MAX_LIVE = 8  # streaming runs at once (each is a thread with its own simulator); more: 503


def sse(data: Any, event: str | None = None) -> str:
    """One Server-Sent Event: an optional ``event:`` line, the JSON ``data:``, a blank line."""
    head = f"event: {event}\n" if event else ""
    return f"{head}data: {json.dumps(data, separators=(',', ':'))}\n\n"


class LiveRun:
    """One run going on in its own thread; :meth:`stream` yields its Server-Sent Events."""

    def __init__(self, execute: Callable[..., Any], finish: Callable[[Any], dict],
                 head: dict) -> None:
        self.id = uuid.uuid4().hex
        self.stopping = threading.Event()
        self.queue: queue.Queue = queue.Queue()
        self._execute, self._finish, self._head = execute, finish, head
        self.started = threading.Event()
        self.error: BaseException | None = None
        self.thread = threading.Thread(target=self._work, name=f"run-{self.id[:8]}",
                                       daemon=True)

    # ------------------------------------------------------------------ the run's thread
    def _work(self) -> None:
        try:
            result = self._execute(on_event=lambda ev: self.queue.put((None, ev)),
                                   on_pose=self._pose, stop=self.stopping.is_set)
            self.queue.put(("result", self._finish(result)))
        except BaseException as exc:  # noqa: BLE001 -- handed to the request that waits
            if not self.started.is_set():
                self.error = exc
            else:
                self.queue.put(("error", {"detail": f"the run failed: {exc}"}))
        finally:
            self.started.set()
            self.queue.put(("end", None))
            with _LOCK:
                _RUNS.pop(self.id, None)

    def _pose(self, t: float, x: float, y: float) -> None:
        if not self.started.is_set():
            self.started.set()  # resolved and loaded: the stream may open
        self.queue.put(("progress", {"t": t, "x": round(x, 3), "y": round(y, 3),
                                     "max_time": self._head.get("max_time")}))

    def start(self) -> "LiveRun":
        """Start the run; wait until it runs (or raise what stopped it from starting)."""
        with _LOCK:
            if len(_RUNS) >= MAX_LIVE:
                raise BusyError(f"{len(_RUNS)} runs are streaming already (at most {MAX_LIVE} "
                                "at once); try again when one has ended")
            _RUNS[self.id] = self
        self.thread.start()
        self.started.wait()
        if self.error is not None:
            raise self.error
        return self

    def stop(self) -> None:
        """Ask the run to end at its next tick."""
        self.stopping.set()

    async def stream(self) -> AsyncIterator[str]:
        """The run's events as SSE text; stopping the run when the client goes away."""
        try:
            yield sse({"run": self.id, **self._head}, "run")
            while True:
                try:
                    kind, data = self.queue.get_nowait()
                except queue.Empty:
                    await asyncio.sleep(POLL)
                    continue
                if kind == "end":
                    return
                yield sse(data, kind)
        finally:  # the client closed the stream, or the run ended: either way, it stops
            self.stop()


def stop_run(run_id: str) -> None:
    """Stop the live run ``run_id``; :class:`NotFoundError` when there is none (any more)."""
    with _LOCK:
        live = _RUNS.get(run_id)
    if live is None:
        raise NotFoundError(f"run: {run_id!r} is not running (it ended, or never was)")
    live.stop()


def running() -> list[str]:
    """The ids of the runs going on now."""
    with _LOCK:
        return list(_RUNS)
