"""FastAPI dependencies as ``Annotated`` aliases: the open KB and the write guard."""

from __future__ import annotations

from typing import Annotated

from fastapi import Depends, Request

from kb import KnowledgeBase
from ontology.errors import AuthError
from service.identity import name_of


# the dependencies are async: a sync one runs in a worker thread, a hand-off per request for
# nothing
async def get_kb(request: Request) -> KnowledgeBase:
    return request.app.state.kb


def require_token(request: Request) -> None:
    """Reject a request that changes the KB unless it carries one of the app's bearer tokens
    (``app.state.tokens``, ``{name: token}``; the name is who the write is attributed to, see
    ``service/identity.py``)."""
    tokens = request.app.state.tokens
    if not tokens:
        return
    header = request.headers.get("authorization", "")
    scheme, _, given = header.partition(" ")
    if scheme.lower() != "bearer" or not given:
        raise AuthError("this request changes the knowledge base: send "
                        "'Authorization: Bearer <token>'")
    if name_of(tokens, header) is None:
        raise AuthError("the bearer token is not valid for this service")


KB = Annotated[KnowledgeBase, Depends(get_kb)]
async def _writer(request: Request) -> None:
    require_token(request)  # on the event loop: a few comparisons, no thread hand-off


Writer = Depends(_writer)
