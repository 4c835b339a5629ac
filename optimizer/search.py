"""Search methods over damper parameters: a registry with one result type.

Every method minimises one target — the weighted objective or one scenario's
objective — over a box, through an :class:`Evaluator` that simulates batches of
parameter sets and remembers every evaluation (so per-scenario optima, intervals
and plots reuse what the search computed). Infeasible points (a constraint
scenario violated) never win: grid and surrogate discard them, ``scipy`` treats
the violation as a :class:`scipy.optimize.NonlinearConstraint`.

Methods (:data:`METHODS`; unknown names are rejected with the list):

``grid``
    Full-factorial grid, evaluated in batches.
``scipy``
    :func:`scipy.optimize.differential_evolution` (vectorised: a whole generation
    is one batch) with a local polish.
``surrogate``
    Convex quadratic surrogate fitted with cvxpy (Hessian constrained positive
    semidefinite) to a scrambled Sobol sample, minimised over the box, refitted on
    a shrinking trust box around its optimum, and checked by true evaluations.
``casadi``
    Gradient-based (IPOPT) on a CasADi graph of the same fixed-step
    discretisation with the smooth damper law (:mod:`optimizer.casadi_qc`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from scipy.optimize import OptimizeResult

from damperopt.errors import InputError

__all__ = ["Evaluation", "Evaluator", "SearchResult", "METHODS", "get_method", "grid_points"]


@dataclass(frozen=True)
class Evaluation:
    """Evaluations of a batch of parameter sets.

    Attributes
    ----------
    objectives : ndarray (batch, n_scenarios)
        Objective of each objective scenario [-] (e.g. mean fz_dlc).
    violation : ndarray (batch,)
        Sum of normalised constraint excesses, 0 where feasible [-].
    violated_by : list of (str or None)
        Name of the worst violated constraint scenario per set.
    limits : tuple of str
        Labels of the job's limits (optimizer.evaluate.limit_terms), the same for every batch of a job.
    excess : ndarray (batch, n_limits), optional
        Largest signed normalised excess of each limit (> 0: violated; NaN: not a number).
    """

    objectives: np.ndarray
    violation: np.ndarray
    violated_by: list
    limits: tuple = ()
    excess: np.ndarray | None = None


@dataclass
class Evaluator:
    """Memoising batch evaluator of a parameter box.

    Parameters
    ----------
    names : tuple of str
        Parameter names (``front.c``, ...).
    lower, upper : ndarray
        Box bounds.
    scenarios : tuple of str
        Objective scenario names (columns of the objectives).
    weights : ndarray
        Weights of the objective scenarios in the weighted objective.
    simulate : callable
        ``simulate(X) -> Evaluation`` for X of shape (batch, d).
    batch_size : int
        Largest batch handed to ``simulate`` at once.
    progress : callable, optional
        ``progress(done, message)`` after each batch.
    scales : ndarray, optional
        Each objective's normaliser in the weighted objective (default 1: the weighted
        mean of the objectives): weighted = sum_j w_j F_j / s_j / sum_j w_j.
    """

    names: tuple
    lower: np.ndarray
    upper: np.ndarray
    scenarios: tuple
    weights: np.ndarray
    simulate: Callable[[np.ndarray], Evaluation]
    batch_size: int = 256
    progress: Callable[[int, str], None] | None = None
    scales: np.ndarray | None = None
    limits: tuple = ()
    X: list = field(default_factory=list)
    E: list = field(default_factory=list)
    F: list = field(default_factory=list)
    V: list = field(default_factory=list)
    by: list = field(default_factory=list)
    _index: dict = field(default_factory=dict)

    @property
    def nfev(self) -> int:
        return len(self.X)

    def _key(self, x) -> tuple:
        scale = np.where(self.upper > self.lower, self.upper - self.lower, 1.0)
        return tuple(np.round((np.asarray(x) - self.lower) / scale, 9))

    def __call__(self, X) -> tuple[np.ndarray, np.ndarray, list]:
        """(objectives (n, S), violation (n,), violated_by) for rows of X, simulating only new rows."""
        X = np.atleast_2d(np.asarray(X, float))
        keys = [self._key(x) for x in X]
        new = []
        seen = set()
        for i, k in enumerate(keys):
            if k not in self._index and k not in seen:
                new.append(i)
                seen.add(k)
        for j in range(0, len(new), self.batch_size):
            rows = new[j:j + self.batch_size]
            ev = self.simulate(X[rows])
            if ev.limits:
                self.limits = tuple(ev.limits)
            exc = ev.excess if ev.excess is not None else np.zeros((len(rows), 0))
            for r, f, v, b, e in zip(rows, ev.objectives, ev.violation, ev.violated_by, exc):
                self._index[keys[r]] = len(self.X)
                self.X.append(X[r].copy())
                self.E.append(np.asarray(e, float))
                self.F.append(np.asarray(f, float))
                self.V.append(float(v))
                self.by.append(b)
            if self.progress:
                self.progress(self.nfev, f"{self.nfev} evaluations")
        idx = [self._index[k] for k in keys]
        return (np.array([self.F[i] for i in idx]), np.array([self.V[i] for i in idx]), [self.by[i] for i in idx])

    def weighted(self, F) -> np.ndarray:
        """The weighted objective of rows of objectives (normalised by :attr:`scales` when given)."""
        F = np.asarray(F, float)
        if self.scales is not None:
            F = F / self.scales
        return F @ self.weights / self.weights.sum()

    def excess(self, X) -> np.ndarray:
        """The signed excess of every limit (:attr:`limits`) at rows of X (simulating new rows), (n, n_limits)."""
        X = np.atleast_2d(np.asarray(X, float))
        self(X)
        idx = [self._index[self._key(x)] for x in X]
        return np.array([self.E[i] for i in idx]).reshape(len(idx), len(self.limits))

    def excess_history(self) -> np.ndarray:
        """The signed excess of every limit (:attr:`limits`) at every evaluated point, (n, n_limits)."""
        if not self.E:
            return np.zeros((0, len(self.limits)))
        return np.array(self.E)

    def target(self, which) -> Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]:
        """f(X) -> (value (n,), violation (n,)) for ``"weighted"`` or a scenario index."""
        def f(X):
            F, V, _ = self(X)
            val = self.weighted(F) if which == "weighted" else F[:, which]
            return val, V
        return f

    def history(self):
        """All evaluations so far: X (n, d), objectives (n, S), violation (n,), violated_by."""
        if not self.X:
            d = len(self.names)
            return np.zeros((0, d)), np.zeros((0, len(self.scenarios))), np.zeros(0), []
        return np.array(self.X), np.array(self.F), np.array(self.V), list(self.by)

    def best(self, which, feasible_only: bool = True):
        """Best evaluated point for a target: (x, value) or (None, nan) if none is feasible."""
        X, F, V, _ = self.history()
        if X.shape[0] == 0:
            return None, float("nan")
        val = self.weighted(F) if which == "weighted" else F[:, which]
        mask = V <= 0 if feasible_only else np.ones_like(V, bool)
        if not mask.any():
            return None, float("nan")
        i = np.flatnonzero(mask)[np.argmin(val[mask])]
        return X[i].copy(), float(val[i])


class SearchResult(OptimizeResult):
    """Result of a search: ``x``, ``fun``, ``success``, ``message``, ``nfev``, ``nit``, ``method``."""


def grid_points(lower, upper, counts) -> np.ndarray:
    """Full-factorial grid (n, d) with ``counts[i]`` points from lower[i] to upper[i]."""
    axes = [np.linspace(lo, hi, int(n)) if n > 1 else np.array([(lo + hi) / 2 if hi > lo else lo])
            for lo, hi, n in zip(lower, upper, counts)]
    mesh = np.meshgrid(*axes, indexing="ij")
    return np.stack([m.ravel() for m in mesh], axis=1)


def _grid(ev: Evaluator, which, options) -> SearchResult:
    X = grid_points(ev.lower, ev.upper, options["counts"])
    ev(X)
    x, fun = ev.best(which)
    if x is None:
        return SearchResult(x=None, fun=np.nan, success=False, nfev=ev.nfev, nit=1, method="grid",
                            message="no grid point satisfies the constraints")
    return SearchResult(x=x, fun=fun, success=True, nfev=ev.nfev, nit=1, method="grid",
                        message=f"best of {X.shape[0]} grid points")


def _scipy(ev: Evaluator, which, options) -> SearchResult:
    from scipy.optimize import Bounds, NonlinearConstraint, differential_evolution, minimize

    f = ev.target(which)
    active = ev.upper > ev.lower
    lo, hi = ev.lower[active], ev.upper[active]

    def full(Z):  # Z (k, n_active) -> X (k, d)
        Z = np.atleast_2d(Z)
        X = np.tile(ev.lower, (Z.shape[0], 1))
        X[:, active] = Z
        return X

    def obj(z):  # vectorised: z (n_active, S)
        z = np.asarray(z)
        return f(full(z.T if z.ndim == 2 else z[None, :]))[0]

    def viol(z):  # vectorised: (1, S)
        z = np.asarray(z)
        return f(full(z.T if z.ndim == 2 else z[None, :]))[1][None, :]

    seed = int(options.get("seed", 1))
    res = differential_evolution(
        obj, Bounds(lo, hi), constraints=(NonlinearConstraint(viol, -np.inf, 0.0),),
        vectorized=True, updating="deferred", popsize=int(options.get("popsize", 8)),
        maxiter=int(options.get("maxiter", 30)), tol=float(options.get("tol", 1e-4)), seed=seed, polish=False,
        init="sobol",
    )
    z0 = res.x
    # local polish (bounded, derivative-free: the time-domain objective is not smooth to rounding)
    loc = minimize(lambda z: float(obj(z)[0]) + 1e3 * float(viol(z)[0, 0]), z0, method="Powell",
                   bounds=list(zip(lo, hi)), options={"xtol": 1e-4, "ftol": 1e-7, "maxfev": int(options.get("polish_maxfev", 200))})
    x, fun = ev.best(which)
    ok = x is not None
    return SearchResult(x=x, fun=fun, success=ok, nfev=ev.nfev, nit=int(res.nit) + int(loc.nit), method="scipy",
                        message=("differential evolution + Powell polish" if ok else "no feasible point found"))


def _surrogate(ev: Evaluator, which, options) -> SearchResult:
    import cvxpy as cp
    from scipy.stats import qmc

    f = ev.target(which)
    active = np.flatnonzero(ev.upper > ev.lower)
    d = active.size
    lo, hi = ev.lower.copy(), ev.upper.copy()
    # at least twice the quadratic's coefficients, as a power of two (Sobol balance)
    n_sample = int(options.get("samples", 2 ** int(np.ceil(np.log2(max((d + 1) * (d + 2), 8))))))
    rounds = int(options.get("rounds", 3))
    seed = int(options.get("seed", 1))
    centre = None
    for r in range(rounds):
        sampler = qmc.Sobol(d, scramble=True, seed=seed + r)
        U = sampler.random(n_sample)
        X = np.tile(ev.lower, (n_sample, 1))
        X[:, active] = lo[active] + U * (hi[active] - lo[active])
        if centre is not None:
            X = np.vstack([X, centre])
        val, V = f(X)
        keep = V <= 0
        if keep.sum() < d + 2:
            keep = np.ones_like(keep)
        # fit val ~ 0.5 z^T H z + g^T z + c on normalised coordinates z in [-1, 1]
        mid, half = (lo[active] + hi[active]) / 2, (hi[active] - lo[active]) / 2
        Z = (X[keep][:, active] - mid) / half
        y = val[keep]
        ys = (y - y.mean()) / (y.std() + 1e-30)
        H = cp.Variable((d, d), PSD=True)
        g = cp.Variable(d)
        c0 = cp.Variable()
        quad = cp.hstack([0.5 * cp.quad_form(Z[i], H) for i in range(Z.shape[0])]) if d else 0
        pred = quad + Z @ g + c0
        cp.Problem(cp.Minimize(cp.sum_squares(pred - ys))).solve(solver=cp.CLARABEL)
        zv = cp.Variable(d)
        Hv = (H.value + H.value.T) / 2 + 1e-9 * np.eye(d)
        cp.Problem(cp.Minimize(0.5 * cp.quad_form(zv, cp.psd_wrap(Hv)) + g.value @ zv), [zv >= -1, zv <= 1]).solve(
            solver=cp.CLARABEL)
        x_star = ev.lower.copy()
        x_star[active] = mid + half * np.clip(zv.value, -1, 1)
        f(x_star[None, :])  # the true evaluation at the surrogate's optimum
        centre = x_star
        # shrink the box around the surrogate optimum for the next round
        span = (hi - lo) * 0.5
        lo = np.maximum(ev.lower, x_star - span / 2)
        hi = np.minimum(ev.upper, x_star + span / 2)
    x, fun = ev.best(which)
    ok = x is not None
    return SearchResult(x=x, fun=fun, success=ok, nfev=ev.nfev, nit=rounds, method="surrogate",
                        message=f"convex quadratic surrogate, {rounds} rounds of {n_sample} samples" if ok
                        else "no feasible point found")


def _casadi(ev: Evaluator, which, options) -> SearchResult:
    solver = options.get("casadi_solver")
    if solver is None:
        raise InputError("search.method = 'casadi': this job's model has no CasADi formulation; "
                         "casadi supports quarter-car straight-line jobs; use grid, scipy or surrogate")
    x, info = solver(which)
    f = ev.target(which)
    f(np.asarray(x)[None, :])  # the true (exact-law) evaluation at the gradient optimum
    best, fun = ev.best(which)
    ok = best is not None
    return SearchResult(x=best, fun=fun, success=ok, nfev=ev.nfev, nit=info.get("iterations", 0), method="casadi",
                        message=info.get("message", "IPOPT"), gradient_evaluations=info.get("gradient_evaluations"))


METHODS: dict[str, Callable] = {"grid": _grid, "scipy": _scipy, "surrogate": _surrogate, "casadi": _casadi}


def get_method(name: str) -> Callable:
    """The search method called ``name``; unknown names list the known ones."""
    if name not in METHODS:
        raise InputError(f"search.method = {name!r}: unknown method; allowed: {', '.join(METHODS)}",
                         field="search.method")
    return METHODS[name]
