"""``POST /v1/logs/{show,compare,road}``: an uploaded damper log, as ``damperopt log ... --json``.

The log travels in the request as its file content (the ``log`` field: the CSV text of a
MoTeC, AiM or plain CSV export), never as a path on the server. Each route parses the
body, makes one call into :mod:`damperopt.models.logs.report` and answers its JSON; bad
input is a 422 naming the channel or field; a ``csv`` road comes as its ``content``. Plain ``def`` routes: they run in the thread
pool, never on the event loop; the body limit (1 MiB by default) bounds the work.
"""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter
from fastapi.responses import JSONResponse
from pydantic import BaseModel, ConfigDict, Field

from damperopt.api.web.deps import JsonBody
from damperopt.api.web.schemas import ErrorOut
from damperopt.jsonio import finite
from damperopt.spec import parse

router = APIRouter(prefix="/v1/logs", tags=["logs"])

Range = list[float]


class _LogBase(BaseModel):
    model_config = ConfigDict(extra="forbid")

    log: str = Field(min_length=1, description="the log file's content (MoTeC i2 / AiM Race Studio / plain CSV)")
    map: dict[str, Any] | None = Field(None, description="channel map document ({'channels': {...}})")
    speed: Range | None = Field(None, min_length=2, max_length=2, description="[lo, hi] m/s")
    ay: Range | None = Field(None, min_length=2, max_length=2, description="[lo, hi] of |ay| m/s^2")
    time: Range | None = Field(None, min_length=2, max_length=2, description="[t0, t1] s from the log's start")
    window_ms: float = Field(20.0, gt=0, le=1000, description="Savitzky-Golay window [ms]")


class LogShowRequest(_LogBase):
    """As ``damperopt log show``."""

    vehicle: dict[str, Any] | None = Field(None, description="inline vehicle document (knees, heave/pitch/roll)")
    knee: float | None = Field(None, gt=0, le=10, description="knee velocity of the shares [m/s]")


class LogCompareRequest(_LogBase):
    """As ``damperopt log compare``."""

    vehicle: dict[str, Any] = Field(description="inline vehicle document")
    road: dict[str, Any] | None = Field(None, description="road spec; default: the road identified from the log")
    knee: float | None = Field(None, gt=0, le=10, description="knee velocity of the shares [m/s]")


class LogRoadRequest(_LogBase):
    """As ``damperopt log road``."""

    vehicle: dict[str, Any] = Field(description="inline vehicle document")
    band_hz: Range = Field([1.0, 25.0], min_length=2, max_length=2, description="temporal band of the fit [Hz]")


def _segment(req: _LogBase) -> dict:
    return {"speed": req.speed, "ay": req.ay, "time": req.time}


def _doc(model: type[BaseModel], summary: str):
    return dict(
        summary=summary,
        responses={200: {"content": {"application/json": {"schema": {"type": "object"}}}},
                   413: {"model": ErrorOut}, 415: {"model": ErrorOut}, 422: {"model": ErrorOut}},
        openapi_extra={"requestBody": {"required": True, "content": {"application/json": {
            "schema": model.model_json_schema()}}}},
    )


def _log_bytes(req: _LogBase) -> bytes:
    return req.log.encode("utf-8")


MAX_ROAD_POINTS = 2_000_000
"""Largest road (length / dx samples) a request may ask the server to generate."""


def _check_road(road: dict | None) -> None:
    """A road in a request: never a server file (a ``csv`` road's ``path``), and of bounded size."""
    from damperopt.errors import InputError

    if road is None:
        return
    spec = road["road"] if isinstance(road.get("road"), dict) else road
    if spec.get("kind") == "csv" and spec.get("path") is not None:
        raise InputError("road.path: a request cannot name a file on the server; send the profile's CSV text as "
                         "road.content, or an iso8608, psd or flat road", field="road.path")
    length, dx = spec.get("length", 1000.0), spec.get("dx", 0.05)
    if isinstance(length, (int, float)) and isinstance(dx, (int, float)) and dx > 0 and length / dx > MAX_ROAD_POINTS:
        raise InputError(f"road.length = {length!r}: with dx = {dx!r} that is {length / dx:.3g} samples; must be at "
                         f"most {MAX_ROAD_POINTS}", field="road.length")


@router.post("/show", **_doc(LogShowRequest, "Damper-velocity RMS, histogram and the four shares per damper"))
def show(body: JsonBody):
    from damperopt.models.logs import report

    req = parse(LogShowRequest, body)
    out = report.show(_log_bytes(req), req.map, vehicle=req.vehicle, knee=req.knee, segment=_segment(req),
                      window_ms=req.window_ms, name="<upload>")
    return JSONResponse(finite(out))


@router.post("/compare", **_doc(LogCompareRequest, "The logged histograms beside the quarter car's on a road"))
def compare(body: JsonBody):
    from damperopt.models.logs import report

    req = parse(LogCompareRequest, body)
    _check_road(req.road)
    out = report.compare(_log_bytes(req), req.vehicle, road=req.road, channel_map=req.map, knee=req.knee,
                         segment=_segment(req), window_ms=req.window_ms, name="<upload>")
    return JSONResponse(finite(out))


@router.post("/road", **_doc(LogRoadRequest, "Identify the road's Gd(n0) and waviness from the log"))
def road(body: JsonBody):
    from damperopt.models.logs import report

    req = parse(LogRoadRequest, body)
    est = report.road(_log_bytes(req), req.vehicle, channel_map=req.map, segment=_segment(req),
                      band_hz=tuple(req.band_hz), window_ms=req.window_ms, name="<upload>")
    return JSONResponse(finite(est.to_dict() | {"road_yaml": est.to_yaml("the uploaded log")}))
