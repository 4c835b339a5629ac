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
               413: {"model": ErrorOut}, 415: {"model": ErrorOut}, 422: {"model": ErrorOut}},
    openapi_extra={"requestBody": {"required": True, "content": {"application/json": {
        "schema": {"$ref": "#/components/schemas/AnalyseRequest"}}}}},
)
def analyse(body: JsonBody):
    # Runs in the thread pool (a plain def route), never on the event loop; an eigen-analysis
    # of at most a half car takes milliseconds.
    from damperopt.models.analysis import analyse_vehicle
    from damperopt.models.vehicle import apply_overrides, load_vehicle

    from damperopt.errors import InputError
    from damperopt.optimizer.jobs import MAX_DEPTH, check_document, refuse_coercions

    req = parse(AnalyseRequest, body)
    check_document(req.vehicle, "vehicle")
    for i, item in enumerate(req.set):
        # a value is read as YAML: bound its nesting before the parser sees it
        depth = running = 0
        for ch in item:
            running += ch in "[{"
            running -= ch in "]}"
            depth = max(depth, running)
        if depth > MAX_DEPTH or len(item) > 10_000:
            raise InputError(f"set.{i}: nested deeper than {MAX_DEPTH} levels or longer than 10000 characters",
                             field=f"set.{i}")
    vehicle = load_vehicle(req.vehicle, req.set)
    # what was given, overrides applied, against what was validated: no quoted numbers or booleans as numbers
    refuse_coercions(apply_overrides(req.vehicle, req.set), vehicle.model_dump(mode="python", by_alias=True),
                     "vehicle", units=True)
    return JSONResponse(finite(analyse_vehicle(vehicle, req.model, req.corner)))
