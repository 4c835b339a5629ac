"""The service's view of a job: validation through the runner, safe names, the result file.

The job schema and the physics belong to the :class:`~damperopt.api.service.runner.JobRunner`;
this module adds what the service needs around it: a job name checked before any
path is built from it, and ``result.json`` written (strict JSON, atomically) in one
place, :func:`write_result`, whoever ran the job. JSON itself is :mod:`damperopt.jsonio`.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from damperopt.api.service.runner import JobRunner
from damperopt.errors import InputError
from damperopt.jsonio import finite, sha256_of, write_json_atomic

__all__ = ["storage_message", "NAME_RE", "safe_name", "ValidatedJob", "validate_job", "request_hash", "write_result", "load_result"]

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


def validate_job(data: Any, runner: JobRunner, base_dir: Path | None = None,
                 limits: Mapping[str, float] | None = None) -> ValidatedJob:
    """Parse a job document and check its cost against ``limits`` (:meth:`Settings.limits`).

    Raises
    ------
    InputError
        Naming the field if it is invalid, or the field driving the cost over a limit.
    """
    if not isinstance(data, dict):
        raise InputError(f"job: expected a JSON object (a job document), got {type(data).__name__}")
    job = runner.parse(data, base_dir=base_dir)
    name = safe_name(job.name)
    evaluations = int(runner.count_evaluations(job))
    if limits is not None:
        if runner.check_cost is not None:
            try:
                runner.check_cost(job, limits)
            except InputError as exc:  # name the limit as the server's setting
                text = str(exc)
                for k in limits:
                    text = text.replace(f"({k})", f"(DAMPEROPT_{k.upper()})")
                raise InputError(text, field=exc.field) from None
        cap = limits.get("max_evaluations")
        if cap is not None and evaluations > cap:
            raise InputError(f"search: the job needs {evaluations} model evaluations; this server allows at most "
                             f"{int(cap)} (DAMPEROPT_MAX_EVALUATIONS): use a coarser grid or fewer scenarios",
                             field="search.max_evaluations")
    return ValidatedJob(name=name, spec_hash=runner.spec_hash(job), evaluations=evaluations, job=job)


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


def storage_message(exc: OSError, root: Path, where: Path | None = None) -> str:
    """``path: [Errno n] text`` with the path relative to the results root (never an absolute
    path); ``where`` (the folder being written) when the error names no file (a failed write)."""
    name = exc.filename if exc.filename is not None else where
    shown = "?"
    if name is not None:
        try:
            shown = Path(os.fsdecode(name)).resolve().relative_to(root.resolve()).as_posix()
        except ValueError:
            shown = Path(os.fsdecode(name)).name
    return f"{shown}: [Errno {exc.errno}] {exc.strerror or exc}"
