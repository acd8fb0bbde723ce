"""``GET /activities/{label}/description``: what "Describe T" says (seed 000 Table II).

The words are built from the stored structure by :func:`reasoning.describe.describe_label`,
so any stored activity reads back, however it was made; a primitive behavior answers too.
Unknown label: 404 naming it; a stored structure a raw update has torn: 422 naming the SHACL
shape it breaks (``kb/validation.py``).
"""

from __future__ import annotations

from fastapi import APIRouter

from kb import validation
from reasoning.describe import describe, describe_label
from service.openapi import errors
from service.deps import KB

router = APIRouter(tags=["activities"])
#: before service/routes/activities.py, whose /activities/{label:path} would take this path
ORDER = 10


@router.get("/activities/{label:path}/description", summary="A stored activity in plain words",
            responses=errors(404, 422))
def describe_activity(label: str, kb: KB) -> dict:
    with validation.reading(kb, label):  # a torn structure: 422 naming the broken shape
        if kb.exists(label):
            return {"label": label, "text": describe(validation.load(kb, label))}
        return {"label": label, "text": describe_label(kb, label)}
