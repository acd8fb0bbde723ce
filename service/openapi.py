"""OpenAPI documentation shared by the route modules: the error shape and the answer shapes.

Every error answers ``{"detail": "..."}`` with a string (``service/errors.py``), including 422:
FastAPI's default 422 entry (a list of validation objects) would document a shape the service
never sends, so routes list their errors with :func:`errors`, which replaces it. The models
below are for the document only (``responses={200: {"model": ...}}``): they name the contract's
fields (DESIGN.md, "Shapes") without filtering what a route answers, so extra fields stay.
"""

from __future__ import annotations

from typing import Any, Optional

from pydantic import BaseModel, ConfigDict, Field

from service.schemas import Event


class ErrorDetail(BaseModel):
    """What every 4xx (and 5xx) answer holds."""

    detail: str = Field(..., description="what was wrong, naming the field or value",
                        examples=["unknown class 'Wipee' (did you mean 'Wipe'?)"])


_WHAT = {
    400: "malformed input (e.g. a SPARQL query that does not parse; the detail names the "
         "position)",
    401: "a request that changes the knowledge base without `Authorization: Bearer <token>` "
         "(or with a wrong token)",
    404: "no class, activity or graph with that name or label",
    406: "no answer format the `Accept` header allows",
    409: "the label is already used by a stored structure of another kind",
    413: "the body is larger than allowed",
    415: "a body of a media type this endpoint does not take",
    422: "input that does not have the shape the contract asks for; the detail names the field",
    503: "the work ran past its time limit and was stopped; nothing was changed",
}


def errors(*codes: int, **described: str) -> dict[int, dict[str, Any]]:
    """``responses=`` entries for the error ``codes``, each with :class:`ErrorDetail`;
    ``e404="..."`` overrides the generic description of one code."""
    return {code: {"model": ErrorDetail, "description": described.get(f"e{code}", _WHAT[code])}
            for code in codes}


class _Open(BaseModel):
    model_config = ConfigDict(extra="allow")


class Health(_Open):
    status: str = Field(..., examples=["ok"])


class ClassOut(_Open):
    name: str = Field(..., examples=["Wipe"])
    iri: str = Field(..., examples=["http://taskkb.org/ontology#Wipe"])
    parents: list[str] = Field(..., examples=[["Clean"]])
    children: list[str] = Field(..., examples=[[]])
    siblings: list[str] = Field(..., examples=[["Sweep"]])
    depth: int = Field(..., description="edges below its root (seed 003 eq. 1)", examples=[3])
    label: Optional[str] = Field(None, examples=["wipe"])
    comment: Optional[str] = None
    root: Optional[str] = Field(None, examples=["Activity"])


class SimilarityOut(_Open):
    a: str = Field(..., examples=["Sweep"])
    b: str = Field(..., examples=["Wipe"])
    similarity: float = Field(..., description="Wu-Palmer, seed 003 eq. 1",
                              examples=[0.6666666666666666])
    common: Optional[str] = Field(..., description="the least common class",
                                  examples=["Clean"])


class RepertoireMatch(_Open):
    label: str = Field(..., examples=["patrol the lab"])
    kind: str = Field(..., description="behavior, task, todolist, taskmap, network or graph",
                      examples=["task"])
    score: float = Field(..., examples=[1.0])


class ActivitySummary(_Open):
    label: str = Field(..., examples=["patrol the lab"])
    kind: str = Field(..., examples=["task"])
    iri: Optional[str] = Field(None, examples=["http://taskkb.org/kb/activity/patrol-the-lab"])


class ActivityOut(_Open):
    """The stored structure (its other fields depend on ``kind``; docs/ontology.md)."""

    label: str = Field(..., examples=["talk about the robots"])
    kind: str = Field(..., examples=["todolist"])


class GraphSummary(_Open):
    name: str = Field(..., examples=["cooking"])
    iri: Optional[str] = None


class GraphEdge(BaseModel):
    model_config = ConfigDict(extra="allow", populate_by_name=True)

    from_: str = Field(..., alias="from", examples=["Reach"])
    to: str = Field(..., examples=["Take"])
    weight: float = Field(..., examples=[3])
    properties: list[Any] = Field(..., examples=[[{"property": "IsInHand", "from": False,
                                                    "to": True, "variable": False}]])
    objects: list[str] = Field(..., examples=[["PhysicalObject"]])


class GraphOut(_Open):
    name: str = Field(..., examples=["cooking"])
    nodes: list[str] = Field(..., examples=[["Reach", "Take", "Release"]])
    edges: list[GraphEdge]


class Match(_Open):
    activity: Optional[str] = Field(..., examples=["Sweep"])
    similarity: float = Field(..., examples=[0.6666666666666666])


class Variable(_Open):
    activity: str = Field(..., examples=["PutSomethingSomewhere"])
    property: str = Field(..., examples=["HasDestination"])
    candidates: list[Any] = Field(..., examples=[["Trash", "Box"]])


class InferOut(_Open):
    activities: list[str] = Field(..., examples=[["Reach", "Take", "Sweep", "Release"]])
    key_match: Match
    stop_match: Match
    variables: list[Variable]


class RunOut(_Open):
    activity: Optional[str] = Field(None, examples=["give the QRIO tour"])
    status: str = Field(..., description="success, fail or timeout", examples=["success"])
    sim_time: float = Field(..., examples=[42.5])
    max_time: Optional[float] = Field(None, description="the sim-time limit used",
                                      examples=[120])
    reason: Optional[str] = Field(None, description="why it failed or timed out")
    transcript: list[Event]
    picture: Optional[str] = Field(None, description="a data: URL of a PNG of the robot's "
                                   "path, when asked for")
