"""The optimiser as a :class:`~damperopt.api.service.runner.JobRunner` (entry point
``damperopt.api.service.optimizer_runner:RUNNER``). Importing this module imports the optimiser."""

from __future__ import annotations

from damperopt.api.service.runner import JobRunner
from collections.abc import Mapping

from damperopt.optimizer.jobs import JobLimits, check_cost, count_evaluations, parse_job, spec_hash
from damperopt.optimizer.run import JobFailed, run_job


def _check_cost(job, limits: Mapping[str, float]):
    return check_cost(job, JobLimits(**dict(limits)))


RUNNER = JobRunner(parse=parse_job, spec_hash=spec_hash, count_evaluations=count_evaluations, run=run_job,
                   failures=(JobFailed,), check_cost=_check_cost)
