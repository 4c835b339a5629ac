"""``/v1/jobs``: submit, list, inspect, cancel, delete; results, windows, revalving, artifacts."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Annotated, Literal

from fastapi import APIRouter, Header, HTTPException, Query, Request, Response, status
from fastapi.responses import FileResponse, JSONResponse, PlainTextResponse

from damperopt.api.service.jobspec import load_result, request_hash, validate_job
from damperopt.api.service.store import CancelOutcome, JobRecord, JobStatus, JobStore, TransitionError
from damperopt.api.web.deps import JsonBody, RunnerDep, SettingsDep, StoreDep
from damperopt.api.web.schemas import ErrorOut, JobList, JobPublic
from damperopt.jsonio import finite
from damperopt.optimizer.result import JobResult

router = APIRouter(prefix="/v1/jobs", tags=["jobs"])

NOT_FOUND = {404: {"model": ErrorOut, "description": "unknown job id"}}
NOT_READY = {409: {"model": ErrorOut, "description": "the job has not succeeded (its status is given)"}}


def _not_found(job_id: str) -> HTTPException:
    shown = job_id if len(job_id) <= 64 else job_id[:32] + f"... ({len(job_id)} characters)"
    return HTTPException(status.HTTP_404_NOT_FOUND, detail=f"job {shown!r} not found")


def _job(store: JobStore, job_id: str) -> JobRecord:
    job = store.get(job_id) if len(job_id) <= 64 else None
    if job is None:
        raise _not_found(job_id)
    return job


def _finished_dir(settings: SettingsDep, store: JobStore, job_id: str) -> tuple[JobRecord, Path] | JSONResponse:
    job = _job(store, job_id)
    if job.status is not JobStatus.SUCCEEDED or not job.result_path:
        return JSONResponse(
            status_code=status.HTTP_409_CONFLICT,
            content={"detail": f"job {job.id} is {job.status.value}: its result exists once it has succeeded",
                     "status": job.status.value})
    d = (settings.results_dir / job.result_path).resolve()
    if not (d / "result.json").is_file():
        raise HTTPException(status.HTTP_404_NOT_FOUND, detail=f"job {job.id}: its result files are missing from {d}")
    return job, d


@router.post(
    "", status_code=status.HTTP_202_ACCEPTED, response_model=JobPublic,
    summary="Submit a job (queued; committed to the store before the answer)",
    responses={413: {"model": ErrorOut, "description": "body over 1 MiB"},
               415: {"model": ErrorOut, "description": "Content-Type is not application/json"},
               422: {"model": ErrorOut, "description": "invalid job, a cost over the server's limits (the "
                                                       "message names the field driving it), or an "
                                                       "Idempotency-Key reused with another body"},
               429: {"model": ErrorOut, "description": "the queue is full (in total or for this client)"},
               503: {"model": ErrorOut, "description": "the job store cannot take a write now (Retry-After)"}},
    openapi_extra={"requestBody": {"required": True, "content": {"application/json": {
        "schema": {"$ref": "#/components/schemas/JobCreate"}}}}},
)
def submit_job(body: JsonBody, store: StoreDep, settings: SettingsDep, runner: RunnerDep, request: Request,
               response: Response,
               idempotency_key: Annotated[str | None, Header(max_length=255)] = None) -> JobPublic:
    # the cost limits are the server's settings (DAMPEROPT_MAX_*), named in the message
    checked = validate_job(body, runner, limits=settings.limits())
    client = request.client.host if request.client else None
    job, created = store.create_job(
        name=checked.name, spec=body, spec_hash=checked.spec_hash, evaluations=checked.evaluations,
        idempotency_key=idempotency_key, request_hash=request_hash(body) if idempotency_key else None,
        max_attempts=settings.max_attempts, client=client,
        queue_limits=(settings.max_queued, settings.max_queued_per_client))
    response.headers["Location"] = f"/v1/jobs/{job.id}"
    if not created:
        response.headers["Idempotent-Replayed"] = "true"
    return JobPublic.of(job)


@router.get("", response_model=JobList, summary="Jobs, newest first")
def list_jobs(store: StoreDep, status_: Annotated[JobStatus | None, Query(alias="status")] = None,
              limit: Annotated[int, Query(ge=1, le=200)] = 50,
              cursor: Annotated[str | None, Query(max_length=32)] = None) -> JobList:
    rows, nxt = store.list(status=status_, limit=limit, cursor=cursor)
    return JobList(jobs=[JobPublic.of(r) for r in rows], next_cursor=nxt)


@router.get("/{job_id}", response_model=JobPublic, responses=NOT_FOUND)
def get_job(job_id: str, store: StoreDep) -> JobPublic:
    return JobPublic.of(_job(store, job_id))


@router.post("/{job_id}/cancel", response_model=JobPublic,
             responses={**NOT_FOUND, 202: {"model": JobPublic, "description": "running: now cancelling"},
                        409: {"model": ErrorOut, "description": "already finished"}})
def cancel_job(job_id: str, store: StoreDep, response: Response):
    got = store.request_cancel(job_id) if len(job_id) <= 64 else None
    if got is None:
        raise _not_found(job_id)
    outcome, job = got
    if outcome is CancelOutcome.FINISHED:
        return JSONResponse(status_code=status.HTTP_409_CONFLICT, content={
            "detail": f"job {job.id} has already {job.status.value}: there is nothing to cancel",
            "status": job.status.value})
    response.status_code = 202 if outcome is CancelOutcome.CANCELLING else 200
    return JobPublic.of(job)


@router.delete("/{job_id}", status_code=status.HTTP_204_NO_CONTENT,
               responses={**NOT_FOUND, 409: {"model": ErrorOut, "description": "the job is still live"}})
def delete_job(job_id: str, store: StoreDep, settings: SettingsDep) -> Response:
    try:
        job = store.delete(job_id) if len(job_id) <= 64 else None
    except TransitionError as exc:
        raise HTTPException(status.HTTP_409_CONFLICT, detail=str(exc)) from None
    if job is None:
        raise _not_found(job_id)
    shutil.rmtree(settings.results_dir / "jobs" / job.id, ignore_errors=True)
    return Response(status_code=status.HTTP_204_NO_CONTENT)


@router.get("/{job_id}/result", summary="The result document (result.json; schema docs/result.schema.json)",
            response_model=JobResult, responses={**NOT_FOUND, **NOT_READY})
def get_result(job_id: str, store: StoreDep, settings: SettingsDep):
    got = _finished_dir(settings, store, job_id)
    if isinstance(got, JSONResponse):
        return got
    # the stored document as written (strict JSON); JobResult is its schema, documented here
    return JSONResponse(load_result(got[1]))


@router.get("/{job_id}/windows", summary="The adjustment windows of the result",
            responses={**NOT_FOUND, **NOT_READY, 200: {"content": {"application/json": {"schema": {"type": "object"}}}}})
def get_windows(job_id: str, store: StoreDep, settings: SettingsDep):
    got = _finished_dir(settings, store, job_id)
    if isinstance(got, JSONResponse):
        return got
    return JSONResponse(load_result(got[1]).get("windows", {}))


MEDIA = {"json": "application/json", "csv": "text/csv; charset=utf-8", "md": "text/markdown; charset=utf-8"}


@router.get("/{job_id}/revalving", summary="The revalving specification",
            responses={**NOT_FOUND, **NOT_READY, 200: {"content": {
                "application/json": {"schema": {"type": "object"}}, "text/csv": {}, "text/markdown": {}}}})
def get_revalving(job_id: str, store: StoreDep, settings: SettingsDep,
                  format: Annotated[Literal["json", "csv", "md"], Query()] = "json"):
    got = _finished_dir(settings, store, job_id)
    if isinstance(got, JSONResponse):
        return got
    path = got[1] / f"revalving.{format}"
    if not path.is_file():
        raise HTTPException(status.HTTP_404_NOT_FOUND, detail=f"job {job_id}: no revalving.{format} in its result")
    if format == "json":
        return JSONResponse(finite(json.loads(path.read_text(encoding="utf-8"))))
    return PlainTextResponse(path.read_text(encoding="utf-8"), media_type=MEDIA[format])


ARTIFACT_MEDIA = {".png": "image/png", ".svg": "image/svg+xml", ".pdf": "application/pdf", ".csv": "text/csv",
                  ".json": "application/json", ".md": "text/markdown"}


@router.get("/{job_id}/artifacts/{name}", summary="A plot listed in the result's artifacts",
            responses={**NOT_FOUND, **NOT_READY, 200: {"content": {"image/png": {}}}})
def get_artifact(job_id: str, name: str, store: StoreDep, settings: SettingsDep):
    got = _finished_dir(settings, store, job_id)
    if isinstance(got, JSONResponse):
        return got
    _, d = got
    listed = load_result(d).get("artifacts") or []
    # only a name the result lists, and only a plain file name: never a path from the request
    if name not in listed or Path(name).name != name or name.startswith("."):
        raise HTTPException(status.HTTP_404_NOT_FOUND,
                            detail=f"artifact {name!r} not found; this job's artifacts: {', '.join(listed) or 'none'}")
    path = d / listed[listed.index(name)]
    if path.resolve().parent != d or not path.is_file():
        raise HTTPException(status.HTTP_404_NOT_FOUND, detail=f"artifact {name!r} is missing from the result")
    return FileResponse(path, media_type=ARTIFACT_MEDIA.get(path.suffix.lower(), "application/octet-stream"))
