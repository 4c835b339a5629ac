"""The job contract the service runs: a :class:`JobRunner`, and the one place a runner is resolved.

The service (store, worker, job child, nightly) and the web app never name the
optimiser's modules: they are handed a :class:`JobRunner` whose four callables are
the whole contract. A worker runs each attempt in a fresh interpreter, so a runner
that a worker uses must also be importable there: it is given as an entry point
``"package.module:attribute"`` (the attribute being a :class:`JobRunner`),
resolved by :func:`load_runner`, which checks it when the service starts and again
in the child. The default is the optimiser's (:data:`OPTIMIZER_RUNNER`); tests of
the worker machinery pass a stand-in.
"""

from __future__ import annotations

import dataclasses
import importlib
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

from damperopt.errors import InputError

__all__ = ["JobRunner", "RunFn", "ProgressFn", "load_runner", "default_runner", "OPTIMIZER_RUNNER"]

#: The optimiser's runner (:mod:`damperopt.api.service.optimizer_runner`).
OPTIMIZER_RUNNER = "damperopt.api.service.optimizer_runner:RUNNER"

ProgressFn = Callable[[int, int, str], None]
"""``progress(done, total, message)``: ``done`` of ``total`` model evaluations."""

_ENTRY_POINT = re.compile(r"[A-Za-z_]\w*(\.[A-Za-z_]\w*)*:[A-Za-z_]\w*")


class RunFn(Protocol):
    def __call__(self, job: Any, out_dir: Path, *, progress: ProgressFn | None = None, n_jobs: int = 1,
                 backend: str = "loky", scheduler: str | None = None) -> Mapping[str, Any] | Any: ...


@dataclass(frozen=True)
class JobRunner:
    """What the service needs of a job implementation.

    Attributes
    ----------
    parse : callable
        ``parse(data, base_dir=None) -> job``: validate a job document; raises
        :class:`~damperopt.errors.InputError` naming the field. ``job.name`` is the
        job's name.
    spec_hash : callable
        ``spec_hash(job) -> str``: the hash that identifies the job's result.
    count_evaluations : callable
        ``count_evaluations(job) -> int``: model evaluations the job will need (the
        server's ``DAMPEROPT_MAX_EVALUATIONS`` is checked against it).
    run : callable
        ``run(job, out_dir, progress=..., n_jobs=..., backend=..., scheduler=...)``:
        run the job, writing its files into ``out_dir``; returns the result document
        (a mapping or a pydantic model). The service writes ``result.json`` from it.
    failures : tuple of exception types
        What ``run`` raises when the job itself has no answer (e.g. no feasible
        setting): reported as ``error.code = "job_failed"`` rather than ``"error"``.
    entry_point : str or None
        ``"package.module:attribute"`` this runner was loaded from (set by
        :func:`load_runner`); needed to run it in a worker's child process.
    check_cost : callable or None
        ``check_cost(job, limits) -> cost``: the job's cost checked against ``limits``
        (a mapping: ``max_evaluations``, ``max_simulation_steps``, ``max_road_samples``,
        ``max_total_steps``, ``max_batch_bytes``); raises
        :class:`~damperopt.errors.InputError` naming the field that drives the cost and
        the limit. Without it only the evaluation count is checked.
    """

    parse: Callable[..., Any]
    spec_hash: Callable[[Any], str]
    count_evaluations: Callable[[Any], int]
    run: RunFn
    failures: tuple[type[Exception], ...] = ()
    entry_point: str | None = None
    check_cost: Callable[[Any, Mapping[str, float]], Any] | None = None


def load_runner(entry_point: str) -> JobRunner:
    """The :class:`JobRunner` at ``entry_point`` (``"package.module:attribute"``).

    Raises
    ------
    InputError
        If ``entry_point`` is malformed, cannot be imported, or is not a JobRunner.
    """
    if not isinstance(entry_point, str) or not _ENTRY_POINT.fullmatch(entry_point):
        raise InputError(f"job runner = {entry_point!r}: must be an entry point 'package.module:attribute'",
                         field="runner")
    module_name, attr = entry_point.split(":")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise InputError(f"job runner = {entry_point!r}: cannot import {module_name}: {exc}", field="runner") from None
    runner = getattr(module, attr, None)
    if not isinstance(runner, JobRunner):
        raise InputError(f"job runner = {entry_point!r}: {attr} is {type(runner).__name__}, must be a JobRunner",
                         field="runner")
    return dataclasses.replace(runner, entry_point=entry_point)


def default_runner() -> JobRunner:
    """The optimiser's runner (imports the optimiser)."""
    return load_runner(OPTIMIZER_RUNNER)
