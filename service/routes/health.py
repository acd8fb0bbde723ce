"""``GET /health``."""

from fastapi import APIRouter

from service.openapi import Health

#: matched before the other routers: routes are tried in order, and the cheapest and most frequent request should not pay for
#: trying some thirty others first (docs/performance.md, "A fast service")
ORDER = 10

router = APIRouter(tags=["service"])


@router.get("/health", summary="Liveness check", responses={200: {"model": Health}})
async def health() -> dict:
    return {"status": "ok"}
