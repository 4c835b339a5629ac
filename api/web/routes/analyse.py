"""``POST /v1/analyse``: synchronous linear analysis, as ``damperopt analyse --json``."""

from __future__ import annotations

from fastapi import APIRouter
from fastapi.responses import JSONResponse

from damperopt.api.web.deps import JsonBody
from damperopt.api.web.schemas import AnalyseRequest, ErrorOut
from damperopt.jsonio import finite
from damperopt.spec import parse

router = APIRouter(prefix="/v1", tags=["analysis"])


@router.post(
    "/analyse", summary="Linear analysis of a vehicle: modes, natural frequencies, damping ratios",
    responses={200: {"content": {"application/json": {"schema": {"type": "object"}}}},
               413: {"model": ErrorOut}, 422: {"model": ErrorOut}},
    openapi_extra={"requestBody": {"required": True, "content": {"application/json": {
        "schema": {"$ref": "#/components/schemas/AnalyseRequest"}}}}},
)
def analyse(body: JsonBody):
    # Runs in the thread pool (a plain def route), never on the event loop; an eigen-analysis
    # of at most a half car takes milliseconds.
    from damperopt.models.analysis import analyse_vehicle
    from damperopt.models.vehicle import load_vehicle

    req = parse(AnalyseRequest, body)
    vehicle = load_vehicle(req.vehicle, req.set)
    return JSONResponse(finite(analyse_vehicle(vehicle, req.model, req.corner)))
