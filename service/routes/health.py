"""``GET /health``."""

from fastapi import APIRouter

from service.openapi import Health

router = APIRouter(tags=["service"])


@router.get("/health", summary="Liveness check", responses={200: {"model": Health}})
async def health() -> dict:
    return {"status": "ok"}
