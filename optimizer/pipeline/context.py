"""What every step of a job run reads: the job, its vehicle, the objective scenarios, the workers."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from damperopt.models.vehicle import Vehicle
from damperopt.optimizer.jobs import Job

__all__ = ["RunContext", "Progress", "JobFailed"]


class JobFailed(RuntimeError):
    """The job ran but cannot give a result (e.g. no parameter set meets the constraints)."""


class Progress:
    """Reports ``progress(done, total, message)`` across the problems of a job.

    Each problem's evaluator counts from zero; :meth:`advance` adds a finished
    problem's evaluations to the offset. No-op without a ``progress`` callable.
    """

    def __init__(self, progress: Callable[[int, int, str], None] | None, total: int):
        self._progress, self.total, self._offset = progress, total, 0

    def callback(self, message: str) -> Callable[[int, Any], None]:
        """The evaluator's ``progress(n, message)`` for one problem."""
        def cb(n: int, _m: Any) -> None:
            if self._progress:
                self._progress(min(self._offset + n, self.total), self.total, message)
        return cb

    def advance(self, n: int) -> None:
        self._offset += n

    def done(self) -> None:
        if self._progress:
            self._progress(self.total, self.total, "done")


@dataclass(frozen=True)
class RunContext:
    """The fixed inputs of every step.

    Attributes
    ----------
    job : Job
    base : Vehicle
        The job's vehicle with its file dampers (the baseline).
    objectives : tuple
        The job's objective scenarios, in job order.
    weights : ndarray
        Their weights.
    memory : joblib.Memory or None
        Evaluation cache.
    n_jobs : int
        joblib workers.
    backend : str
        joblib backend.
    progress : Progress
    """

    job: Job
    base: Vehicle
    objectives: tuple
    weights: np.ndarray
    memory: Any
    n_jobs: int
    backend: str
    progress: Progress

    @classmethod
    def of(cls, job: Job, memory: Any, n_jobs: int, backend: str, progress: Progress) -> "RunContext":
        objectives = tuple(s for s in job.scenarios if s.role == "objective")
        return cls(job, job.vehicle_spec(), objectives, np.array([s.weight for s in objectives], float), memory,
                   n_jobs, backend, progress)

    def weighted(self, F: np.ndarray) -> np.ndarray:
        """The weighted objective of rows of objective columns."""
        return F @ self.weights / self.weights.sum()
