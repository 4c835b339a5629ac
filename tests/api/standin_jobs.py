"""A stand-in for the optimiser's job contract, for tests of the worker machinery only.

Its :data:`RUNNER` is loaded by entry point (``standin_jobs:RUNNER``) in the worker's
child process, so ``tests/api`` must be on the child's ``PYTHONPATH``. Not a test module. A document ``{"name": ..., "mode": ok|nan|error|invalid|sleep|env|big, "seconds": s}``.
"""

from __future__ import annotations

import hashlib
import json
import time
from pathlib import Path

from damperopt.api.service.runner import JobRunner
from damperopt.errors import InputError


class Job(dict):
    @property
    def name(self) -> str:
        return self["name"]


def parse_job(data, base_dir=None):
    if not isinstance(data, dict) or "name" not in data:
        raise InputError("name: required field is missing", field="name")
    return Job(data)


def spec_hash(job) -> str:
    return hashlib.sha256(json.dumps(job, sort_keys=True).encode()).hexdigest()


def count_evaluations(job) -> int:
    return 4


def run_job(job, out_dir, progress=None, n_jobs=1, backend="loky", scheduler=None):
    mode = job.get("mode", "ok")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for i in range(4):
        if progress:
            progress(i, 4, f"step {i}")
        time.sleep(float(job.get("seconds", 0.05)))
    if mode == "error":
        raise RuntimeError("the model diverged")
    if mode == "no_answer":
        raise StandinFailure("no setting in the box meets the constraints")
    if mode == "invalid":
        raise InputError("scenarios.0.speed = -1: must be > 0", field="scenarios.0.speed")
    result = {"name": job.name, "spec_hash": spec_hash(job), "evaluations": 4,
              "objective": float("nan") if mode == "nan" else 0.5, "windows": {"front": {"c": [1.0, float("inf")]}},
              "artifacts": [], "backend": backend}
    if mode == "big":  # a result that needs room on the disk (written after the sleeps)
        result["padding"] = "x" * (4 * 1024 * 1024)
    if mode == "env":
        import os

        result["env"] = sorted(os.environ)
    (out / "result.json").write_text(json.dumps(result))  # a careless runner: NaN and Infinity in the file
    return result


class StandinFailure(RuntimeError):
    """The stand-in's "no answer" outcome (reported as ``job_failed``)."""


RUNNER = JobRunner(parse=parse_job, spec_hash=spec_hash, count_evaluations=count_evaluations, run=run_job,
                   failures=(StandinFailure,))
NOT_A_RUNNER = run_job
