"""Adjustment windows: the envelope of per-scenario optima, shrunk to the feasible part.

The URE05e study's method [1]_, made exact (docs/jobs.md):

1. every objective scenario s has its own constrained optimum p*_s;
2. the window of each searched parameter is the envelope [min_s p*_s, max_s p*_s];
3. the window is shrunk where a constraint makes part of it infeasible: along each
   parameter, with the others at the anchor (the weighted optimum, clipped into the
   envelope), the window keeps the contiguous feasible run of a fine grid that
   contains the anchor, each cut edge moved from the last feasible grid point onto
   the limit's boundary (optimizer.pipeline.boundary);
4. the low- and high-speed coefficient ranges come from the window's corners:
   rebound = c (1 + e_d), compression = c (1 - e_d); both are bilinear in (c, e_d), so
   their extremes over the box are at its corners. Damping ratios divide by the
   corner's C_crit at the damper.

In the study: c in [3000, 4000] and e_d in [0.2, 0.6] give rebound 3600-6400 and
compression 1200-3200 N s/m; with C_crit = 4131 N s/m, ratios 0.87-1.55 and 0.29-0.77.

References
----------
.. [1] S. van Rijk, *Optimization of the Damper Settings of the URE05e*, TU
   Eindhoven, 2010, chapter 4.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

import numpy as np

from damperopt.errors import InputError

__all__ = ["Interval", "AxleWindow", "envelope", "shrink_to_feasible", "coefficient_ranges",
           "damping_ratio_ranges", "box_corners", "bound_side", "mark_search_bounds", "BOUND_TOLERANCE"]

#: A value within this share of its search span of a search bound sits on it.
BOUND_TOLERANCE = 1e-3

Interval = tuple[float, float]


@dataclass(frozen=True)
class AxleWindow:
    """The window of one axle's searched parameters.

    Attributes
    ----------
    params : dict
        Parameter name -> (low, high) in its own unit (c and c_high [N s/m], e_d [-], knee [m/s]).
    bound_by : dict
        Parameter name -> [scenario setting the low bound, scenario setting the high bound];
        a constraint scenario appears where it shrank the bound.
    """

    params: dict[str, Interval]
    bound_by: dict[str, list[str]] = field(default_factory=dict)


def envelope(optima: Mapping[str, Mapping[str, float]]) -> AxleWindow:
    """Envelope of per-scenario optima of one axle.

    Parameters
    ----------
    optima : mapping
        Scenario name -> {parameter: optimum value}.

    Returns
    -------
    AxleWindow
        [min, max] of each parameter over the scenarios, and which scenario sets each end.
    """
    if not optima:
        raise InputError("windows: at least one objective scenario optimum is needed")
    names = sorted({p for opt in optima.values() for p in opt})
    params, bound_by = {}, {}
    for p in names:
        vals = {s: float(opt[p]) for s, opt in optima.items() if p in opt}
        lo_s = min(vals, key=vals.__getitem__)
        hi_s = max(vals, key=vals.__getitem__)
        params[p] = (vals[lo_s], vals[hi_s])
        bound_by[p] = [lo_s, hi_s]
    return AxleWindow(params, bound_by)


def shrink_to_feasible(
    window: AxleWindow,
    anchor: Mapping[str, float],
    feasible: Callable[[Sequence[Mapping[str, float]]], Sequence[tuple[bool, str | None]]],
    points: int = 41,
    edge: Callable[[Mapping[str, float], Mapping[str, float], str], float] | None = None,
) -> AxleWindow:
    """Shrink a window to the feasible run around the anchor, parameter by parameter.

    Parameters
    ----------
    window : AxleWindow
        The envelope.
    anchor : mapping
        The weighted optimum {parameter: value}; clipped into the window.
    feasible : callable
        Takes a list of parameter dicts and returns, for each, (feasible, name of the
        first violated constraint scenario or None). Called once per parameter with a
        batch of ``points`` candidates.
    points : int
        Grid points per parameter across its window.
    edge : callable, optional
        ``edge(feasible_candidate, infeasible_candidate, parameter) -> value``: where,
        between the last feasible grid point and the next, the limit's boundary lies
        (a feasible value); without it the edge is the last feasible grid point.

    Returns
    -------
    AxleWindow
        Each interval is the contiguous feasible stretch of the grid containing the
        anchor (each cut edge moved onto the boundary by ``edge``); where a bound moved,
        ``bound_by`` names the constraint that moved it. If the anchor itself is infeasible the parameter's interval collapses to
        it and ``bound_by`` names the violated constraint.
    """
    base = {p: float(np.clip(anchor.get(p, (lo + hi) / 2), lo, hi)) for p, (lo, hi) in window.params.items()}
    params = dict(window.params)
    bound_by = {p: list(v) for p, v in window.bound_by.items()}
    for p, (lo, hi) in window.params.items():
        if hi <= lo:
            continue
        grid = np.unique(np.concatenate([np.linspace(lo, hi, points), [base[p]]]))
        cands = [{**base, p: float(g)} for g in grid]
        res = list(feasible(cands))
        ok = np.array([r[0] for r in res], dtype=bool)
        i0 = int(np.searchsorted(grid, base[p]))
        if not ok[i0]:
            params[p] = (base[p], base[p])
            bound_by[p] = [res[i0][1] or "constraint", res[i0][1] or "constraint"]
            continue
        i_lo = i0
        while i_lo > 0 and ok[i_lo - 1]:
            i_lo -= 1
        i_hi = i0
        while i_hi < grid.size - 1 and ok[i_hi + 1]:
            i_hi += 1
        a, b = float(grid[i_lo]), float(grid[i_hi])
        if i_lo > 0:
            bound_by[p][0] = res[i_lo - 1][1] or "constraint"
            if edge is not None:
                a = float(edge(cands[i_lo], cands[i_lo - 1], p))
        if i_hi < grid.size - 1:
            bound_by[p][1] = res[i_hi + 1][1] or "constraint"
            if edge is not None:
                b = float(edge(cands[i_hi], cands[i_hi + 1], p))
        params[p] = (a, b)
    return AxleWindow(params, bound_by)


def bound_side(value: float, lo: float, hi: float, tol: float = BOUND_TOLERANCE) -> str | None:
    """``"low"`` or ``"high"`` when ``value`` sits on that search bound (within ``tol`` of the span),
    else None; a parameter not searched (``hi <= lo``) is on neither."""
    if not hi > lo:
        return None
    if value <= lo + tol * (hi - lo):
        return "low"
    if value >= hi - tol * (hi - lo):
        return "high"
    return None


def mark_search_bounds(window: AxleWindow, bounds: Mapping[str, Interval], label: str = "search_bound") -> AxleWindow:
    """``window`` with ``bound_by`` naming ``label`` at each edge that sits on its search bound
    (the search box, not a scenario or a constraint, decides it)."""
    bound_by = {p: list(v) for p, v in window.bound_by.items()}
    for p, (a, b) in window.params.items():
        if p not in bounds or p not in bound_by:
            continue
        lo, hi = bounds[p]
        if bound_side(a, lo, hi) is not None:  # a window collapsed onto the high bound: both ends
            bound_by[p][0] = label
        if bound_side(b, lo, hi) is not None:
            bound_by[p][1] = label
    return AxleWindow(dict(window.params), bound_by)


def box_corners(intervals: Mapping[str, Interval]) -> list[dict[str, float]]:
    """All 2^k corners of a box of parameter intervals (a degenerate interval counts once)."""
    keys = list(intervals)
    axes = [sorted({float(intervals[k][0]), float(intervals[k][1])}) for k in keys]
    return [dict(zip(keys, combo)) for combo in itertools.product(*axes)]


def coefficient_ranges(intervals: Mapping[str, Interval], fixed: Mapping[str, float]) -> dict[str, Interval]:
    """Low- and high-speed compression and rebound coefficient ranges of a dual-rate window [N s/m].

    Parameters
    ----------
    intervals : mapping
        Window intervals of the searched dual-rate parameters (any of c, e_d, c_high).
    fixed : mapping
        Values of the parameters not searched (taken from the vehicle file).

    Returns
    -------
    dict
        ``low_speed_compression`` = c (1 - e_d), ``low_speed_rebound`` = c (1 + e_d),
        ``high_speed_compression`` = ``high_speed_rebound`` = c_high, each as
        (min, max) over the window's corners.
    """
    corners = box_corners({k: intervals.get(k, (fixed[k], fixed[k])) for k in ("c", "e_d", "c_high")})
    comp = [c["c"] * (1 - c["e_d"]) for c in corners]
    reb = [c["c"] * (1 + c["e_d"]) for c in corners]
    high = [c["c_high"] for c in corners]
    return {
        "low_speed_compression": (min(comp), max(comp)),
        "low_speed_rebound": (min(reb), max(reb)),
        "high_speed_compression": (min(high), max(high)),
        "high_speed_rebound": (min(high), max(high)),
    }


def damping_ratio_ranges(ranges: Mapping[str, Interval], c_crit: float) -> dict[str, Interval]:
    """Damping ratios [-] of coefficient ranges, with C_crit at the damper [N s/m]."""
    if not c_crit > 0:
        raise InputError(f"c_crit = {c_crit!r}: must be > 0 N s/m")
    r = {k: (v[0] / c_crit, v[1] / c_crit) for k, v in ranges.items()}
    hs = (min(r["high_speed_compression"][0], r["high_speed_rebound"][0]),
          max(r["high_speed_compression"][1], r["high_speed_rebound"][1]))
    return {"low_speed_compression": r["low_speed_compression"], "low_speed_rebound": r["low_speed_rebound"],
            "high_speed": hs}
