"""The service's view of a job: validation through the runner, safe names, the result file.

The job schema and the physics belong to the :class:`~damperopt.api.service.runner.JobRunner`;
this module adds what the service needs around it: a job name checked before any
path is built from it, and ``result.json`` written (strict JSON, atomically) in one
place, :func:`write_result`, whoever ran the job. JSON itself is :mod:`damperopt.jsonio`.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from damperopt.api.service.runner import JobRunner
from damperopt.errors import InputError
from damperopt.jsonio import finite, sha256_of, write_json_atomic

__all__ = ["NAME_RE", "safe_name", "ValidatedJob", "validate_job", "request_hash", "write_result", "load_result"]

NAME_RE = re.compile(r"[a-z0-9][a-z0-9._-]{0,63}")

#: sha256 of a request body's canonical JSON (the Idempotency-Key comparison).
request_hash = sha256_of


def safe_name(name: Any, field: str = "name") -> str:
    """``name`` if it is a valid job name (``[a-z0-9][a-z0-9._-]{0,63}``), else :class:`InputError`.

    Checked again here, before any path is built from it, whatever validated it before.
    """
    if not isinstance(name, str) or not NAME_RE.fullmatch(name) or name in (".", ".."):
        raise InputError(f"{field} = {name!r}: must match [a-z0-9][a-z0-9._-]{{0,63}} "
                         "(lower-case letters, digits, '.', '_' and '-', at most 64 characters)", field=field)
    return name


@dataclass(frozen=True)
class ValidatedJob:
    """A job document that the runner's ``parse`` accepted."""

    name: str
    spec_hash: str
    evaluations: int
    job: Any


def validate_job(data: Any, runner: JobRunner, base_dir: Path | None = None) -> ValidatedJob:
    """Parse a job document; raise :class:`InputError` naming the field if it is invalid."""
    if not isinstance(data, dict):
        raise InputError(f"job: expected a JSON object (a job document), got {type(data).__name__}")
    job = runner.parse(data, base_dir=base_dir)
    name = safe_name(job.name)
    return ValidatedJob(name=name, spec_hash=runner.spec_hash(job), evaluations=int(runner.count_evaluations(job)),
                        job=job)


def write_result(out_dir: Path, result: Mapping[str, Any] | Any) -> dict:
    """Write ``out_dir/result.json`` from a runner's result (a mapping or a pydantic model).

    Strict JSON whatever the runner returned or wrote itself (NaN and infinity become
    ``null``), written atomically. Returns the document written.
    """
    doc = finite(result)
    if not isinstance(doc, dict):
        raise TypeError(f"the job runner returned {type(result).__name__}; a result must be a JSON object")
    write_json_atomic(Path(out_dir) / "result.json", doc)
    return doc


def load_result(result_dir: Path) -> dict:
    """The result document of a finished job folder, made strict (no NaN/inf)."""
    text = (Path(result_dir) / "result.json").read_text(encoding="utf-8")
    return finite(json.loads(text))
