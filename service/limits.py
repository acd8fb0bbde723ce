"""The service's size limits, in one place, and the request-body limit as pure ASGI middleware.

Every structure a client can send is bounded, so that one request cannot grow the KB without
bound or hold it for long (issue 14 item 6: one ``POST /taskmaps`` with a 20,000-object
snapshot was accepted, grew the KB by 133 MB, and its delete held the KB for 48 s). A body over
:data:`MAX_BODY` bytes is refused with 413 before it is read; a body within it that is over a
count limit is refused with 422 naming the field and the limit
(``snapshots[0].table.objects: at most 100 allowed, got 101``), and nothing is stored. The
count limits are pydantic constraints in ``service/schemas.py`` (so the OpenAPI document shows
them as ``maxItems``/``maxProperties``) or, for what only learning reveals (the steps a
demonstration makes, the nodes a trace makes), checks of the learned structure before it is
saved. :data:`LIMITS` lists them all for ``docs/service.md`` ("Limits of the structures"),
which also gives what a structure at its limits costs to save, load and delete.

Each limit holds every real use with room to spare: the papers' task maps move 2-5 objects
between two zones in a handful of snapshots, the execution-map benchmark plans 50 objects in
4 zones, seed 002's networks have under 10 behaviors, seed 003's demonstrations 4-8 steps.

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

#: zones in one ZONE STATE (a snapshot, a plan's initial state, a scenario's zones)
MAX_ZONES = 50
#: objects in one zone of a ZONE STATE (the simulator's own limit for a scenario's zone)
MAX_ZONE_OBJECTS = 100
#: objects in one ZONE STATE over all its zones (a snapshot, a plan's initial state); the
#: final state of a learned task map is held to it too
MAX_STATE_OBJECTS = 100
#: snapshots in one task-map demonstration (``POST /taskmaps``)
MAX_SNAPSHOTS = 100
#: objects over all the snapshots of one demonstration (each snapshot repeats what stayed)
MAX_DEMONSTRATION_OBJECTS = 2000
#: steps of a task map learned from one demonstration
MAX_TASKMAP_STEPS = 200
#: frames in one TRACE (``POST /networks``): 10 minutes at the learner's 10 Hz
MAX_TRACE_FRAMES = 6000
#: behaviors one frame of a TRACE may report
MAX_FRAME_BEHAVIORS = 200
#: behavior nodes of a network learned from one TRACE: every pair of nodes gets a link, so
#: a network's size grows as the square of its nodes (30 nodes: 465 links)
MAX_NETWORK_NODES = 30
#: steps (OBSERVATIONs) in one task-graph demonstration (``POST /graphs/{name}/demonstrations``)
MAX_DEMONSTRATION_STEPS = 100
#: objects, and properties, one OBSERVATION may name
MAX_OBSERVATION_OBJECTS = 20
MAX_OBSERVATION_PROPERTIES = 20

#: every count limit: where it applies -> (its value, what it bounds); docs/service.md lists
#: them and tests/service/test_limits.py drives each one just over and at the limit
LIMITS: dict[str, tuple[int, str]] = {
    "body": (MAX_BODY, "bytes of a request body (413 beyond; /sparql: 1,000,000)"),
    "zones": (MAX_ZONES, "zones in one ZONE STATE"),
    "zone objects": (MAX_ZONE_OBJECTS, "objects in one zone"),
    "state objects": (MAX_STATE_OBJECTS, "objects in one ZONE STATE, all its zones together "
                      "(a snapshot, a plan's initial state, a learned map's final state)"),
    "snapshots": (MAX_SNAPSHOTS, "snapshots in one task-map demonstration"),
    "demonstration objects": (MAX_DEMONSTRATION_OBJECTS, "objects over all the snapshots of "
                              "one task-map demonstration"),
    "task map steps": (MAX_TASKMAP_STEPS, "steps a demonstration makes in its task map"),
    "trace frames": (MAX_TRACE_FRAMES, "frames in one TRACE"),
    "frame behaviors": (MAX_FRAME_BEHAVIORS, "behaviors in one frame's effects"),
    "network nodes": (MAX_NETWORK_NODES, "behavior nodes a TRACE makes in its network"),
    "demonstration steps": (MAX_DEMONSTRATION_STEPS, "steps in one task-graph "
                            "demonstration"),
    "observation objects": (MAX_OBSERVATION_OBJECTS, "objects one OBSERVATION names"),
    "observation properties": (MAX_OBSERVATION_PROPERTIES, "properties one OBSERVATION "
                               "names"),
}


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
