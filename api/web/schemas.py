"""HTTP schema families: ``JobCreate`` (request), ``JobPublic`` (answer), lists, errors."""

from __future__ import annotations

from datetime import datetime, timezone
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from damperopt.api.service.store import JobRecord, JobStatus


def job_create_schema() -> dict:
    """JSON schema of a job document (``JobCreate``), from the optimiser's ``Job`` model."""
    try:
        from damperopt.optimizer.jobs import Job  # the optimiser owns the job schema

        schema = Job.model_json_schema(mode="validation", ref_template="#/components/schemas/{model}")
    except Exception:  # noqa: BLE001 - the schema is documentation; never break the app for it
        schema = {"type": "object", "description": "A job document (the optimiser's Job schema)", "required": ["name"],
                  "properties": {"name": {"type": "string", "pattern": "^[a-z0-9][a-z0-9._-]{0,63}$"}}}
    schema = dict(schema)
    schema["title"] = "JobCreate"
    return schema


class Progress(BaseModel):
    done: int
    total: int
    message: str


class JobError(BaseModel):
    code: str
    message: str


class JobLinks(BaseModel):
    self: str
    cancel: str
    result: str
    windows: str
    revalving: str


def _iso(t: float | None) -> datetime | None:
    return None if t is None else datetime.fromtimestamp(t, tz=timezone.utc)


class JobPublic(BaseModel):
    """A job as the API shows it."""

    model_config = ConfigDict(frozen=True)

    id: str
    name: str
    status: JobStatus
    spec_hash: str
    progress: Progress
    attempt: int
    max_attempts: int
    created_at: datetime
    started_at: datetime | None
    updated_at: datetime
    finished_at: datetime | None
    error: JobError | None
    links: JobLinks

    @classmethod
    def of(cls, job: JobRecord) -> "JobPublic":
        base = f"/v1/jobs/{job.id}"
        return cls(
            id=job.id, name=job.name, status=job.status, spec_hash=job.spec_hash,
            progress=Progress(done=job.progress_done, total=job.progress_total, message=job.progress_message),
            attempt=job.attempt, max_attempts=job.max_attempts, created_at=_iso(job.created_at),
            started_at=_iso(job.started_at), updated_at=_iso(job.updated_at), finished_at=_iso(job.finished_at),
            error=JobError(code=job.error_code, message=job.error_message or "") if job.error_code else None,
            links=JobLinks(self=base, cancel=f"{base}/cancel", result=f"{base}/result",
                           windows=f"{base}/windows", revalving=f"{base}/revalving"),
        )


class JobList(BaseModel):
    jobs: list[JobPublic]
    next_cursor: str | None


class ErrorOut(BaseModel):
    detail: str
    status: JobStatus | None = None


class Health(BaseModel):
    """``ok``: the store takes writes, the results disk has room and a worker is alive;
    ``degraded``: the API answers but a job may not run or be recorded now (``reasons``);
    ``down``: the job store cannot be read."""

    status: Literal["ok", "degraded", "down"]
    database: str
    writable: bool
    free_bytes: int | None = Field(description="free space of the results folder's disk [bytes]")
    workers: int = Field(description="live worker slots (supervisors that beat within a lease)")
    reasons: list[str] = Field(default_factory=list)
    version: str


class AnalyseRequest(BaseModel):
    """``POST /v1/analyse``: as ``damperopt analyse VEHICLE --model --corner --set``."""

    model_config = ConfigDict(extra="forbid")

    vehicle: dict[str, Any] = Field(description="an inline vehicle document (the vehicle file's schema)")
    model: Literal["eighth", "quarter", "half"] = "quarter"
    corner: Literal["front", "rear"] = "front"
    set: list[str] = Field(default_factory=list, description="overrides 'dotted.path=value'")
