"""``GET /v1/health``: no authentication."""

from __future__ import annotations

from fastapi import APIRouter
from fastapi.responses import JSONResponse

from damperopt.api.web.deps import SettingsDep, StoreDep
from damperopt.api.web.schemas import Health


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("damperopt")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree
        return "unknown"

router = APIRouter(prefix="/v1", tags=["health"])


@router.get("/health", response_model=Health, responses={503: {"model": Health}})
def health(store: StoreDep, settings: SettingsDep):
    try:
        store.ping()
        n = store.live_workers(within_s=max(settings.lease_s, 3 * settings.heartbeat_s))
    except Exception:  # noqa: BLE001 - health reports, never raises
        return JSONResponse(status_code=503, content=Health(status="error", database=store.dialect, workers=0,
                                                            version=_version()).model_dump())
    return Health(status="ok", database=store.dialect, workers=n, version=_version())
