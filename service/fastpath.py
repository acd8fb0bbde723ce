"""Cheap reads answered on the event loop, the rest in a worker thread.

FastAPI runs a ``def`` route, and the encoding of its answer, in a worker thread: two thread
hand-offs a request, which on a busy 2-core machine cost more than a Wu-Palmer lookup itself
(docs/performance.md). A route that is usually a dictionary lookup (``/similarity`` over the
cached taxonomy, ``/repertoire`` over the cached repertoire) is ``async def`` and calls
:func:`answer`: the ``fast`` function runs at once when it can answer from what is cached (it
returns None when it cannot: a cache to build, a lock another thread holds), and ``slow`` runs
in a worker thread otherwise, so the event loop never waits on the store. With the KB on a
SPARQL server (``app.state.remote``) even a cache check may be a round trip, so every call
takes the thread.

Such a route also reads its few query parameters itself (:func:`query`) instead of declaring
them as ``Query(...)`` arguments: FastAPI's parameter resolution costs about as much as the
whole trivial request. :func:`documented` puts them in the OpenAPI document all the same, and
a missing or bad one is a 422 naming it, as the declared kind would be.
"""

from __future__ import annotations

from typing import Any, Callable, Optional, TypeVar

from fastapi import Request
from fastapi.responses import JSONResponse
from starlette.concurrency import run_in_threadpool

from ontology.errors import ValidationError

T = TypeVar("T")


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


def query(request: Request, name: str, default: Any = ..., minimum: int | None = None,
          maximum: int | None = None) -> Any:
    """Query parameter ``name`` (a string; an int when ``minimum``/``maximum`` are given);
    ValidationError (422) naming it when it is missing or out of range."""
    value = request.query_params.get(name)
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
