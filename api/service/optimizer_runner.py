"""The optimiser as a :class:`~damperopt.api.service.runner.JobRunner` (entry point
``damperopt.api.service.optimizer_runner:RUNNER``). Importing this module imports the optimiser."""

from __future__ import annotations

from damperopt.api.service.runner import JobRunner
from damperopt.optimizer.jobs import count_evaluations, parse_job, spec_hash
from damperopt.optimizer.run import JobFailed, run_job

RUNNER = JobRunner(parse=parse_job, spec_hash=spec_hash, count_evaluations=count_evaluations, run=run_job,
                   failures=(JobFailed,))
