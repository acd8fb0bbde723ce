"""Cheap reads answered before the framework, on the event loop, or in a worker thread.

Three tiers, cheapest first, for a route that is usually a dictionary lookup (``/similarity``
over the cached taxonomy, ``/repertoire`` over the cached repertoire):

- :class:`FastLane`, a pure ASGI middleware outside the app, answers a plain ``GET`` of such a
  route from its *lane* (a function registered with :func:`lane`) when the lane can answer from
  what is cached. FastAPI's routing, dependency solving and exception layers cost several times
  the lookup itself (docs/performance.md, "A fast service"), and a lane skips them. Whatever the
  lane cannot answer (a cache to build, a missing parameter, an unknown name, an error of any
  kind) goes on to the app, whose route answers it -- errors always come from the route, so
  they are the same with or without the lane.
- The route itself is ``async def`` and calls :func:`answer`: the lane again (it runs at once
  when it can answer), else the ``slow`` computation in a worker thread, so the event loop
  never waits on the store.
- With the KB on a SPARQL server (``app.state.remote``) even a cache check may be a round trip,
  so the lane is skipped and every call takes the thread.

The routes read their few query parameters themselves (:func:`query`) instead of declaring
them as ``Query(...)`` arguments: FastAPI's parameter resolution costs about as much as the
whole trivial request. :func:`documented` puts them in the OpenAPI document all the same, and
a missing or bad one is a 422 naming it, as the declared kind would be.
"""

from __future__ import annotations

import json
from typing import Any, Callable, Mapping, Optional, TypeVar
from urllib.parse import parse_qsl

from fastapi import Request
from fastapi.responses import JSONResponse
from starlette.concurrency import run_in_threadpool

from ontology.errors import ValidationError

T = TypeVar("T")

#: path -> lane: ``lane(kb, params)`` is the answer from what is cached (plain JSON data), or
#: None when it cannot say without work; it may raise, and then the route answers instead
LANES: dict[str, Callable[[Any, Mapping[str, str]], Any]] = {}


def lane(path: str):
    """Register the decorated ``f(kb, params)`` as the lane of ``GET path``."""
    def register(f):
        LANES[path] = f
        return f
    return register


def _json(content: Any) -> bytes:
    # what JSONResponse.render writes, so a lane's answer is byte for byte the route's
    return json.dumps(content, ensure_ascii=False, allow_nan=False, indent=None,
                      separators=(",", ":")).encode("utf-8")


class FastLane:
    """Pure ASGI: a plain ``GET`` of a path with a lane (no body, an embedded KB) is answered
    here when the lane can; anything else goes on to the app unchanged."""

    def __init__(self, app) -> None:
        self.app = app

    async def __call__(self, scope, receive, send) -> None:
        if scope["type"] == "http" and scope["method"] == "GET":
            found = LANES.get(scope["path"])
            if found is not None:
                body = self._try(found, scope)
                if body is not None:
                    await send({"type": "http.response.start", "status": 200,
                                "headers": [(b"content-length", str(len(body)).encode()),
                                            (b"content-type", b"application/json")]})
                    await send({"type": "http.response.body", "body": body})
                    return
        await self.app(scope, receive, send)

    @staticmethod
    def _try(found, scope) -> bytes | None:
        state = scope["app"].state
        if getattr(state, "remote", True):
            return None
        for name, _ in scope["headers"]:
            if name in (b"content-length", b"transfer-encoding"):
                return None  # a GET with a body: the app's body limit and errors apply
        try:
            got = found(state.kb, dict(parse_qsl(scope["query_string"].decode("latin-1"),
                                                 keep_blank_values=True)))
            return None if got is None else _json(got)
        except Exception:  # noqa: BLE001 - the route answers it, with the right status
            return None


async def answer(request: Request, fast: Callable[[], Optional[T]],
                 slow: Callable[[], T]) -> JSONResponse:
    """``fast()`` at once when it answers, else ``slow()`` in a worker thread; the JSON answer
    is made here (plain data needs none of FastAPI's encoding, which costs as much again)."""
    got = None
    if not getattr(request.app.state, "remote", True):
        got = fast()
    if got is None:
        got = await run_in_threadpool(slow)
    return JSONResponse(got)


def query(params: Mapping[str, str], name: str, default: Any = ...,
          minimum: int | None = None, maximum: int | None = None) -> Any:
    """Query parameter ``name`` of ``params`` (a request's ``query_params``: a string; an int
    when ``minimum``/``maximum`` are given); ValidationError (422) naming it when it is missing
    or out of range."""
    value = params.get(name)
    if value is None:
        if default is ...:
            raise ValidationError(f"{name}: missing")
        return default
    if minimum is None and maximum is None:
        return value
    try:
        number = int(value)
    except ValueError:
        raise ValidationError(f"{name}: expected a whole number, got {value!r:.40}") from None
    if (minimum is not None and number < minimum) or (maximum is not None and number > maximum):
        raise ValidationError(f"{name}: must be from {minimum} to {maximum}, got {number}")
    return number


def documented(*params: dict) -> dict:
    """``openapi_extra`` for a route's query parameters, each ``{"name", "description",
    "schema", "required"}``."""
    return {"parameters": [{"in": "query", "required": False, **p} for p in params]}
