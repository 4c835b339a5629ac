"""The pipeline's steps: the line helpers against closed forms, and run_job as exactly the
composition of the named steps."""

import numpy as np
import pytest

from damperopt.optimizer.evaluate import problems_for
from damperopt.optimizer.jobs import count_evaluations, parse_job
from damperopt.optimizer.pipeline import (ProblemResult, Progress, RunContext, collect, constraints, final_batch,
                                          interval_lines, refine, report, scenario_optima, search, windows)
from damperopt.optimizer.pipeline.intervals import interval, vertex
from damperopt.optimizer.pipeline.problems import binding_limits
from damperopt.optimizer.run import package_version, run_job


def test_interval_edges_of_a_parabola():
    """f = 1 + (x - 3)^2 within (1 + tol) of its minimum 1: |x - 3| <= sqrt(tol), edges interpolated
    linearly between grid points (error below h^2 / 4 = 2.5e-5 for h = 0.01)."""
    grid = np.arange(0.0, 6.0001, 0.01)
    f = 1 + (grid - 3) ** 2
    a, b = interval(grid, f, 3.0, 1.0, 0.04)
    assert a == pytest.approx(2.8, abs=2.5e-5) and b == pytest.approx(3.2, abs=2.5e-5)
    # the interval stops at the first point above the limit: a second valley is not joined
    f2 = np.where(grid > 4.5, 1 + (grid - 5.5) ** 2, f)
    assert interval(grid, f2, 3.0, 1.0, 0.04)[1] < 3.3


def test_vertex_of_a_parabola_and_its_fallbacks():
    grid = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    f = (grid - 2.3) ** 2
    ok = np.ones(5, bool)
    assert vertex(grid, f, ok, 2.0) == pytest.approx(2.3, abs=1e-12)  # exact for a quadratic
    assert vertex(grid, (grid - 0.1) ** 2, ok, 0.0) == 0.0              # best point at the end of the line
    assert vertex(grid, f, np.array([1, 1, 0, 1, 1], bool), 2.0) == 2.0  # next to an infeasible point
    # a non-quadratic valley: the vertex of the three points around the best, by the
    # equal-spacing formula x2 + h (y1 - y3) / (2 (y1 - 2 y2 + y3))
    y1, y2, y3 = 1.3**1.5, 0.3**1.5, 0.7**1.5
    expected = 2.0 + (y1 - y3) / (2 * (y1 - 2 * y2 + y3))
    assert vertex(grid, np.abs(grid - 2.3) ** 1.5, ok, 2.0) == pytest.approx(expected, rel=1e-12)
    assert 2.0 < expected < 2.3


def test_run_job_is_the_composition_of_the_steps(job_doc):
    doc = job_doc(search={"axles": ["front", "rear"], "grid": {"c": 6}})
    doc["scenarios"][0]["duration"] = 20.0
    job = parse_job(doc)
    seen = []
    ctx = RunContext.of(job, None, 1, "loky", Progress(lambda d, t, m: seen.append((d, t, m)), count_evaluations(job)))
    results = []
    for problem in problems_for(job):
        s = search(ctx, problem)
        o = scenario_optima(ctx, s)
        lines = interval_lines(ctx, s, o)
        o2 = refine(ctx, s, o, lines)
        w = windows(ctx, s, o2)
        assert set(w) == set(problem.axles)
        assert o2.scenario["straight"][1] <= o.scenario["straight"][1]  # refinement never makes it worse
        results.append(ProblemResult(s.label, s.info, problem.split(o2.weighted),
                                     {n: problem.split(x) for n, (x, _) in o2.scenario.items()}, lines.intervals,
                                     lines.lines, w, s.evaluator.nfev, binding_limits(s.evaluator)))
        ctx.progress.advance(s.evaluator.nfev)
    optima = collect(ctx, results)
    final = final_batch(ctx, optima)
    by_steps = report(ctx, optima, final, constraints(ctx, optima, final), package_version(), 0.0).result.to_document()
    direct = run_job(job, None, plots=False)
    for r in (by_steps, direct):
        r.pop("elapsed_s")
    assert by_steps == direct
    done = [d for d, _, _ in seen]
    assert done == sorted(done) and max(done) <= count_evaluations(job)
