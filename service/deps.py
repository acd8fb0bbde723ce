"""FastAPI dependencies as ``Annotated`` aliases: the open KB and the write guard."""

from __future__ import annotations

import hmac
from typing import Annotated

from fastapi import Depends, Request

from kb import KnowledgeBase
from ontology.errors import AuthError


def get_kb(request: Request) -> KnowledgeBase:
    return request.app.state.kb


def require_token(request: Request) -> None:
    """Reject a request that changes the KB unless it carries the app's bearer token."""
    token = request.app.state.token
    if token is None:
        return
    header = request.headers.get("authorization", "")
    scheme, _, given = header.partition(" ")
    if scheme.lower() != "bearer" or not given:
        raise AuthError("this request changes the knowledge base: send "
                        "'Authorization: Bearer <token>'")
    if not hmac.compare_digest(given.strip().encode(), token.encode()):
        raise AuthError("the bearer token is not valid for this service")


KB = Annotated[KnowledgeBase, Depends(get_kb)]
Writer = Depends(require_token)
