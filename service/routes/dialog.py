"""The teaching dialog over HTTP: ``POST /dialog`` and ``POST /dialog/{ID}`` (seed 000 V-VII).

``POST /dialog`` ``{}`` -> ``{"session": ID}`` opens a session (optionally ``{"world":
BUILT_IN_NAME or SCENARIO}`` picks the semantic map that grounds "come here" and "go to";
default the built-in ``lab``). ``POST /dialog/{ID}`` ``{"text": UTTERANCE, "teacher_at": LABEL
or [x, y] (optional)}`` -> ``{"replies", "mode", "training"}`` plus ``saved`` (labels stored by
this utterance), ``forgotten`` and, in execution mode, ``run`` (the activity asked for, as
``POST /run`` takes it). With ``"execute": true`` (and optionally ``"max_time"``) in the body,
an activity asked for in execution mode is also run at once in the session's world
(:func:`sim.runner.run`, simulated time) and its ``{"status", "sim_time", "transcript"}``
comes back as ``result`` -- "By saying 'Patrol the lab', the task is invoked" (section VII-A).
``DELETE /dialog/{ID}`` ends a session early.

The dialog itself is :class:`reasoning.dialog.Session`; this module keeps sessions in memory
(at most :data:`MAX_SESSIONS`, the least recently used one dropped first; a session idle for
:data:`SESSION_TTL` seconds expires) and applies each turn's saves and deletes to the KB.
What a session taught is stored as it is taught, so dropping a session loses no task.
"""

from __future__ import annotations

import secrets
import threading
import time
from collections import OrderedDict
from typing import Annotated, Any, Callable, Optional

from fastapi import APIRouter, Body, Request, Response

from ontology.errors import NotFoundError
from reasoning.dialog import Session, apply_turn, runnable
from service.openapi import errors
from service.schemas import DialogOpen, Utterance, plain
from service.deps import KB, Writer

router = APIRouter(tags=["dialog"])

MAX_SESSIONS = 256
SESSION_TTL = 3600.0


def world_locations(world: Any = "lab") -> dict | None:
    """The semantic map {label: [x, y]} of a built-in world name or SCENARIO object."""
    from sim.scenario import scenario_from
    return {k: list(v) for k, v in scenario_from(world).locations.items()} or None


class SessionStore:
    """Dialog sessions by id, with a cap and an idle expiry (``clock`` for tests)."""

    def __init__(self, cap: int = MAX_SESSIONS, ttl: float = SESSION_TTL,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.cap, self.ttl, self.clock = cap, ttl, clock
        self._sessions: OrderedDict[str, tuple[Session, float]] = OrderedDict()
        self.worlds: dict[str, Any] = {}
        self.lock = threading.Lock()

    def __len__(self) -> int:
        return len(self._sessions)

    def _expire(self) -> None:
        now = self.clock()
        for sid in [s for s, (_, seen) in self._sessions.items() if now - seen > self.ttl]:
            del self._sessions[sid]
            self.worlds.pop(sid, None)

    def open(self, session: Session, world: Any = "lab") -> str:
        with self.lock:
            self._expire()
            while len(self._sessions) >= self.cap:
                old, _ = self._sessions.popitem(last=False)
                self.worlds.pop(old, None)
            sid = secrets.token_urlsafe(12)
            self._sessions[sid] = (session, self.clock())
            self.worlds[sid] = world
            return sid

    def get(self, sid: str) -> Session:
        with self.lock:
            self._expire()
            if sid not in self._sessions:
                raise NotFoundError(f"no dialog session {sid!r} (it may have expired); start "
                                    "one with POST /dialog")
            session, _ = self._sessions.pop(sid)
            self._sessions[sid] = (session, self.clock())
            return session

    def close(self, sid: str) -> None:
        with self.lock:
            if self._sessions.pop(sid, None) is None:
                raise NotFoundError(f"no dialog session {sid!r}")
            self.worlds.pop(sid, None)


def sessions(request: Request) -> SessionStore:
    store = getattr(request.app.state, "dialogs", None)
    if store is None:
        store = request.app.state.dialogs = SessionStore()
    return store


@router.post("/dialog", dependencies=[Writer], summary="Start a teaching dialog",
             responses=errors(401, 422))
def open_dialog(request: Request, kb: KB,
                body: Annotated[Optional[DialogOpen],
                                Body(examples=[{}, {"world": "lab"}])] = None) -> dict:
    world = plain(body).get("world", "lab") if body is not None else "lab"
    locations = world_locations(world)
    sid = sessions(request).open(Session(kb, locations), world)
    return {"session": sid}


@router.post("/dialog/{session_id}", dependencies=[Writer], responses=errors(401, 404, 422),
             summary="Say one utterance to the robot",
             description="Answers the robot's replies, whether it is training (and what) or "
                         "in execution mode. What is taught is stored as it is taught.")
def hear(session_id: str, request: Request, kb: KB,
         body: Annotated[Utterance, Body(examples=[{"text": "When I say sound the alert"},
                                                   {"text": "Come here",
                                                    "teacher_at": "door"}])]) -> dict:
    session = sessions(request).get(session_id)
    text, max_time = body.text, body.max_time
    execute = bool(body.execute)
    store = sessions(request)
    with store.lock:
        turn = session.hear(text, body.teacher_at)
        apply_turn(kb, turn)
        world = store.worlds.get(session_id, "lab")
    answer = {"replies": turn.replies, "mode": turn.mode, "training": turn.training,
              "saved": [s.label for s in turn.saves], "forgotten": list(turn.deletes),
              "run": turn.run}
    if execute and turn.run is not None:
        from sim.runner import run
        activity, params = runnable(turn.run)  # "say hi 3 times": a task of 3 items
        result = run(kb, activity, world, max_time, params=params)
        answer["result"] = {"status": result.status, "sim_time": round(result.sim_time, 2),
                            "transcript": result.transcript}
    return answer


@router.delete("/dialog/{session_id}", status_code=204, dependencies=[Writer],
               responses=errors(401, 404, 422),
               summary="End a teaching dialog")
def close_dialog(session_id: str, request: Request) -> Response:
    sessions(request).close(session_id)
    return Response(status_code=204)
