"""Stored activities: ``GET /activities``, ``GET/DELETE /activities/{label}``, and their
history: ``GET /activities/{label}/versions`` and ``GET /activities/{label}/versions/{n}``.

``GET /activities/{label}`` adds ``provenance`` (who taught it, when, how, from what:
``kb/provenance.py``) to the structure; replaced and deleted versions stay readable through
the versions endpoints (``kb/history.py``). ``docs/service.md``, "Provenance and history".
"""

from __future__ import annotations

from typing import Optional

from fastapi import APIRouter, Response
from pydantic import BaseModel, ConfigDict, Field

from kb import validation
from kb.structures import PUBLIC_KIND
from service.deps import KB, Writer
from service.openapi import ActivityOut, ActivitySummary, errors

router = APIRouter(tags=["activities"])


class DemonstrationOut(BaseModel):
    model_config = ConfigDict(extra="allow")

    iri: str = Field(..., examples=["http://taskkb.org/kb/activity/set-the-table/demonstration/0"])
    position: int = Field(..., examples=[0])
    time: Optional[str] = Field(None, examples=["2026-12-13T18:00:00Z"])
    agent: Optional[str] = Field(None, examples=["alice"])
    steps: Optional[int] = Field(None, description="steps of the demonstration, when known",
                                 examples=[4])


class ProvenanceOut(BaseModel):
    """Who taught a stored activity, when, how and from what (PROV-O in the KB)."""

    model_config = ConfigDict(extra="allow")

    agent: Optional[str] = Field(None, description="the name of the token that taught it; "
                                 "'local' from the Python API or CLI", examples=["alice"])
    time: Optional[str] = Field(None, description="prov:generatedAtTime, UTC",
                                examples=["2026-12-13T18:00:00Z"])
    how: Optional[str] = Field(None, description="dialog, demonstration, observation, "
                               "inference, import or api", examples=["dialog"])
    derived_from: list[str] = Field(default_factory=list, description="IRIs of what it was "
                                    "learned from (demonstration records, a task graph)")
    demonstrations: list[DemonstrationOut] = Field(default_factory=list)


class ActivityWithProvenance(ActivityOut):
    provenance: Optional[ProvenanceOut] = Field(None, description="null for an activity "
                                                "stored before provenance was recorded")


class VersionOut(BaseModel):
    model_config = ConfigDict(extra="allow")

    number: int = Field(..., examples=[1])
    kind: Optional[str] = Field(None, examples=["task"])
    time: Optional[str] = Field(None, description="when this version was stored",
                                examples=["2026-12-13T18:00:00Z"])
    agent: Optional[str] = Field(None, description="who taught this version", examples=["alice"])
    how: Optional[str] = Field(None, examples=["dialog"])
    reason: str = Field(..., description="replaced, deleted, or current (the live version)",
                        examples=["replaced"])
    invalidated: Optional[str] = Field(None, description="when it was replaced or deleted",
                                       examples=["2026-12-13T18:05:00Z"])
    iri: Optional[str] = Field(None, description="the archive record (null for the live one)")


class VersionsOut(BaseModel):
    label: str = Field(..., examples=["patrol the lab"])
    versions: list[VersionOut]


class VersionStructureOut(ActivityOut):
    version: VersionOut


def _version(v) -> dict:
    out = v.to_dict()
    out["kind"] = PUBLIC_KIND.get(out["kind"], out["kind"])
    return out


@router.get("/activities", summary="Every stored activity (label and kind)",
            responses={200: {"model": list[ActivitySummary]}})
def list_activities(kb: KB) -> list[dict]:
    return [{"label": a.label, "kind": PUBLIC_KIND.get(a.kind, a.kind), "iri": a.iri}
            for a in kb.structures() if a.kind != "graph"]


# the versions routes come before /activities/{label:path}, which would take their paths
@router.get("/activities/{label:path}/versions",
            summary="Every version of an activity: archived (replaced, deleted) and the live one",
            responses={200: {"model": VersionsOut},
                       **errors(404, 422, e404="no activity, live or archived, with that "
                                "label")})
def list_versions(label: str, kb: KB) -> dict:
    return {"label": label, "versions": [_version(v) for v in kb.versions(label)]}


@router.get("/activities/{label:path}/versions/{number}",
            summary="One version of an activity, with its structure",
            responses={200: {"model": VersionStructureOut},
                       **errors(404, 422, e404="no activity with that label, or no version "
                                "with that number (the detail lists the numbers there are)")})
def get_version(label: str, number: int, kb: KB) -> dict:
    structure = kb.load_version(label, number)
    match = next(v for v in kb.versions(label) if v.number == number)
    return {**structure.to_dict(), "version": _version(match)}


@router.get("/activities/{label:path}", summary="A stored activity with its structure",
            responses={200: {"model": ActivityWithProvenance},
                       **errors(404, 422, e422="the stored structure is broken (a raw SPARQL "
                                "update tore it): the detail names the SHACL shapes it "
                                "violates")})
def get_activity(label: str, kb: KB) -> dict:
    structure = validation.load(kb, label)  # a torn structure: 422 naming the broken shape
    with validation.reading(kb, label):
        prov = kb.provenance(label)
    return {**structure.to_dict(), "provenance": None if prov is None else prov.to_dict()}


@router.delete("/activities/{label:path}", status_code=204, dependencies=[Writer],
               summary="Forget a stored activity (its last version stays under /versions)",
               responses=errors(401, 404, 422))
def delete_activity(label: str, kb: KB) -> Response:
    if not kb.exists(label):
        kb.load(label)  # 404 names the label (a broken structure can still be deleted)
    kb.delete(label)
    return Response(status_code=204)
