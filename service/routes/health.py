"""``GET /health``."""

from fastapi import APIRouter

router = APIRouter(tags=["service"])


@router.get("/health", summary="Liveness check")
def health() -> dict:
    return {"status": "ok"}
