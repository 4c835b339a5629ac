"""What every step of a job run reads: the job, its vehicle, the objective scenarios, the workers."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from damperopt.models.vehicle import Vehicle
from damperopt.optimizer.jobs import Job, normalised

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
    normalise : bool
        The weighted objective divides each term by its baseline value
        (:func:`optimizer.jobs.normalised`).
    """

    job: Job
    base: Vehicle
    objectives: tuple
    weights: np.ndarray
    memory: Any
    n_jobs: int
    backend: str
    progress: Progress
    normalise: bool = False

    @classmethod
    def of(cls, job: Job, memory: Any, n_jobs: int, backend: str, progress: Progress) -> "RunContext":
        objectives = tuple(s for s in job.scenarios if s.role == "objective")
        return cls(job, job.vehicle_spec(), objectives, np.array([s.weight for s in objectives], float), memory,
                   n_jobs, backend, progress, normalised(job))

    def scales(self, baseline: np.ndarray) -> np.ndarray | None:
        """Each term's normaliser given the baseline's objectives on the same wheels: the
        baseline value where the job normalises (1 where it is not finite and positive, e.g.
        a lift-off share of 0), else None (the weighted mean of the raw objectives)."""
        if not self.normalise:
            return None
        b = np.asarray(baseline, float)
        return np.where(np.isfinite(b) & (b > 0), b, 1.0)

    def weighted(self, F: np.ndarray, scales: np.ndarray | None = None) -> np.ndarray:
        """The weighted objective of rows of objective columns (each divided by ``scales`` when given)."""
        F = np.asarray(F, float)
        if scales is not None:
            F = F / scales
        return F @ self.weights / self.weights.sum()
