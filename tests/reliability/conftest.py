"""Shared pieces of the reliability suite (issue 7): a real ``taskkb serve`` that a test may
kill -9, the valid bodies every test writes, and a client that never raises on a dead server.

The bodies are the existing tests' seed cases (seed 003 demonstrations, seed 002 delivery
trace, seed 001 table-setting snapshots), varied by an index so that every write is distinct
and a torn or swapped structure shows.
"""

from __future__ import annotations

import copy

import httpx

from tests.reasoning.test_behavior_network import delivery_trace
from tests.reasoning.test_task_inference import PICK_AND_PLACE, UNWRAP
from tests.service.test_serve import free_port, serving  # noqa: F401  (re-exported)
from tests.service.test_taskmaps import SNAPSHOTS

TOKEN = "reliability-token"
AUTH = {"Authorization": f"Bearer {TOKEN}"}
DEMOS = (PICK_AND_PLACE, UNWRAP)  # both hold the transition Reach -> Take once


def snapshots(i: int) -> list[dict]:
    """The table-setting demonstration with the bowl's final position moved by ``i`` mm, so
    that the learned map of write ``i`` differs from every other one."""
    snaps = copy.deepcopy(SNAPSHOTS)
    for snap in snaps[1:]:
        for o in snap["table"]["objects"]:
            if o["id"] == "bowl":
                o["pos"][0] = round(-0.0432 + i / 1000, 4)
    return snaps


def trace(i: int) -> dict:
    """The object-delivery trace of seed 002 fig. 4(b); ``i`` alternates the distractors."""
    return delivery_trace(distractors=bool(i % 2))


def reach_take_weight(graph: dict) -> int:
    return next((e["weight"] for e in graph["edges"]
                 if e["from"] == "Reach" and e["to"] == "Take"), 0)


def request(client: httpx.Client, method: str, path: str, **kw) -> httpx.Response | None:
    """The answer, or None when the server is gone (a refused or cut connection)."""
    try:
        return client.request(method, path, **kw)
    except httpx.TransportError:
        return None
