"""Damper dyno data: reading, peak-point extraction, and fitting damper laws.

Two CSV forms, with a header, compression positive:

* peak points: ``velocity_m_s,force_N``;
* raw loops from a sinusoidal dyno: ``time_s,displacement_m,force_N``. The peak
  force–velocity point of every complete stroke (half cycle, in both directions) is
  extracted: each stroke between two displacement extrema is fitted with a sinusoid,
  whose amplitude times frequency is the peak velocity (reached at mid-stroke), and
  the force there is the value of a local quadratic fit of the force in time.

Headers may carry units in brackets or as a suffix (``Velocity (in/s)``,
``Force [lbf]``, ``velocity_mm_s``, ``displacement_mm``); values are converted to SI
through :mod:`damperopt.units`. The separator (``,``, ``;``, tab) and decimal commas
are detected. Magnitudes beyond what any damper dyno reaches (a velocity above
10 m/s) are refused with the likely unit slip named, unless explicitly allowed.

Fits: ``four_way`` and ``dual_rate`` by least squares (a grid over the knees with
the coefficients solved linearly, then a bounded ``scipy.optimize.least_squares``
polish of all parameters); ``table`` by a convex fit with cvxpy (force
non-decreasing in velocity, through the gas-force offset at zero, optionally
digressive above a knee). Every fit reports its RMS residual [N].

References
----------
.. [1] Ł. Kostrzewski, MSc thesis, Wrocław 2021, sec. 4.2 (dyno curves of a 4-way
   adjustable Öhlins TTX25, linearised per setting).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, Sequence

import numpy as np

from damperopt.models.dampers import DamperBatch, DamperSpec, DualRateDamper, FourWayDamper, TableDamper, damper_force
from damperopt.errors import InputError

__all__ = [
    "PEAK_COLUMNS", "LOOP_COLUMNS", "MIN_STROKES", "DynoData", "DamperFit",
    "PLAUSIBLE_MAX", "read_dyno", "extract_peak_points", "fit_four_way", "fit_dual_rate", "fit_table", "fit_damper",
    "FIT_MODELS",
]

PEAK_COLUMNS = ("velocity_m_s", "force_N")
LOOP_COLUMNS = ("time_s", "displacement_m", "force_N")

#: Minimum number of complete strokes required in each direction from a loop file.
MIN_STROKES = 3


@dataclass(frozen=True)
class DynoData:
    """Peak force–velocity points of a damper.

    Attributes
    ----------
    velocity : ndarray
        Damper velocity [m/s], compression positive.
    force : ndarray
        Force [N].
    form : {"peaks", "loops"}
        The file form they came from.
    strokes : int
        Complete strokes extracted (loops) or points read (peaks).
    source : str
    """

    velocity: np.ndarray
    force: np.ndarray
    form: str = "peaks"
    strokes: int = 0
    source: str = ""


@dataclass(frozen=True)
class DamperFit:
    """Result of a damper fit.

    Attributes
    ----------
    spec : DamperSpec
        The fitted law.
    rms_residual : float
        sqrt(mean((F_fit - F_data)^2)) [N].
    n_points : int
    model : str
    residuals : ndarray
        F_fit - F_data [N].
    """

    spec: DamperSpec
    rms_residual: float
    n_points: int
    model: str
    residuals: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))


# ---------------------------------------------------------------------------
# reading
# ---------------------------------------------------------------------------

#: Header names recognised for each quantity (lower case, before any unit).
_NAMES: dict[str, tuple[str, ...]] = {
    "velocity": ("velocity", "vel", "speed", "peak velocity", "peak_velocity", "damper velocity",
                 "shaft velocity", "v"),
    "force": ("force", "peak force", "peak_force", "damper force", "load", "f"),
    "time": ("time", "t"),
    "length": ("displacement", "disp", "position", "stroke", "travel", "x"),
}
#: The SI kind of each column the fits need, by role.
_ROLE_KIND = {"velocity_m_s": "velocity", "force_N": "force", "time_s": "time", "displacement_m": "length"}
#: Largest plausible magnitude of each quantity in a damper-dyno file, SI [m/s, N, s, m].
PLAUSIBLE_MAX = {"velocity": 10.0, "force": 100e3, "length": 0.5}
_SUFFIX_UNITS = {"m", "mm", "cm", "in", "s", "ms", "n", "kn", "lbf", "kgf", "daN".lower()}


def _header_unit(header: str) -> tuple[str, str | None]:
    """Name and unit of a dyno column header.

    ``Velocity (in/s)`` and ``Force [lbf]`` carry the unit in brackets;
    ``velocity_m_s``, ``velocity_mm_s`` and ``force_N`` carry it as a suffix.
    """
    from damperopt.units import split_header

    name, unit = split_header(header)
    if unit is not None:
        return name, unit
    parts = re.split(r"[_\s]+", header.strip())
    for i in range(1, len(parts)):
        tail = [t for t in parts[i:] if t]
        if tail and all(t.lower() in _SUFFIX_UNITS for t in tail):
            unit = "/".join(tail) if len(tail) > 1 else tail[0]
            unit = {"n": "N", "kn": "kN", "dan": "daN"}.get(unit.lower(), unit)
            return " ".join(parts[:i]).lower(), unit
    return name, None


def _read_frame(p: Path):
    """The CSV as a DataFrame: separator sniffed (``,``, ``;``, tab), decimal commas."""
    import csv

    import pandas as pd

    text = p.read_text(encoding="utf-8-sig", errors="strict")
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise InputError(f"{p}: empty file (need a header row and data rows)")
    try:
        sep = csv.Sniffer().sniff("\n".join(lines[:20]), delimiters=",;\t").delimiter
    except csv.Error:
        sep = ","
    body = "\n".join(lines[1:])
    decimal = "," if sep in ";\t" and re.search(r"\d,\d", body) else "."
    return pd.read_csv(p, comment="#", sep=sep, decimal=decimal, skipinitialspace=True, encoding="utf-8-sig")


def read_dyno(path: str | Path, min_strokes: int = MIN_STROKES, allow_implausible: bool = False) -> DynoData:
    """Read a dyno CSV in either form (see the module docstring).

    Headers may carry their unit (``velocity_m_s``, ``Velocity (in/s)``,
    ``Force [lbf]``, ``displacement_mm``); values are converted to SI. The
    separator (``,``, ``;`` or tab) is detected, and so are decimal commas.
    A header without a unit is taken as SI.

    Parameters
    ----------
    path : str or Path
    min_strokes : int, default 3
        Complete strokes needed in each direction from a loop file.
    allow_implausible : bool, default False
        Accept values beyond :data:`PLAUSIBLE_MAX` (a velocity above 10 m/s is
        almost always mm/s written under an m/s header).

    Raises
    ------
    InputError
        Missing file, missing columns (the message lists both accepted headers), an
        unknown unit, non-numeric values, implausible magnitudes (with the likely
        unit slip), or too few strokes.
    """
    import pandas as pd

    p = Path(path)
    if not p.is_file():
        raise InputError(f"{p}: file not found")
    try:
        frame = _read_frame(p)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise InputError(f"{p}: not a readable CSV file: {exc}") from None
    cols = [str(c).strip() for c in frame.columns]
    frame.columns = cols
    roles: dict[str, tuple[str, str | None]] = {}
    for c in cols:
        name, unit = _header_unit(c)
        for kind, names in _NAMES.items():
            role = next(r for r, k in _ROLE_KIND.items() if k == kind)
            if name in names and role not in roles:
                roles[role] = (c, unit)
    if set(LOOP_COLUMNS) <= set(roles):
        form, needed = "loops", LOOP_COLUMNS
    elif set(PEAK_COLUMNS) <= set(roles):
        form, needed = "peaks", PEAK_COLUMNS
    else:
        missing_peaks = [c for c in PEAK_COLUMNS if c not in roles]
        missing_loops = [c for c in LOOP_COLUMNS if c not in roles]
        raise InputError(
            f"{p}: missing columns: need {','.join(PEAK_COLUMNS)} (peak points; missing "
            f"{', '.join(missing_peaks)}) or {','.join(LOOP_COLUMNS)} (raw loops; missing "
            f"{', '.join(missing_loops)}); found {','.join(cols)} (headers may carry units: "
            "'Velocity (in/s)', 'force_lbf')")
    from damperopt.units import unit_factor

    data = {}
    for role in needed:
        c, unit = roles[role]
        kind = _ROLE_KIND[role]
        factor = unit_factor(unit, kind, f"{p}: column {c!r}") if unit else 1.0
        values = pd.to_numeric(frame[c], errors="coerce").to_numpy(float)
        bad = ~np.isfinite(values)
        if bad.any():
            row = int(np.argmax(bad)) + 2
            raise InputError(f"{p}: column {c}, line {row}: value {frame[c].iloc[row - 2]!r} is not a finite number",
                             field=c)
        values = values * factor
        peak = float(np.max(np.abs(values))) if values.size else 0.0
        limit = PLAUSIBLE_MAX.get(kind)
        if limit is not None and peak > limit and not allow_implausible:
            si = {"velocity": "m/s", "force": "N", "length": "m"}[kind]
            hint = {"velocity": f"did you mean mm/s? {peak:g} mm/s = {peak / 1000:g} m/s; write the header as "
                                f"'velocity_mm_s' or 'Velocity (mm/s)'",
                    "force": "is the column in another unit? give it in the header, e.g. 'Force (lbf)'",
                    "length": f"did you mean mm? {peak:g} mm = {peak / 1000:g} m; write the header as "
                              f"'displacement_mm'"}[kind]
            raise InputError(f"{p}: column {c}: largest |value| {peak:g} {si} is beyond the {limit:g} {si} "
                             f"any damper dyno reaches: {hint} (allow_implausible overrides)", field=c)
        data[role] = values
    try:
        if form == "peaks":
            v, f = data["velocity_m_s"], data["force_N"]
            if v.size < 4:
                raise InputError(f"{v.size} points: need at least 4 peak points")
            return DynoData(v, f, "peaks", int(v.size), str(p))
        v, f, n = extract_peak_points(data["time_s"], data["displacement_m"], data["force_N"], min_strokes)
        return DynoData(v, f, "loops", n, str(p))
    except InputError as exc:
        raise InputError(f"{p}: {exc}", field=exc.field) from None


def _moving_average(x: np.ndarray, n: int) -> np.ndarray:
    if n <= 1:
        return x
    kernel = np.ones(n) / n
    pad = np.pad(x, (n // 2, n - 1 - n // 2), mode="edge")
    return np.convolve(pad, kernel, mode="valid")


def extract_peak_points(time, displacement, force, min_strokes: int = MIN_STROKES,
                        prominence: float = 0.1) -> tuple[np.ndarray, np.ndarray, int]:
    """Peak force–velocity points of a sinusoidal dyno record, stroke by stroke.

    Parameters
    ----------
    time : array_like
        [s], strictly increasing.
    displacement : array_like
        Damper displacement [m], compression positive.
    force : array_like
        [N], compression positive.
    min_strokes : int, default 3
        Complete strokes required in each direction.
    prominence : float, default 0.1
        Displacement extrema are those whose prominence exceeds this fraction of the
        total displacement range (strokes smaller than that are not detected).

    Returns
    -------
    velocity, force : ndarray
        One point per complete stroke [m/s], [N]; compression strokes positive.
    strokes : int
        Number of complete strokes.

    Notes
    -----
    A stroke runs between two successive extrema (times :math:`t_a, t_b`). It is
    fitted by :math:`x = a + b\\cos\\omega(t - t_m) + c\\sin\\omega(t - t_m)` with
    :math:`\\omega` refined from :math:`\\pi/(t_b - t_a)` by nonlinear least squares;
    the peak speed is :math:`\\omega\\sqrt{b^2 + c^2}` at the phase where the fitted
    velocity peaks, and the force there is the value at that instant of a quadratic
    fitted to the force over ±10 % of the stroke duration. Partial strokes at the
    ends of the record are dropped.
    """
    from scipy.optimize import least_squares
    from scipy.signal import find_peaks

    t = np.asarray(time, float)
    x = np.asarray(displacement, float)
    f = np.asarray(force, float)
    if t.size < 20:
        raise InputError(f"{t.size} rows: too few samples for raw loops (need whole cycles)")
    if np.any(np.diff(t) <= 0):
        i = int(np.argmax(np.diff(t) <= 0))
        raise InputError(f"time_s must be strictly increasing (row {i + 2})", field="time_s")
    span = float(x.max() - x.min())
    if span <= 0:
        raise InputError("displacement_m is constant: no strokes", field="displacement_m")
    xs = _moving_average(x, 5)
    hi, _ = find_peaks(xs, prominence=prominence * span)
    lo, _ = find_peaks(-xs, prominence=prominence * span)
    ext = sorted([(i, 1) for i in hi] + [(i, -1) for i in lo])
    # keep alternating extrema (max, min, max, ...): of repeated kinds keep the extreme one
    alt: list[tuple[int, int]] = []
    for i, kind in ext:
        if alt and alt[-1][1] == kind:
            j = alt[-1][0]
            if (kind == 1 and xs[i] > xs[j]) or (kind == -1 and xs[i] < xs[j]):
                alt[-1] = (i, kind)
        else:
            alt.append((i, kind))
    vel, frc = [], []
    for (ia, ka), (ib, _) in zip(alt[:-1], alt[1:]):
        direction = 1.0 if ka == -1 else -1.0  # from a minimum upwards = compression
        sl = slice(ia, ib + 1)
        ts, xseg, fseg = t[sl], x[sl], f[sl]
        if ts.size < 8:
            continue
        tm = 0.5 * (ts[0] + ts[-1])
        w0 = np.pi / (ts[-1] - ts[0])

        def resid(p):
            a, b, c, w = p
            ph = w * (ts - tm)
            return a + b * np.cos(ph) + c * np.sin(ph) - xseg

        amp = 0.5 * (xseg[-1] - xseg[0])
        sol = least_squares(resid, [xseg.mean(), 0.0, amp, w0], x_scale=[span, span, span, w0])
        a, b, c, w = sol.x
        r = float(np.hypot(b, c))
        phi = float(np.arctan2(c, b))
        cands = (phi + np.array([-0.5, 0.5]) * np.pi) / w
        cands = np.concatenate([cands, cands + 2 * np.pi / w, cands - 2 * np.pi / w])
        tp = tm + cands[np.argmin(np.abs(cands))]
        half = ts[-1] - ts[0]
        win = np.abs(ts - tp) <= 0.1 * half
        if win.sum() >= 5:
            coef = np.polyfit(ts[win] - tp, fseg[win], 2)
            fp = float(coef[-1])
        else:
            fp = float(np.interp(tp, ts, fseg))
        vel.append(direction * r * abs(w))
        frc.append(fp)
    vel_a = np.asarray(vel)
    n_c = int(np.sum(vel_a > 0))
    n_r = int(np.sum(vel_a < 0))
    if n_c < min_strokes or n_r < min_strokes:
        raise InputError(
            f"too few cycles: found {n_c} complete compression and {n_r} complete rebound strokes; "
            f"need at least {min_strokes} of each")
    return vel_a, np.asarray(frc), int(vel_a.size)


# ---------------------------------------------------------------------------
# least-squares fits
# ---------------------------------------------------------------------------

def _check_points(velocity, force) -> tuple[np.ndarray, np.ndarray]:
    v = np.asarray(velocity, float).ravel()
    f = np.asarray(force, float).ravel()
    if v.shape != f.shape:
        raise InputError(f"velocity has {v.size} points and force {f.size}: must be equal")
    if not (np.all(np.isfinite(v)) and np.all(np.isfinite(f))):
        raise InputError("dyno points must be finite numbers")
    if np.sum(v > 0) < 2 or np.sum(v < 0) < 2:
        raise InputError(
            f"dyno points: {int(np.sum(v > 0))} in compression and {int(np.sum(v < 0))} in rebound; "
            "need at least 2 in each direction")
    return v, f


def _side_basis(x: np.ndarray, knee: float, n: float) -> tuple[np.ndarray, np.ndarray]:
    """Low- and high-speed basis of one direction at |v| = x (force per unit coefficient)."""
    if knee <= 0:
        return np.zeros_like(x), x
    m = np.minimum(x, knee)
    return knee * (m / knee) ** n, x - m


def _four_way_force(v, p, n):
    lc, lr, hc, hr, kc, kr, g = p
    batch = DamperBatch(
        low_speed_compression=[lc], low_speed_rebound=[lr], high_speed_compression=[hc],
        high_speed_rebound=[hr], knee_compression=[kc], knee_rebound=[kr], progressivity=[n],
        friction=[0.0], gas_force=[g], friction_velocity=[1.0])
    return batch.force(v[None, :])[0]


def _design(v, kc, kr, n, shared_high, fit_gas):
    """Linear design matrix for fixed knees: columns lc, lr, hc, hr (or h), g."""
    p = np.maximum(v, 0.0)
    r = np.maximum(-v, 0.0)
    lc, hc = _side_basis(p, kc, n)
    lr, hr = _side_basis(r, kr, n)
    cols = [lc, -lr] + ([hc - hr] if shared_high else [hc, -hr])
    if fit_gas:
        cols.append(np.ones_like(v))
    return np.column_stack(cols)


def _nnls_fit(a, y):
    from scipy.optimize import lsq_linear

    lb = np.zeros(a.shape[1])
    sol = lsq_linear(a, y, bounds=(lb, np.full(a.shape[1], np.inf)), method="bvls")
    return sol.x, float(np.sum((a @ sol.x - y) ** 2))


def _knee_grid(x: np.ndarray, n_grid: int) -> np.ndarray:
    x = np.sort(x[x > 0])
    inner = np.quantile(x, np.linspace(0.05, 0.8, n_grid)) if x.size else np.zeros(0)
    return np.unique(np.concatenate([[0.0], inner]))


def fit_four_way(velocity, force, progressivity: float = 1.0, fit_gas_force: bool = True,
                 n_grid: int = 30) -> DamperFit:
    """Least-squares four-way law through dyno peak points.

    Parameters
    ----------
    velocity, force : array_like
        Peak points [m/s], [N], compression positive.
    progressivity : float, default 1
        Fixed low-speed exponent.
    fit_gas_force : bool, default True
        Fit a constant (non-negative) offset as ``gas_force``; otherwise 0.
    n_grid : int
        Knee candidates per direction in the initial grid.

    Returns
    -------
    DamperFit

    Notes
    -----
    For fixed knees the force is linear in the coefficients and the offset, solved by
    bounded linear least squares (coefficients >= 0) on a grid of knees (quantiles
    of the measured speeds); the best grid point starts a bounded
    ``scipy.optimize.least_squares`` polish of all seven parameters. Friction is not
    fitted (it is not separable from the low-speed slope with peak data).
    """
    from scipy.optimize import least_squares

    v, f = _check_points(velocity, force)
    best = None
    for kc in _knee_grid(v, n_grid):
        for kr in _knee_grid(-v, n_grid):
            coef, sse = _nnls_fit(_design(v, kc, kr, progressivity, False, fit_gas_force), f)
            if best is None or sse < best[0]:
                best = (sse, kc, kr, coef)
    _, kc, kr, coef = best
    g = coef[4] if fit_gas_force else 0.0
    p0 = np.array([coef[0], coef[1], coef[2], coef[3], kc, kr, g])
    vmax = float(np.max(np.abs(v)))
    lb = np.zeros(7)
    ub = np.array([np.inf, np.inf, np.inf, np.inf, vmax, vmax, np.inf if fit_gas_force else 1e-12])
    p0 = np.clip(p0, lb, ub - 1e-15)
    scale = np.maximum(np.abs(p0), [1.0, 1.0, 1.0, 1.0, 1e-3, 1e-3, 1.0])
    sol = least_squares(lambda p: _four_way_force(v, p, progressivity) - f, p0, bounds=(lb, ub), x_scale=scale)
    p = sol.x if np.sum(sol.fun ** 2) <= best[0] else p0
    lc, lr, hc, hr, kc, kr, g = (float(a) for a in p)
    spec = FourWayDamper(low_speed_compression=lc, low_speed_rebound=lr, high_speed_compression=hc,
                         high_speed_rebound=hr, knee_compression=kc, knee_rebound=kr,
                         progressivity=progressivity, gas_force=max(g, 0.0) if fit_gas_force else 0.0)
    return _result(spec, v, f, "four_way")


def fit_dual_rate(velocity, force, progressivity: float = 1.0, fit_gas_force: bool = True,
                  n_grid: int = 40) -> DamperFit:
    """Least-squares dual-rate law through dyno peak points (one knee, one high-speed slope).

    Parameters and method as :func:`fit_four_way`, with the knee and the high-speed
    slope shared by both directions; ``c = (c_lc + c_lr)/2``, ``e_d = (c_lr -
    c_lc)/(c_lr + c_lc)``.
    """
    from scipy.optimize import least_squares

    v, f = _check_points(velocity, force)
    best = None
    for k in _knee_grid(np.abs(v), n_grid):
        coef, sse = _nnls_fit(_design(v, k, k, progressivity, True, fit_gas_force), f)
        if best is None or sse < best[0]:
            best = (sse, k, coef)
    _, k, coef = best
    g = coef[3] if fit_gas_force else 0.0
    p0 = np.array([coef[0], coef[1], coef[2], k, g])
    vmax = float(np.max(np.abs(v)))
    lb = np.zeros(5)
    ub = np.array([np.inf, np.inf, np.inf, vmax, np.inf if fit_gas_force else 1e-12])
    p0 = np.clip(p0, lb, ub - 1e-15)
    scale = np.maximum(np.abs(p0), [1.0, 1.0, 1.0, 1e-3, 1.0])

    def resid(q):
        lc, lr, h, kk, gg = q
        return _four_way_force(v, (lc, lr, h, h, kk, kk, gg), progressivity) - f

    sol = least_squares(resid, p0, bounds=(lb, ub), x_scale=scale)
    lc, lr, h, k, g = (float(a) for a in (sol.x if np.sum(sol.fun ** 2) <= best[0] else p0))
    total = lc + lr
    if total <= 0:
        raise InputError("dyno points: the fitted low-speed coefficients are both 0; no dual_rate law fits")
    spec = DualRateDamper(c=total / 2, e_d=(lr - lc) / total, knee=k, c_high=h, progressivity=progressivity,
                          gas_force=max(g, 0.0) if fit_gas_force else 0.0)
    return _result(spec, v, f, "dual_rate")


def _result(spec: DamperSpec, v, f, model: str) -> DamperFit:
    res = damper_force(spec, v) - f
    return DamperFit(spec, float(np.sqrt(np.mean(res ** 2))), int(v.size), model, res)


# ---------------------------------------------------------------------------
# convex table fit
# ---------------------------------------------------------------------------

def _interp_matrix(v: np.ndarray, knots: np.ndarray) -> np.ndarray:
    """Rows of linear-interpolation weights (last-slope extrapolation) of ``v`` on ``knots``."""
    m = knots.size
    j = np.clip(np.searchsorted(knots, v, side="right") - 1, 0, m - 2)
    w = (v - knots[j]) / (knots[j + 1] - knots[j])
    a = np.zeros((v.size, m))
    a[np.arange(v.size), j] = 1 - w
    a[np.arange(v.size), j + 1] = w
    return a


def fit_table(velocity, force, knots: Sequence[float] | None = None, n_knots: int = 8,
              gas_force: float | None = 0.0, digressive_above: float | None = None,
              solver: str = "CLARABEL") -> DamperFit:
    """Constrained convex fit of a ``table`` law (cvxpy).

    Parameters
    ----------
    velocity, force : array_like
        Peak points [m/s], [N].
    knots : array_like, optional
        Table velocities [m/s]; default 0 and ``n_knots`` quantiles of the measured
        speeds in each direction (the extreme speeds included).
    gas_force : float or None, default 0
        Force at zero velocity [N]; ``None`` fits it (>= 0).
    digressive_above : float, optional
        Knee [m/s] above which (and below minus which) the slope may not increase
        with speed (a digressive high-speed range).
    solver : str
        A cvxpy solver (``CLARABEL``, ``OSQP``, ``SCS``).

    Returns
    -------
    DamperFit
        A :class:`TableDamper` with the offset as ``gas_force`` and the table forces
        relative to it (so its points pass through 0 at 0).

    Notes
    -----
    minimise :math:`\\|A f - F\\|^2` over the knot forces ``f`` subject to
    :math:`f_{j+1} \\ge f_j`, :math:`f(0) = g` and, for digressive ranges,
    :math:`s_{j+1} \\le s_j` for segments above the knee (and the mirror condition
    below minus the knee), where ``A`` interpolates linearly between the knots.
    A quadratic programme, so the optimum is global and monotone whatever the data.
    """
    import cvxpy as cp

    v, f = _check_points(velocity, force)
    if knots is None:
        pos = np.quantile(v[v > 0], np.linspace(0, 1, n_knots + 1)[1:])
        neg = -np.quantile(-v[v < 0], np.linspace(0, 1, n_knots + 1)[1:])
        knots_a = np.unique(np.concatenate([neg, [0.0], pos]))
    else:
        knots_a = np.unique(np.asarray(knots, float))
        if 0.0 not in knots_a:
            knots_a = np.unique(np.concatenate([knots_a, [0.0]]))
    if knots_a.size < 3:
        raise InputError(f"knots: need at least 3 distinct table velocities, got {knots_a.size}")
    if solver not in cp.installed_solvers():
        raise InputError(f"solver = {solver!r}: not installed; installed: {', '.join(cp.installed_solvers())}")
    a = _interp_matrix(v, knots_a)
    x = cp.Variable(knots_a.size)
    i0 = int(np.flatnonzero(knots_a == 0.0)[0])
    scale = float(np.max(np.abs(f))) or 1.0
    cons = [cp.diff(x) >= 0]
    if gas_force is None:
        g = cp.Variable()
        cons += [x[i0] == g, g >= 0]
    else:
        if gas_force < 0:
            raise InputError(f"gas_force = {gas_force!r}: must be >= 0 [N]", field="gas_force")
        cons.append(x[i0] == gas_force / scale)
    if digressive_above is not None:
        if digressive_above < 0:
            raise InputError(f"digressive_above = {digressive_above!r}: must be >= 0 [m/s]",
                             field="digressive_above")
        h = np.diff(knots_a)
        slopes = cp.multiply(cp.diff(x), 1.0 / h)
        for j in range(knots_a.size - 2):
            # segment j spans knots j..j+1, segment j+1 spans j+1..j+2; they meet at knot j+1
            if knots_a[j + 1] >= digressive_above:
                cons.append(slopes[j + 1] <= slopes[j])
            if knots_a[j + 1] <= -digressive_above:
                cons.append(slopes[j] <= slopes[j + 1])
    prob = cp.Problem(cp.Minimize(cp.sum_squares(a @ x - f / scale)), cons)
    try:
        prob.solve(solver=solver)
    except cp.error.SolverError as exc:
        raise RuntimeError(f"table fit: solver {solver} failed: {exc}") from None
    if prob.status not in ("optimal", "optimal_inaccurate") or x.value is None:
        raise RuntimeError(f"table fit: solver {solver} ended with status {prob.status}")
    vals = np.asarray(x.value, float) * scale
    g0 = float(vals[i0])
    rel = vals - g0  # solver tolerance only below: enforce exact monotonicity through 0 at 0
    rel[:i0] = np.minimum(rel[:i0], 0.0)
    rel[i0] = 0.0
    rel[i0 + 1:] = np.maximum(rel[i0 + 1:], 0.0)
    rel = np.maximum.accumulate(rel)
    spec = TableDamper(velocity=knots_a.tolist(), force=rel.tolist(), gas_force=max(g0, 0.0))
    return _result(spec, v, f, "table")


FIT_MODELS = {"four_way": fit_four_way, "dual_rate": fit_dual_rate, "table": fit_table}


def fit_damper(data: DynoData, model: Literal["four_way", "dual_rate", "table"], **kwargs) -> DamperFit:
    """Fit the named law to dyno data; unknown names raise InputError listing the known ones."""
    if model not in FIT_MODELS:
        raise InputError(f"model = {model!r}: unknown fit model; known: {', '.join(sorted(FIT_MODELS))}",
                         field="model")
    return FIT_MODELS[model](data.velocity, data.force, **kwargs)
