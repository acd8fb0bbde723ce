"""The FastAPI application: ``create_app(kb_path=None, token=None, ontology=None)``.

The KB is opened when the app is created (so a bad KB or ontology file fails at once, with its
name) and closed at shutdown. Routers live in ``service/routes/``; errors become HTTP answers in
``service/errors.py``. Later capabilities add their routers here.
"""

from __future__ import annotations

from contextlib import asynccontextmanager
from pathlib import Path

from fastapi import FastAPI

from kb import KnowledgeBase
from service import errors
from service.routes import activities, health
from service.routes import ontology as ontology_routes

API_DESCRIPTION = """taskkb: teach robots tasks and keep what they learn in one OWL knowledge base.

Requests that change the knowledge base need `Authorization: Bearer <token>` when the service
has a token. Errors answer `{"detail": "..."}` with a 4xx status that names what was wrong.
"""


def create_app(kb_path: str | Path | None = None, token: str | None = None,
               ontology: str | Path | None = None) -> FastAPI:
    """Build the app over the KB at ``kb_path`` (None: a private temporary KB)."""
    kb = KnowledgeBase.open(kb_path, ontology=ontology)

    @asynccontextmanager
    async def lifespan(app: FastAPI):
        yield
        kb.close()

    app = FastAPI(title="taskkb", version="0.1.0", description=API_DESCRIPTION,
                  lifespan=lifespan)
    app.state.kb = kb
    app.state.token = token or None
    errors.install(app)
    for module in (health, ontology_routes, activities):
        app.include_router(module.router)
    return app
