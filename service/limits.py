"""The request-body limit, as pure ASGI middleware.

A body larger than :data:`MAX_BODY` is refused with 413 before it is read: parsing 40 MB of
JSON would hold the server for seconds (found by the reliability suite). A request that says
its length (``Content-Length``) is answered at once, before the app runs; one that streams a
body without saying (chunked) is cut off when the bytes received pass the limit, and the app's
413 is sent then, and the app is told the client went away.

Pure ASGI rather than ``@app.middleware("http")``: Starlette's ``BaseHTTPMiddleware`` runs the
rest of the app in a task of its own and copies every response through a stream, which cost
the service about half of its throughput on cheap endpoints (DESIGN.md, "Facts measured";
docs/performance.md). This class adds one header scan per request.
"""

from __future__ import annotations

import json

#: the largest request body accepted (bytes); the SPARQL endpoint has its own, smaller limit
MAX_BODY = 4 * 1024 * 1024


def _too_large(length: int | None, limit: int) -> str:
    said = f"request body of {length} bytes" if length is not None else "request body"
    return f"{said} is over the limit of {limit} bytes"


class BodyLimitMiddleware:
    """Refuse a request body over ``limit`` bytes with 413 ``{"detail": ...}``."""

    def __init__(self, app, limit: int = MAX_BODY) -> None:
        self.app, self.limit = app, limit

    async def __call__(self, scope, receive, send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        length = None
        for key, value in scope.get("headers", ()):
            if key == b"content-length":
                length = int(value) if value.isdigit() else None
                break
        else:
            if scope.get("method") in ("GET", "HEAD", "OPTIONS", "DELETE"):
                await self.app(scope, receive, send)  # the common case: nothing to count
                return
        if length is not None and length > self.limit:
            await _refuse(send, _too_large(length, self.limit))
            return
        if length is not None:  # the server holds a request to its Content-Length
            await self.app(scope, receive, send)
            return
        received, refused, limit = 0, False, self.limit

        async def counted():
            nonlocal received, refused
            if refused:
                return {"type": "http.disconnect"}
            message = await receive()
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > limit:
                    # answer now (the app is still reading, so it has sent nothing) and tell
                    # the app the client is gone; whatever it answers then is dropped
                    refused = True
                    await _refuse(send, _too_large(None, limit))
                    return {"type": "http.disconnect"}
            return message

        async def guarded(message):
            if not refused:
                await send(message)

        await self.app(scope, counted, guarded)


async def _refuse(send, detail: str) -> None:
    body = json.dumps({"detail": detail}).encode()
    await send({"type": "http.response.start", "status": 413,
                "headers": [(b"content-type", b"application/json"),
                            (b"content-length", str(len(body)).encode()),
                            (b"connection", b"close")]})
    await send({"type": "http.response.body", "body": body})
