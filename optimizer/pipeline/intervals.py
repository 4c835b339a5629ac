"""Step 3: 1-D lines through each scenario's optimum, the intervals within tolerance, the line vertices.

Along each searched parameter, with the others at a scenario's optimum, the
scenario's interval is the contiguous range where its objective stays within
``(1 + window.tolerance)`` of the optimum (edges interpolated linearly). Every
line of every scenario (and, for a grid search, of the weighted optimum) is
simulated in one batch.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Mapping

import numpy as np

from damperopt.optimizer.pipeline.context import RunContext
from damperopt.optimizer.pipeline.search import Searched
from damperopt.optimizer.search import Evaluator

if TYPE_CHECKING:
    from damperopt.optimizer.pipeline.optima import Optima

__all__ = ["Lines", "interval_lines", "line", "interval", "vertex"]


def line(ev: Evaluator, x0: np.ndarray, i: int, points: int) -> tuple[np.ndarray, np.ndarray]:
    """Rows sweeping coordinate i across its bounds through x0 (x0's own value included)."""
    grid = np.unique(np.concatenate([np.linspace(ev.lower[i], ev.upper[i], points), [x0[i]]]))
    X = np.tile(x0, (grid.size, 1))
    X[:, i] = grid
    return grid, X


def interval(grid, f, x_opt, f_opt, tol) -> tuple[float, float]:
    """Contiguous range around x_opt where f <= (1 + tol) f_opt, edges interpolated linearly."""
    limit = (1.0 + tol) * f_opt
    i0 = int(np.argmin(np.abs(grid - x_opt)))
    lo = i0
    while lo > 0 and f[lo - 1] <= limit:
        lo -= 1
    hi = i0
    while hi < grid.size - 1 and f[hi + 1] <= limit:
        hi += 1
    a = grid[lo]
    if lo > 0 and f[lo - 1] != f[lo]:
        a = grid[lo - 1] + (limit - f[lo - 1]) * (grid[lo] - grid[lo - 1]) / (f[lo] - f[lo - 1])
    b = grid[hi]
    if hi < grid.size - 1 and f[hi + 1] != f[hi]:
        b = grid[hi] + (limit - f[hi]) * (grid[hi + 1] - grid[hi]) / (f[hi + 1] - f[hi])
    return float(min(a, x_opt)), float(max(b, x_opt))


def vertex(grid, f, ok, x0) -> float:
    """Vertex of the parabola through the best feasible line point and its two neighbours.

    Falls back to ``x0`` at the ends of the line, next to an infeasible point, or where
    the three points are not convex.
    """
    f = np.where(ok, f, np.inf)
    k = int(np.argmin(f))
    if k == 0 or k == grid.size - 1 or not np.all(np.isfinite(f[k - 1:k + 2])):
        return float(x0)
    (x1, x2, x3), (y1, y2, y3) = grid[k - 1:k + 2], f[k - 1:k + 2]
    den = (x1 - x2) * (x1 - x3) * (x2 - x3)
    a = (x3 * (y2 - y1) + x2 * (y1 - y3) + x1 * (y3 - y2)) / den
    b = (x3**2 * (y1 - y2) + x2**2 * (y3 - y1) + x1**2 * (y2 - y3)) / den
    if not a > 0:
        return float(x0)
    return float(np.clip(-b / (2 * a), x1, x3))


@dataclass(frozen=True)
class Lines:
    """The interval lines of one problem.

    Attributes
    ----------
    lines : mapping
        ``axle.param`` -> scenario -> (grid, objective, feasible) lists, for the plots.
    intervals : mapping
        Scenario -> axle -> param -> (low, high).
    vertices : mapping
        Scenario -> its optimum with each coordinate moved to its line's parabola vertex.
    weighted_vertex : ndarray or None
        The same for the weighted optimum (grid search only).
    """

    lines: Mapping[str, Mapping[str, tuple[list, list, list]]]
    intervals: Mapping[str, Mapping[str, Mapping[str, tuple[float, float]]]]
    vertices: Mapping[str, np.ndarray]
    weighted_vertex: np.ndarray | None


def interval_lines(ctx: RunContext, s: Searched, optima: "Optima") -> Lines:
    """Simulate the lines through each scenario's optimum (and the weighted one's, for a grid)
    in one batch; give the intervals and the line vertices."""
    ev, problem, job = s.evaluator, s.problem, ctx.job
    points, tol, grid_search = job.window.points, job.window.tolerance, job.search.method == "grid"
    free = [i for i in range(len(problem.names)) if problem.upper[i] > problem.lower[i]]
    x_w = optima.weighted
    todo = []
    for j, sc in enumerate(ctx.objectives):
        x_s, _ = optima.scenario[sc.name]
        for i in free:
            todo.append((j, sc.name, i, *line(ev, x_s, i, points)))
    w_lines = [(i, *line(ev, x_w, i, points)) for i in free] if grid_search else []
    if todo or w_lines:
        ev(np.vstack([t[4] for t in todo] + [t[2] for t in w_lines]))
    lines: dict = {}
    intervals: dict = {sc.name: {} for sc in ctx.objectives}
    vertices = {sc.name: optima.scenario[sc.name][0].copy() for sc in ctx.objectives}
    for j, name, i, grid, X in todo:
        x_s, f_s = optima.scenario[name]
        F, V, _ = ev(X)
        param = problem.names[i]
        lines.setdefault(param, {})[name] = (grid.tolist(), F[:, j].tolist(), (V <= 0).tolist())
        a, p = param.split(".", 1)
        intervals[name].setdefault(a, {})[p] = interval(grid, F[:, j], x_s[i], f_s, tol)
        vertices[name][i] = vertex(grid, F[:, j], V <= 0, x_s[i])
    x_wr = None
    if grid_search:
        x_wr = x_w.copy()
        for i, grid, X in w_lines:
            F, V, _ = ev(X)
            x_wr[i] = vertex(grid, ev.weighted(F), V <= 0, x_w[i])
    return Lines(lines, intervals, vertices, x_wr)
