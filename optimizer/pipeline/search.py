"""Step 1: the weighted optimum of one search problem, by the job's search method."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from damperopt.optimizer.evaluate import Problem, evaluator_json, make_simulate
from damperopt.optimizer.pipeline.context import JobFailed, RunContext
from damperopt.optimizer.result import SearchInfo
from damperopt.optimizer.search import Evaluator, get_method

__all__ = ["Searched", "search", "method_options", "normalisers"]


@dataclass(frozen=True)
class Searched:
    """A searched problem.

    Attributes
    ----------
    problem : Problem
    label : str
        ``front``, ``rear`` or ``front+rear``.
    evaluator : Evaluator
        The problem's evaluator: every later step of the problem evaluates through it
        (it remembers every point, so a point is simulated once).
    method : callable
        The search method, ``method(evaluator, objective, options)``.
    options : dict
        Its options.
    x : ndarray
        The weighted optimum.
    fun : float
        Its weighted objective [-].
    info : SearchInfo
        How the search ended (its evaluation count is taken right after the search).
    """

    problem: Problem
    label: str
    evaluator: Evaluator
    method: Callable
    options: dict
    x: np.ndarray
    fun: float
    info: SearchInfo


def method_options(ctx: RunContext, problem: Problem, scales: np.ndarray | None = None) -> dict:
    """The search method's options: the job's, the grid counts, the CasADi solver."""
    job = ctx.job
    opts = dict(job.search.options)
    opts["counts"] = [job.search.grid.get(p, 1) for p in (n.split(".", 1)[1] for n in problem.names)]
    if job.search.method == "casadi":
        from damperopt.optimizer.casadi_qc import casadi_solver

        opts["casadi_solver"] = casadi_solver(job, ctx.base, problem, scales)
    return opts


def normalisers(ctx: RunContext, problem: Problem) -> np.ndarray | None:
    """The terms' normalisers of a problem: each objective scenario's objective with the
    vehicle file's own dampers on the problem's wheels, when the job normalises
    (:meth:`RunContext.scales`); None otherwise (nothing simulated)."""
    if not ctx.normalise:
        return None
    ev, _ = evaluator_json(ctx.job, ctx.memory)([ctx.base], problem.axles)
    return ctx.scales(ev.objectives[0])


def search(ctx: RunContext, problem: Problem) -> Searched:
    """Search the weighted objective of ``problem``.

    Raises
    ------
    JobFailed
        No parameter set in the search box meets the constraints.
    """
    label = "+".join(problem.axles)
    scales = normalisers(ctx, problem)
    ev = Evaluator(problem.names, problem.lower, problem.upper, tuple(s.name for s in ctx.objectives), ctx.weights,
                   make_simulate(ctx.job, ctx.base, problem, ctx.n_jobs, ctx.backend, ctx.memory),
                   progress=ctx.progress.callback(label), scales=scales)
    method = get_method(ctx.job.search.method)
    opts = method_options(ctx, problem, scales)
    res = method(ev, "weighted", opts)
    info = SearchInfo(method=res.method, message=res.message, evaluations=ev.nfev,
                      gradient_evaluations=res.get("gradient_evaluations"))
    if res.x is None:
        raise JobFailed(f"{label}: no parameter set in the search box meets the constraints "
                        f"(e.g. {next((b for b in ev.history()[3] if b), 'a constraint')} is violated everywhere)")
    return Searched(problem, label, ev, method, opts, np.asarray(res.x), float(res.fun), info)
