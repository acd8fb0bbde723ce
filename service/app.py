"""The FastAPI application: ``create_app(kb_path=None, token=None, ontology=None)``.

The KB is opened when the app is created (so a bad KB or ontology file fails at once, with its
name) and closed at shutdown. Routers live in ``service/routes/`` (one module per resource, found
by name); errors become HTTP answers in ``service/errors.py``.
"""

from __future__ import annotations

import gc
import threading
from contextlib import asynccontextmanager
from pathlib import Path
from typing import Mapping

from fastapi import FastAPI

from kb import KnowledgeBase
from service import errors, identity, routes
from service.discovery import modules_with
from service.fastpath import FastLane
from service.limits import BodyLimitMiddleware
from service.settings import is_url

API_DESCRIPTION = """taskkb: teach robots tasks and keep what they learn in one OWL knowledge base.

Requests that change the knowledge base need `Authorization: Bearer <token>` when the service
has a token. Errors answer `{"detail": "..."}` with a 4xx status that names what was wrong.
"""


def create_app(kb_path: str | Path | None = None, token: str | Mapping[str, str] | None = None,
               ontology: str | Path | None = None, *,
               sparql_timeout: float | None = None, long_lived: bool = False) -> FastAPI:
    """Build the app over the KB at ``kb_path`` (None: a private temporary KB; a URL: the KB in
    that SPARQL server).

    A KB directory is kept in a store process of the app's own (:meth:`KnowledgeBase.serve`),
    so a runaway SPARQL query stops at ``sparql_timeout`` seconds (else
    ``$TASKKB_SPARQL_TIMEOUT``, else 10) and frees its CPU while other requests go on; other
    ``taskkb`` commands reach the directory through that process meanwhile.

    ``token`` guards writes: one token (its caller is named "operator") or ``{name: token}``;
    what a request stores is attributed to its token's name (``service/identity.py``).

    ``long_lived``: the app is its process's one app for good (``taskkb serve``): once the
    grammar's parsers are built, the heap is frozen (``gc.freeze``), so the collector's full
    passes no longer walk the ~180,000 objects of the imports and the parsers (~100 ms a
    pass, which landed inside whichever request was running). Not for apps made and dropped
    in one process (tests): what is frozen is never collected.
    """
    from service.settings import sparql_timeout as timeout_setting
    tokens = identity.token_table(token)  # a bad table fails before the KB is opened
    limit = timeout_setting(sparql_timeout)
    if is_url(kb_path):
        kb = KnowledgeBase.open(kb_path, ontology=ontology)
    else:
        kb = KnowledgeBase.serve(kb_path, ontology=ontology, timeout_s=max(1, round(limit)))

    @asynccontextmanager
    async def lifespan(app: FastAPI):
        # the first utterance over /dialog should not wait ~1 s for the grammar's parsers
        threading.Thread(target=_warm, args=(long_lived,), name="grammar-warm",
                         daemon=True).start()
        yield
        kb.close()

    app = FastAPI(title="taskkb", version="0.1.0", description=API_DESCRIPTION,
                  lifespan=lifespan)
    app.state.kb = kb
    app.state.sparql_timeout = limit
    # a KB on a SPARQL server may answer a cache check with a round trip: its reads stay off
    # the event loop (service/fastpath.py)
    app.state.remote = is_url(kb_path)
    app.state.tokens = tokens
    # the one token, for code that predates named tokens (None when there are several or none)
    app.state.token = next(iter(tokens.values())) if len(tokens) == 1 else None
    errors.install(app)

    for module in route_modules():
        app.include_router(module.router)
    # both pure ASGI (a BaseHTTPMiddleware layer halves a cheap endpoint's throughput); the
    # identity outermost, so the agent is set before any route or dependency runs
    app.add_middleware(BodyLimitMiddleware)
    app.add_middleware(identity.ActingAsMiddleware, table=tokens)
    # outermost: a hot read answered from a cache skips the rest (service/fastpath.py)
    app.add_middleware(FastLane)
    return app


#: the environment variable through which ``taskkb serve --workers N`` hands each worker
#: process its settings (JSON: kb, tokens, ontology, sparql_timeout)
WORKER_ENV = "TASKKB_SERVE_WORKER"


def _warm(freeze: bool) -> None:
    from reasoning import grammar
    grammar.warm()
    if freeze:
        gc.freeze()


def from_env() -> FastAPI:
    """The app of one ``taskkb serve --workers N`` worker process (uvicorn's factory): the
    settings the parent process checked, from :data:`WORKER_ENV`."""
    import json
    import os
    settings = json.loads(os.environ[WORKER_ENV])
    app = create_app(settings["kb"], token=settings["tokens"] or None,
                     ontology=settings["ontology"], long_lived=True)
    if settings.get("sparql_timeout") is not None:
        app.state.sparql_timeout = settings["sparql_timeout"]
    return app


def route_modules() -> list:
    """Every ``service/routes/*.py`` with a ``router``: a capability adds its endpoints by
    adding a module there."""
    return modules_with(routes, "router")
