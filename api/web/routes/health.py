"""``GET /v1/health``: no authentication; what a job needs, checked for real.

``writable`` is a real write to the store (a row inserted and deleted in one transaction,
not a ``SELECT 1``) and to the results folder (a file created and removed); ``free_bytes`` the free space of the results folder's disk; ``workers`` the
live worker slots. ``ok`` when all three are fine, ``degraded`` (200) when the API answers
but a job could not run or be recorded now, ``down`` (503) when the store cannot be read.
"""

from __future__ import annotations

import shutil
import uuid

from fastapi import APIRouter
from fastapi.responses import JSONResponse

from damperopt.api.service.store import StoreUnavailable
from damperopt.api.web.deps import SettingsDep, StoreDep
from damperopt.api.web.schemas import Health


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("damperopt")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree
        return "unknown"


router = APIRouter(prefix="/v1", tags=["health"])


def _free(path) -> int | None:
    p = path.resolve()
    while not p.exists() and p != p.parent:
        p = p.parent
    try:
        return shutil.disk_usage(p).free
    except OSError:
        return None


@router.get("/health", response_model=Health, responses={503: {"model": Health}})
def health(store: StoreDep, settings: SettingsDep):
    reasons: list[str] = []
    free = _free(settings.results_dir)
    try:
        store.ping()
        n = store.live_workers(within_s=max(settings.lease_s, 3 * settings.heartbeat_s))
    except Exception as exc:  # noqa: BLE001 - health reports, never raises
        why = exc.reason if isinstance(exc, StoreUnavailable) else type(exc).__name__
        return JSONResponse(status_code=503, headers={"Retry-After": str(settings.retry_after_s)},
                            content=Health(status="down", database=store.dialect, writable=False, free_bytes=free,
                                           workers=0, reasons=[f"job store: {why}"],
                                           version=_version()).model_dump())
    writable = True
    try:
        store.probe_write()
    except Exception as exc:  # noqa: BLE001
        writable = False
        reasons.append(f"job store: {exc.reason if isinstance(exc, StoreUnavailable) else type(exc).__name__}")
    probe = settings.results_dir / f".health-probe-{uuid.uuid4().hex[:8]}"
    try:
        settings.results_dir.mkdir(parents=True, exist_ok=True)
        probe.write_bytes(b"x")
        probe.unlink()
    except OSError as exc:
        writable = False
        reasons.append(f"results folder: [Errno {exc.errno}] {exc.strerror}")
    if free is not None and free < settings.min_free_bytes:
        reasons.append(f"results disk: {free} bytes free, below {settings.min_free_bytes} (DAMPEROPT_MIN_FREE_BYTES)")
    if n == 0:
        reasons.append("no live worker: queued jobs wait")
    return Health(status="degraded" if reasons else "ok", database=store.dialect, writable=writable,
                  free_bytes=free, workers=n, reasons=reasons, version=_version())
