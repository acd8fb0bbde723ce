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
"""

from __future__ import annotations

from typing import Callable, Optional, TypeVar

from fastapi import Request
from starlette.concurrency import run_in_threadpool

T = TypeVar("T")


async def answer(request: Request, fast: Callable[[], Optional[T]], slow: Callable[[], T]) -> T:
    if not getattr(request.app.state, "remote", True):
        got = fast()
        if got is not None:
            return got
    return await run_in_threadpool(slow)
