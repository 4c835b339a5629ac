"""The service's view of a job document: validation, hashing, safe names, strict JSON.

The physics and the job schema belong to :mod:`optimizer.jobs`; this module only calls
its contract (``parse_job``, ``spec_hash``, ``count_evaluations``, ``run_job``) and
adds what the service needs around it: a job name checked before any path is built
from it, and JSON that never contains NaN or infinity.
"""

from __future__ import annotations

import hashlib
import importlib
import json
import math
import os
import re
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

from damperopt.errors import InputError

#: The module that implements the job contract. Tests of the service machinery may
#: point the worker child at a stand-in module; the service itself never changes it.
JOB_MODULE = "damperopt.optimizer.jobs"

NAME_RE = re.compile(r"[a-z0-9][a-z0-9._-]{0,63}")


def job_module(name: str = JOB_MODULE) -> ModuleType:
    return importlib.import_module(name)


def safe_name(name: Any, field: str = "name") -> str:
    """``name`` if it is a valid job name (``[a-z0-9][a-z0-9._-]{0,63}``), else :class:`InputError`.

    Checked again here, before any path is built from it, whatever validated it before.
    """
    if not isinstance(name, str) or not NAME_RE.fullmatch(name) or name in (".", ".."):
        raise InputError(f"{field} = {name!r}: must match [a-z0-9][a-z0-9._-]{{0,63}} "
                         "(lower-case letters, digits, '.', '_' and '-', at most 64 characters)", field=field)
    return name


def canonical_json(data: Any) -> str:
    """Sorted-key, compact JSON; rejects NaN and infinity."""
    return json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=False)


def request_hash(data: Any) -> str:
    """sha256 of a request body's canonical JSON (the Idempotency-Key comparison)."""
    return hashlib.sha256(canonical_json(data).encode()).hexdigest()


@dataclass(frozen=True)
class ValidatedJob:
    """A job document that :func:`optimizer.jobs.parse_job` accepted."""

    name: str
    spec_hash: str
    evaluations: int
    job: Any


def validate_job(data: Any, base_dir: Path | None = None, module: str = JOB_MODULE) -> ValidatedJob:
    """Parse a job document; raise :class:`InputError` naming the field if it is invalid."""
    if not isinstance(data, dict):
        raise InputError(f"job: expected a JSON object (a job document), got {type(data).__name__}")
    mod = job_module(module)
    job = mod.parse_job(data, base_dir=base_dir)
    name = safe_name(job.name)
    return ValidatedJob(name=name, spec_hash=mod.spec_hash(job), evaluations=int(mod.count_evaluations(job)), job=job)


def finite(obj: Any) -> Any:
    """``obj`` with every NaN or infinite float replaced by ``None`` (JSON ``null``)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite(v) for v in obj]
    try:  # numpy scalars and arrays
        import numpy as np

        if isinstance(obj, np.ndarray):
            return finite(obj.tolist())
        if isinstance(obj, np.generic):
            return finite(obj.item())
    except ImportError:  # pragma: no cover
        pass
    return obj


def write_json_atomic(path: Path, data: Any) -> None:
    """Write strict JSON (no NaN/inf) to ``path`` through a temporary file, fsynced, then renamed."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "w", encoding="utf-8") as fh:
        json.dump(finite(data), fh, indent=2, allow_nan=False)
        fh.write("\n")
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    fsync_dir(path.parent)


def write_text_atomic(path: Path, text: str) -> None:
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    fsync_dir(path.parent)


def fsync_tree(root: Path) -> None:
    """fsync every file and folder under ``root`` (before it is renamed into place)."""
    for dirpath, _dirs, files in os.walk(root):
        for f in files:
            fd = os.open(os.path.join(dirpath, f), os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)
        fsync_dir(Path(dirpath))


def fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:  # pragma: no cover - platforms without directory fds
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(fd)


def load_result(result_dir: Path) -> dict:
    """The result document of a finished job folder, made strict (no NaN/inf)."""
    text = (Path(result_dir) / "result.json").read_text(encoding="utf-8")
    return finite(json.loads(text))
