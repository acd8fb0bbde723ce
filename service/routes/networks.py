"""``POST /networks``: learn a behavior network from one demonstration TRACE and store it.

The algorithm is :func:`reasoning.behavior_network.learn_network` (seed 002 section 3.2); this
route only validates the envelope, calls it, and saves the network (kind ``network``). Options
and their defaults: ``epsilon`` 1 s (merge window), ``min_duration`` 2 s and ``max_distance``
2 m (the paper's filter thresholds). Running a stored network goes through ``POST /run`` with
the ``network`` executor (``sim/network_executor.py``).
"""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Body

from ontology.errors import ValidationError
from reasoning.behavior_network import (DEFAULT_EPSILON, DEFAULT_MAX_DISTANCE,
                                        DEFAULT_MIN_DURATION, learn_network)
from service.openapi import errors
from service.deps import KB, Writer
from service.schemas import NetworkRequest, plain

router = APIRouter(tags=["networks"])

_EXAMPLE = {
    "label": "deliver the box",
    "trace": {"dt": 1.0, "frames": [
        {"t": 0, "effects": {"Track(light-green)": True},
         "params": {"Track(light-green)": {"angle": 90, "distance": 0.4}}, "salient": True},
        {"t": 1, "effects": {"Track(light-green)": True, "PickUp(box)": True}, "salient": True},
    ]},
    "min_duration": 0.5,
}


@router.post("/networks", dependencies=[Writer], responses=errors(401, 409, 422),
             summary="Learn a behavior network from one demonstration and store it",
             description=f"Body: `{{\"label\", \"trace\": TRACE, \"epsilon\" (default "
                         f"{DEFAULT_EPSILON:g} s), \"min_duration\" (default "
                         f"{DEFAULT_MIN_DURATION:g} s), \"max_distance\" (default "
                         f"{DEFAULT_MAX_DISTANCE:g} m)}}`. Answers the network; `dropped` lists "
                         "what the off-line filter removed and why.")
def post_network(kb: KB, body: Annotated[NetworkRequest, Body(examples=[_EXAMPLE])]) -> dict:
    given = plain(body)
    if body.trace is None:
        raise ValidationError("trace: missing (learning from a teacher robot over HTTP is not "
                              "served yet; send the TRACE it recorded)" if body.teacher else
                              "trace: missing")
    learned = learn_network(given["trace"], body.label, body.epsilon, body.min_duration,
                            body.max_distance)
    kb.save(learned.network)
    return learned.to_dict()
