"""Named tokens: who is calling, so what they teach is attributed to them (kb/provenance.py).

``create_app(token=...)`` takes one token (named :data:`DEFAULT_NAME`) or a ``{name: token}``
table; ``taskkb serve --tokens FILE`` reads the table from a file of ``name token`` lines.
:class:`ActingAsMiddleware` is a pure ASGI middleware: it finds the name of the request's
bearer token and sets the provenance agent for the whole request before the app runs. A
dependency could not do it: FastAPI runs a sync dependency in a worker thread whose context
changes do not reach the endpoint. An invalid or missing token sets nothing; the write guard
(:func:`service.deps.require_token`) refuses such writes anyway.
"""

from __future__ import annotations

import hmac
from pathlib import Path
from typing import Mapping

from kb.provenance import reset_agent, set_agent
from ontology.errors import ValidationError

#: the name of the one token ``create_app(token="...")`` and ``taskkb serve --token`` give
DEFAULT_NAME = "operator"


def token_table(token: str | Mapping[str, str] | None) -> dict[str, str]:
    """``{name: token}`` from what ``create_app`` was given (empty: no write guard)."""
    if token is None or token == "":
        return {}
    if isinstance(token, str):
        return {DEFAULT_NAME: token}
    if not isinstance(token, Mapping):
        raise ValidationError(f"token: expected a string or a {{name: token}} mapping, got "
                              f"{type(token).__name__}")
    table: dict[str, str] = {}
    for name, value in token.items():
        if not isinstance(name, str) or not name.strip() or any(c.isspace() for c in name):
            raise ValidationError(f"token name {name!r}: expected a non-empty word")
        if not isinstance(value, str) or not value.strip():
            raise ValidationError(f"token of {name!r}: expected a non-empty string")
        table[name] = value.strip()
    seen: dict[str, str] = {}
    for name, value in table.items():
        if value in seen:
            raise ValidationError(f"tokens of {seen[value]!r} and {name!r} are the same: a "
                                  "token must name one caller")
        seen[value] = name
    return table


def read_tokens_file(path: Path) -> dict[str, str]:
    """The ``{name: token}`` table of a tokens file: one ``name token`` a line; blank lines and
    lines starting with ``#`` are skipped. ValidationError names the file and line."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise ValidationError(f"{path}: cannot read the tokens file ({exc.strerror})") from None
    table: dict[str, str] = {}
    for n, line in enumerate(text.splitlines(), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        parts = line.split()
        if len(parts) != 2:
            raise ValidationError(f"{path}, line {n}: expected 'name token', got "
                                  f"{len(parts)} field(s)")
        name, value = parts
        if name in table:
            raise ValidationError(f"{path}, line {n}: the name {name!r} is given twice")
        table[name] = value
    if not table:
        raise ValidationError(f"{path}: no 'name token' line (an empty tokens file would "
                              "switch the write guard off)")
    try:
        return token_table(table)
    except ValidationError as exc:
        raise ValidationError(f"{path}: {exc}") from None


def name_of(table: Mapping[str, str], header: str) -> str | None:
    """The name whose token an ``Authorization`` header carries (None: no valid bearer token).
    Every entry is compared in constant time, so timing does not tell which names exist."""
    scheme, _, given = header.partition(" ")
    given = given.strip()
    if scheme.lower() != "bearer" or not given:
        return None
    found = None
    for name, token in table.items():
        if hmac.compare_digest(given.encode(), token.encode()):
            found = name
    return found


class ActingAsMiddleware:
    """Attribute everything a request stores to the name of its bearer token."""

    def __init__(self, app, table: Mapping[str, str]) -> None:
        self.app, self.table = app, table

    async def __call__(self, scope, receive, send) -> None:
        if scope["type"] != "http" or not self.table:
            await self.app(scope, receive, send)
            return
        header = next((v.decode("latin-1") for k, v in scope.get("headers", ())
                       if k == b"authorization"), "")
        name = name_of(self.table, header)
        if name is None:
            await self.app(scope, receive, send)
            return
        token = set_agent(name)
        try:
            await self.app(scope, receive, send)
        finally:
            reset_agent(token)
