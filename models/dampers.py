"""Damper force–velocity laws: specs, exact and smooth forces, rates, batches.

Conventions (docs/vehicle-file.md)
-----------------------------
* Damper velocity ``v`` [m/s] is positive in **compression** (bump), negative in
  rebound. All parameters are given **at the damper shaft**.
* The dissipative force has the sign of its velocity: positive force resists
  compression, i.e. it pushes the two damper ends apart.
* ``gas_force`` [N] is the constant force of the gas spring that pushes the
  damper towards extension. Pushing the ends apart is the same direction as a
  compression-resisting force, so under this convention it enters as a constant
  **positive** offset ``F(0) = +gas_force``: it opposes compression (bump) and
  assists rebound motion. A compression-positive dyno reads it as the force at
  zero velocity. In static equilibrium it acts in parallel with the spring, so it
  carries part of the corner weight: the static spring compression at the damper is
  ``(W_damper - gas_force) / k`` where ``W_damper`` is the static load the
  suspension carries, expressed at the damper (``W_wheel * MR``). The ride models
  account for this; the damper law only supplies the offset.
* ``friction`` [N] is Coulomb friction, smoothed as ``friction * tanh(v / v_f)``
  with ``v_f = friction_velocity`` (default :data:`FRICTION_VELOCITY` = 5 mm/s):
  the friction force reaches 76 % of its value at ``v_f`` and 99.5 % at ``3 v_f``.

Laws (``model`` key)
--------------------
``linear``     ``F = c v``
``dual_rate``  rebound low-speed coefficient ``c (1 + e_d)``, compression
               ``c (1 - e_d)``, one ``knee`` and one high-speed slope ``c_high``
               for both directions, optional ``progressivity`` ``n``.
``four_way``   separate low/high-speed coefficients and knees per direction.
``table``      piecewise-linear in measured points, last slope beyond the ends.

``dual_rate`` and ``linear`` are special cases of ``four_way``; every piecewise
law with ``progressivity`` 1 is exactly a ``table`` (see :func:`to_table`).

References
----------
.. [1] S. van Rijk, "Optimization of the Damper Settings of the URE05e",
   TU Eindhoven, 2010, chapter 2 (dual-rate law, e_D, progressivity, knee).
.. [2] D. Nowlan, "Race Car Damping", Racecar Engineering (dual-rate dampers
   specified from damping ratios).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Any, Literal, Sequence, Union

import numpy as np
import pydantic
from pydantic import Field

from damperopt.errors import InputError
from damperopt.spec import Spec, parse
from damperopt.units import quantity

__all__ = [
    "FRICTION_VELOCITY",
    "DEFAULT_BLEND_WIDTH",
    "LinearDamper",
    "DualRateDamper",
    "FourWayDamper",
    "TableDamper",
    "DamperSpec",
    "DAMPER_MODELS",
    "parse_damper",
    "DamperBatch",
    "damper_force",
    "damping_rate",
    "smooth_damper_force",
    "smooth_error_bound",
    "to_four_way",
    "to_dual_rate",
    "to_table",
]

#: Default velocity scale of the tanh-smoothed Coulomb friction [m/s] (5 mm/s).
FRICTION_VELOCITY = 0.005

#: Default blending width of the smooth law at the knees [m/s] (5 mm/s).
DEFAULT_BLEND_WIDTH = 0.005

_LN2 = float(np.log(2.0))

# Quantities a user may write with a unit ("17 lbf s/in", "50 mm/s", "20 lbf"); SI numbers as before.
DampingQ = Annotated[float, quantity("damping"), Field(ge=0, allow_inf_nan=False)]
VelocityQ = Annotated[float, quantity("velocity"), Field(ge=0, allow_inf_nan=False)]
VelocityQPos = Annotated[float, quantity("velocity"), Field(gt=0, allow_inf_nan=False)]
ForceQ = Annotated[float, quantity("force"), Field(ge=0, allow_inf_nan=False)]


class _DamperBase(Spec):
    """Keys common to every damper law."""

    friction: ForceQ = 0.0
    """Coulomb friction force [N], smoothed over ``friction_velocity``."""
    gas_force: ForceQ = 0.0
    """Constant extension force of the gas charge [N] (positive offset, see module doc)."""
    friction_velocity: VelocityQPos = FRICTION_VELOCITY
    """Velocity scale of the tanh friction smoothing [m/s]."""


class LinearDamper(_DamperBase):
    """``F = c v`` [N]."""

    model: Literal["linear"] = "linear"
    c: DampingQ
    """Damping coefficient [N s/m]."""


class DualRateDamper(_DamperBase):
    """Dual-rate law of the URE05e study [1]_.

    ``|v| <= knee``: ``F = c_ls knee (|v|/knee)^n sign(v)`` with ``c_ls = c (1 - e_d)``
    in compression and ``c (1 + e_d)`` in rebound; above the knee the slope is
    ``c_high``, continuous at the knee.
    """

    model: Literal["dual_rate"] = "dual_rate"
    c: DampingQ
    """Mean low-speed coefficient [N s/m]."""
    e_d: Annotated[float, Field(gt=-1, lt=1, allow_inf_nan=False)]
    """Asymmetry [-], -1 < e_d < 1: rebound c(1 + e_d), compression c(1 - e_d)."""
    knee: VelocityQ
    """End of the low-speed range, both directions [m/s] (0 = no low-speed range)."""
    c_high: DampingQ
    """High-speed slope, both directions [N s/m]."""
    progressivity: Annotated[float, Field(gt=0, le=4, allow_inf_nan=False)] = 1.0
    """Low-speed exponent n [-] (1 linear, 2 quadratic)."""


class FourWayDamper(_DamperBase):
    """Four-way adjustable law: low/high speed, compression/rebound.

    ``progressivity`` (optional, default 1) has the meaning of the dual-rate law, so
    that every dual-rate damper converts exactly.
    """

    model: Literal["four_way"] = "four_way"
    low_speed_compression: DampingQ
    """[N s/m]"""
    low_speed_rebound: DampingQ
    """[N s/m]"""
    high_speed_compression: DampingQ
    """[N s/m]"""
    high_speed_rebound: DampingQ
    """[N s/m]"""
    knee_compression: VelocityQ
    """[m/s]"""
    knee_rebound: VelocityQ
    """[m/s]"""
    progressivity: Annotated[float, Field(gt=0, le=4, allow_inf_nan=False)] = 1.0


class TableDamper(_DamperBase):
    """Measured or specified curve: linear between points, last slope beyond the ends."""

    model: Literal["table"] = "table"
    velocity: list[Annotated[float, Field(allow_inf_nan=False)]]
    """Damper velocities [m/s], strictly increasing, compression positive."""
    force: list[Annotated[float, Field(allow_inf_nan=False)]]
    """Forces [N], non-decreasing."""

    @pydantic.field_validator("velocity")
    @classmethod
    def _increasing(cls, v: list[float]) -> list[float]:
        if len(v) < 2:
            raise ValueError(f"needs at least 2 points, got {len(v)}")
        d = np.diff(v)
        if np.any(d <= 0):
            i = int(np.argmax(d <= 0))
            raise ValueError(
                f"must be strictly increasing (velocity[{i + 1}] = {v[i + 1]} <= velocity[{i}] = {v[i]})"
            )
        return v

    @pydantic.field_validator("force")
    @classmethod
    def _non_decreasing(cls, f: list[float]) -> list[float]:
        d = np.diff(f)
        if np.any(d < 0):
            i = int(np.argmax(d < 0))
            raise ValueError(
                f"must be non-decreasing in velocity (force[{i + 1}] = {f[i + 1]} < force[{i}] = {f[i]})"
            )
        return f

    @pydantic.model_validator(mode="after")
    def _same_length(self) -> "TableDamper":
        if len(self.velocity) != len(self.force):
            raise ValueError(
                f"velocity has {len(self.velocity)} points but force has {len(self.force)}: must be equal"
            )
        return self


DamperSpec = Union[LinearDamper, DualRateDamper, FourWayDamper, TableDamper]

#: Registry of damper laws by their ``model`` key.
DAMPER_MODELS: dict[str, type[_DamperBase]] = {
    "dual_rate": DualRateDamper,
    "four_way": FourWayDamper,
    "linear": LinearDamper,
    "table": TableDamper,
}


def parse_damper(data: Any, where: str = "damper") -> DamperSpec:
    """Validate a damper mapping, dispatching on its ``model`` key.

    Parameters
    ----------
    data : mapping or damper spec
        The damper document (``{"model": "dual_rate", "c": 3000, ...}``).
    where : str, optional
        Dotted path of the damper in its document (``"front.damper"``), used in
        error messages.

    Returns
    -------
    DamperSpec

    Raises
    ------
    InputError
        If ``model`` is missing or unknown (the message lists the known models) or a
        parameter is out of range (the message names ``where.field``).
    """
    if isinstance(data, tuple(DAMPER_MODELS.values())):
        return data
    known = ", ".join(sorted(DAMPER_MODELS))
    if not isinstance(data, dict):
        raise InputError(
            f"{where}: expected a mapping with a 'model' key ({known}), got {type(data).__name__}",
            field=where,
        )
    path = f"{where}.model" if where else "model"
    if "model" not in data:
        raise InputError(f"{path}: required field is missing; known damper models: {known}", field=path)
    name = data["model"]
    if not isinstance(name, str) or name not in DAMPER_MODELS:
        raise InputError(f"{path} = {name!r}: unknown damper model; known damper models: {known}", field=path)
    return parse(DAMPER_MODELS[name], data, where)


# ---------------------------------------------------------------------------
# conversions
# ---------------------------------------------------------------------------

def _common(spec: _DamperBase) -> dict:
    return {"friction": spec.friction, "gas_force": spec.gas_force, "friction_velocity": spec.friction_velocity}


def to_four_way(spec: DamperSpec) -> FourWayDamper:
    """Convert a ``linear``, ``dual_rate`` or ``four_way`` law to ``four_way`` exactly.

    Parameters
    ----------
    spec : DamperSpec

    Returns
    -------
    FourWayDamper
        The same force at every velocity.

    Raises
    ------
    InputError
        For a ``table`` (a table is not in general a four-way law).

    Notes
    -----
    ``dual_rate``: ``low_speed_compression = c (1 - e_d)``,
    ``low_speed_rebound = c (1 + e_d)``, both high-speed slopes ``c_high``, both
    knees ``knee``. ``linear``: every coefficient ``c``, knees 0.
    """
    spec = parse_damper(spec)
    if isinstance(spec, FourWayDamper):
        return spec
    if isinstance(spec, LinearDamper):
        return FourWayDamper(
            low_speed_compression=spec.c, low_speed_rebound=spec.c,
            high_speed_compression=spec.c, high_speed_rebound=spec.c,
            knee_compression=0.0, knee_rebound=0.0, **_common(spec),
        )
    if isinstance(spec, DualRateDamper):
        return FourWayDamper(
            low_speed_compression=spec.c * (1 - spec.e_d), low_speed_rebound=spec.c * (1 + spec.e_d),
            high_speed_compression=spec.c_high, high_speed_rebound=spec.c_high,
            knee_compression=spec.knee, knee_rebound=spec.knee,
            progressivity=spec.progressivity, **_common(spec),
        )
    raise InputError("damper.model = 'table': a table cannot be converted to four_way; fit one with models.dyno",
                     field="damper.model")


def to_dual_rate(spec: DamperSpec, rtol: float = 1e-9) -> DualRateDamper:
    """Convert a ``four_way`` (or ``linear``) law to ``dual_rate`` where representable.

    Representable means equal knees and equal high-speed slopes in both directions
    (within ``rtol``), and a non-zero low-speed range with ``low_speed_compression +
    low_speed_rebound > 0``. A four-way law with both knees 0 is linear at its
    high-speed slope and converts to ``c = c_high``, ``e_d = 0``.

    Notes
    -----
    ``c = (c_lr + c_lc) / 2``, ``e_d = (c_lr - c_lc) / (c_lr + c_lc)``.

    Raises
    ------
    InputError
        If the law has no dual-rate form; the message says which parameters differ.
    """
    spec = parse_damper(spec)
    if isinstance(spec, DualRateDamper):
        return spec
    if isinstance(spec, TableDamper):
        raise InputError("damper.model = 'table': a table cannot be converted to dual_rate", field="damper.model")
    fw = to_four_way(spec)

    def close(a: float, b: float) -> bool:
        return abs(a - b) <= rtol * max(abs(a), abs(b), 1e-300)

    if not close(fw.knee_compression, fw.knee_rebound):
        raise InputError(
            f"damper: knee_compression = {fw.knee_compression} and knee_rebound = {fw.knee_rebound}: "
            "must be equal for a dual_rate law", field="damper.knee_rebound")
    if not close(fw.high_speed_compression, fw.high_speed_rebound):
        raise InputError(
            f"damper: high_speed_compression = {fw.high_speed_compression} and high_speed_rebound = "
            f"{fw.high_speed_rebound}: must be equal for a dual_rate law", field="damper.high_speed_rebound")
    if fw.knee_compression == 0:
        return DualRateDamper(c=fw.high_speed_compression, e_d=0.0, knee=0.0, c_high=fw.high_speed_compression,
                              progressivity=fw.progressivity, **_common(fw))
    total = fw.low_speed_compression + fw.low_speed_rebound
    if total <= 0:
        raise InputError("damper: low_speed_compression + low_speed_rebound = 0: must be > 0 for a dual_rate law",
                         field="damper.low_speed_rebound")
    return DualRateDamper(
        c=total / 2, e_d=(fw.low_speed_rebound - fw.low_speed_compression) / total,
        knee=fw.knee_compression, c_high=fw.high_speed_compression,
        progressivity=fw.progressivity, **_common(fw),
    )


def to_table(spec: DamperSpec, velocities: Sequence[float] | np.ndarray | None = None,
             include_knees: bool = True) -> TableDamper:
    """Tabulate a damper law.

    Parameters
    ----------
    spec : DamperSpec
    velocities : array_like, optional
        Damper velocities [m/s]. Default: 0, ±knees and ±0.1, ±0.3, ±0.6 m/s.
    include_knees : bool, default True
        Add 0 and ±knee to ``velocities``.

    Returns
    -------
    TableDamper
        Forces of the dissipative law at the velocities; ``friction`` and
        ``gas_force`` are carried over as keys (not folded into the points).

    Notes
    -----
    The table equals the law exactly at its points. For ``progressivity`` 1 the law
    is piecewise linear with breaks at 0 and ±knee, so with ``include_knees`` the
    table reproduces it at **every** velocity (between the points, and beyond the
    ends through the last slopes, which are the high-speed slopes when the
    velocities extend beyond the knees).
    """
    spec = parse_damper(spec)
    if isinstance(spec, TableDamper):
        if velocities is None:
            return spec
        v = np.unique(np.asarray(velocities, float))
    else:
        fw = to_four_way(spec)
        if velocities is None:
            velocities = [-0.6, -0.3, -0.1, 0.1, 0.3, 0.6]
        v = np.asarray(velocities, float).ravel()
        if include_knees:
            v = np.concatenate([v, [0.0, fw.knee_compression, -fw.knee_rebound]])
        v = np.unique(v)
    if v.size < 2:
        raise InputError("velocities: need at least 2 distinct points", field="velocities")
    bare = spec.model_copy(update={"friction": 0.0, "gas_force": 0.0})
    f = damper_force(bare, v)
    f = np.maximum.accumulate(f)  # guards round-off only: the laws are non-decreasing
    return TableDamper(velocity=v.tolist(), force=f.tolist(), **_common(spec))


# ---------------------------------------------------------------------------
# batch
# ---------------------------------------------------------------------------

def _softplus(x: np.ndarray, width: float | np.ndarray) -> np.ndarray:
    """``width * ln(1 + exp(x / width))``, overflow-free; ``max(0,x) < . <= max(0,x) + width ln 2``."""
    return width * np.logaddexp(0.0, x / width)


@dataclass(frozen=True)
class DamperBatch:
    """A batch of damper laws in four-way form (plus tables), for vectorised models.

    All attributes are arrays of shape ``(batch,)`` unless stated; coefficients at
    the damper shaft.

    Attributes
    ----------
    low_speed_compression, low_speed_rebound : ndarray
        Low-speed coefficients [N s/m].
    high_speed_compression, high_speed_rebound : ndarray
        High-speed slopes [N s/m].
    knee_compression, knee_rebound : ndarray
        Knee velocities [m/s] (0 = no low-speed range).
    progressivity : ndarray
        Low-speed exponent [-].
    friction : ndarray
        Coulomb friction [N].
    gas_force : ndarray
        Gas extension force [N] (positive offset, see the module docstring).
    friction_velocity : ndarray
        Friction smoothing velocity [m/s].
    is_table : ndarray of bool
        Rows whose law is the table below instead of the four-way parameters.
    table_velocity, table_force : ndarray, shape (batch, m)
        Table points [m/s], [N]; shorter tables are padded with points on their last
        slope (which leaves the law unchanged). ``m = 0`` when no row is a table.
    """

    low_speed_compression: np.ndarray
    low_speed_rebound: np.ndarray
    high_speed_compression: np.ndarray
    high_speed_rebound: np.ndarray
    knee_compression: np.ndarray
    knee_rebound: np.ndarray
    progressivity: np.ndarray
    friction: np.ndarray
    gas_force: np.ndarray
    friction_velocity: np.ndarray
    is_table: np.ndarray | None = None
    table_velocity: np.ndarray | None = None
    table_force: np.ndarray | None = None

    _FIELDS = ("low_speed_compression", "low_speed_rebound", "high_speed_compression", "high_speed_rebound",
               "knee_compression", "knee_rebound", "progressivity", "friction", "gas_force", "friction_velocity")

    def __post_init__(self) -> None:
        n = None
        for name in self._FIELDS:
            a = np.atleast_1d(np.asarray(getattr(self, name), dtype=float))
            if a.ndim != 1:
                raise ValueError(f"DamperBatch.{name}: expected shape (batch,), got {a.shape}")
            if n is None:
                n = a.shape[0]
            elif a.shape[0] != n:
                raise ValueError(f"DamperBatch.{name}: length {a.shape[0]} differs from {n}")
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        if self.is_table is None:
            object.__setattr__(self, "is_table", np.zeros(n, bool))
            object.__setattr__(self, "table_velocity", np.zeros((n, 0)))
            object.__setattr__(self, "table_force", np.zeros((n, 0)))
        for name in ("is_table", "table_velocity", "table_force"):
            a = np.asarray(getattr(self, name))
            if a.shape[0] != n:
                raise ValueError(f"DamperBatch.{name}: length {a.shape[0]} differs from {n}")
            a = a.copy()
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    # -- construction ------------------------------------------------------
    @classmethod
    def from_specs(cls, specs: Sequence[DamperSpec | dict]) -> "DamperBatch":
        """Build a batch from damper specs (or mappings, parsed with :func:`parse_damper`)."""
        specs = [parse_damper(s, f"dampers.{i}") for i, s in enumerate(specs)]
        if not specs:
            raise InputError("dampers: need at least one damper", field="dampers")
        cols: dict[str, list[float]] = {k: [] for k in cls._FIELDS}
        tables: list[TableDamper | None] = []
        for s in specs:
            if isinstance(s, TableDamper):
                for k in cls._FIELDS:
                    cols[k].append(0.0)
                cols["progressivity"][-1] = 1.0
                tables.append(s)
            else:
                fw = to_four_way(s)
                for k in cls._FIELDS:
                    cols[k].append(float(getattr(fw, k)))
                tables.append(None)
            cols["friction"][-1] = s.friction
            cols["gas_force"][-1] = s.gas_force
            cols["friction_velocity"][-1] = s.friction_velocity
        m = max((len(t.velocity) for t in tables if t is not None), default=0)
        tv = np.zeros((len(specs), m))
        tf = np.zeros((len(specs), m))
        for i, t in enumerate(tables):
            if t is None:
                if m:
                    tv[i] = np.arange(m, dtype=float)
                continue
            v = np.asarray(t.velocity, float)
            f = np.asarray(t.force, float)
            k = len(v)
            slope = (f[-1] - f[-2]) / (v[-1] - v[-2])
            extra = v[-1] + np.arange(1, m - k + 1, dtype=float)
            tv[i] = np.concatenate([v, extra])
            tf[i] = np.concatenate([f, f[-1] + slope * (extra - v[-1])])
        is_table = np.array([t is not None for t in tables])
        return cls(**{k: np.array(v) for k, v in cols.items()}, is_table=is_table, table_velocity=tv, table_force=tf)

    @classmethod
    def from_dual_rate(cls, c, e_d, knee, c_high, progressivity=1.0, friction=0.0, gas_force=0.0,
                       friction_velocity=FRICTION_VELOCITY) -> "DamperBatch":
        """Build a batch from arrays of dual-rate parameters (broadcast to one shape (batch,)).

        No validation beyond shapes: use it inside optimisers on already checked
        bounds. Parameters as :class:`DualRateDamper`.
        """
        c, e_d, knee, c_high, n, fr, g, vf = np.broadcast_arrays(
            *(np.atleast_1d(np.asarray(a, float)) for a in
              (c, e_d, knee, c_high, progressivity, friction, gas_force, friction_velocity)))
        return cls(low_speed_compression=c * (1 - e_d), low_speed_rebound=c * (1 + e_d),
                   high_speed_compression=c_high, high_speed_rebound=c_high,
                   knee_compression=knee, knee_rebound=knee, progressivity=n,
                   friction=fr, gas_force=g, friction_velocity=vf)

    def __len__(self) -> int:
        return int(self.low_speed_compression.shape[0])

    # -- evaluation --------------------------------------------------------
    def _prep(self, v) -> tuple[np.ndarray, tuple]:
        v = np.asarray(v, dtype=float)
        if v.ndim == 0 or v.shape[0] != len(self):
            raise ValueError(f"velocity must have shape (batch, ...) with batch = {len(self)}, got {v.shape}")
        return v, (len(self),) + (1,) * (v.ndim - 1)

    def _p(self, name: str, shape: tuple) -> np.ndarray:
        return getattr(self, name).reshape(shape)

    def _side(self, x, c_low, c_high, knee, n, smooth_width=None):
        """Force and rate of one direction as a function of |v| = x >= 0."""
        has_knee = knee > 0
        k = np.where(has_knee, knee, 1.0)
        if smooth_width is None:
            m = np.minimum(x, knee)
            dm = np.where(has_knee, (x <= knee).astype(float), 0.0)
        else:
            w = smooth_width
            m = x - _softplus(x - k, w) + _softplus(-k, w)
            dm = 1.0 - 0.5 * (1.0 + np.tanh(0.5 * (x - k) / w))  # 1 - sigmoid((x-k)/w)
            m = np.where(has_knee, m, 0.0)
            dm = np.where(has_knee, dm, 0.0)
        ratio = np.where(has_knee, m / k, 0.0)
        ratio = np.maximum(ratio, 0.0)
        force = np.where(has_knee, c_low * k * ratio ** n, 0.0) + c_high * (x - m)
        with np.errstate(divide="ignore"):
            dlow = np.where(has_knee, c_low * n * ratio ** (n - 1.0), 0.0)
        rate = dlow * dm + c_high * (1.0 - dm)
        return force, rate

    def _fourway(self, v, shape, smooth_width=None):
        n = self._p("progressivity", shape)
        p = np.maximum(v, 0.0)
        r = np.maximum(-v, 0.0)
        fc, rc = self._side(p, self._p("low_speed_compression", shape), self._p("high_speed_compression", shape),
                            self._p("knee_compression", shape), n, smooth_width)
        fr, rr = self._side(r, self._p("low_speed_rebound", shape), self._p("high_speed_rebound", shape),
                            self._p("knee_rebound", shape), n, smooth_width)
        force = fc - fr
        rate = np.where(v > 0, rc, np.where(v < 0, rr, 0.5 * (rc + rr)))
        return force, rate

    def _table(self, v, smooth_width=None):
        tv = self.table_velocity
        tf = self.table_force
        slopes = np.diff(tf, axis=1) / np.diff(tv, axis=1)  # (batch, m-1)
        extra = (1,) * (v.ndim - 1)
        v0 = tv[:, 0].reshape((-1,) + extra)
        f0 = tf[:, 0].reshape((-1,) + extra)
        s0 = slopes[:, 0].reshape((-1,) + extra)
        dv = v[..., None] - tv[:, 1:-1].reshape((tv.shape[0],) + extra + (-1,))
        ds = np.diff(slopes, axis=1).reshape((tv.shape[0],) + extra + (-1,))
        if smooth_width is None:
            hinge = np.maximum(dv, 0.0)
            dh = (dv > 0).astype(float)
        else:
            hinge = _softplus(dv, smooth_width)
            dh = 0.5 * (1.0 + np.tanh(0.5 * dv / smooth_width))
        force = f0 + s0 * (v - v0) + np.sum(ds * hinge, axis=-1)
        rate = s0 + np.sum(ds * dh, axis=-1)
        return force, rate

    def _evaluate(self, v, smooth_width=None):
        v, shape = self._prep(v)
        if smooth_width is not None:
            smooth_width = float(smooth_width)
            if not smooth_width > 0:
                raise InputError(f"width = {smooth_width!r}: must be > 0 [m/s]", field="width")
        force, rate = self._fourway(v, shape, smooth_width)
        if self.is_table.any():
            tforce, trate = self._table(v, smooth_width)
            mask = self.is_table.reshape(shape)
            force = np.where(mask, tforce, force)
            rate = np.where(mask, trate, rate)
        fr = self._p("friction", shape)
        vf = self._p("friction_velocity", shape)
        th = np.tanh(v / vf)
        force = force + fr * th + self._p("gas_force", shape)
        rate = rate + fr / vf * (1.0 - th * th)
        return force, rate

    def force(self, v) -> np.ndarray:
        """Damper force [N] at damper velocities ``v`` [m/s], shape (batch,) or (batch, n)."""
        if self.is_table.any() or np.any(self.progressivity != 1.0):
            return self._evaluate(v)[0]
        # fast path for piecewise-linear laws (the common case): no powers, no rates
        v, shape = self._prep(v)
        p = np.maximum(v, 0.0)
        r = np.maximum(-v, 0.0)
        mc = np.minimum(p, self._p("knee_compression", shape))
        mr = np.minimum(r, self._p("knee_rebound", shape))
        force = (self._p("low_speed_compression", shape) * mc + self._p("high_speed_compression", shape) * (p - mc)
                 - self._p("low_speed_rebound", shape) * mr - self._p("high_speed_rebound", shape) * (r - mr))
        if np.any(self.friction != 0):
            force = force + self._p("friction", shape) * np.tanh(v / self._p("friction_velocity", shape))
        if np.any(self.gas_force != 0):
            force = force + self._p("gas_force", shape)
        return force

    def rate(self, v) -> np.ndarray:
        """Damping rate dF/dv [N s/m] at ``v`` [m/s], same shape as ``v``.

        At a knee the low-speed side is taken; at ``v = 0`` the mean of the
        compression and rebound low-speed rates (``c`` for a linear dual-rate law).
        Infinite at ``v = 0`` when ``progressivity < 1``.
        """
        return self._evaluate(v)[1]

    def smooth_force(self, v, width: float = DEFAULT_BLEND_WIDTH) -> np.ndarray:
        """Smooth (C-infinity at the knees) damper force [N]; see :func:`smooth_damper_force`."""
        return self._evaluate(v, width)[0]

    def smooth_rate(self, v, width: float = DEFAULT_BLEND_WIDTH) -> np.ndarray:
        """dF/dv of :meth:`smooth_force` [N s/m]."""
        return self._evaluate(v, width)[1]

    def smooth_error_bound(self, width: float = DEFAULT_BLEND_WIDTH) -> np.ndarray:
        """Bound on ``|smooth_force - force|`` over all velocities [N], shape (batch,).

        See :func:`smooth_error_bound` for the proof.
        """
        delta = float(width) * _LN2
        out = np.empty(len(self))
        n = self.progressivity
        for side in ("compression", "rebound"):
            cl = getattr(self, f"low_speed_{side}")
            ch = getattr(self, f"high_speed_{side}")
            k = getattr(self, f"knee_{side}")
            has_knee = k > 0
            ks = np.where(has_knee, k, 1.0)
            m_max = ks + float(width) * np.logaddexp(0.0, -ks / float(width))
            g0 = n * cl * np.where(n == 1.0, 1.0, 0.0) - ch
            g1 = n * cl * (m_max / ks) ** (n - 1.0) - ch
            b = delta * np.maximum(np.abs(g0), np.abs(g1))
            b = np.where(n < 1.0, np.inf, b)
            b = np.where(has_knee, b, 0.0)
            out = b if side == "compression" else np.maximum(out, b)
        if self.is_table.any():
            tv, tf = self.table_velocity, self.table_force
            ds = np.diff(np.diff(tf, axis=1) / np.diff(tv, axis=1), axis=1)
            tb = delta * np.maximum(np.clip(ds, 0, None).sum(axis=1), np.clip(-ds, 0, None).sum(axis=1))
            out = np.where(self.is_table, tb, out)
        return out


# ---------------------------------------------------------------------------
# single-spec functions
# ---------------------------------------------------------------------------

def _single(spec, v, method: str, *args):
    batch = DamperBatch.from_specs([spec])
    v = np.asarray(v, dtype=float)
    out = getattr(batch, method)(v.reshape(1, -1), *args)
    return out.reshape(v.shape) if v.ndim else float(out[0, 0])


def damper_force(spec: DamperSpec | dict, v) -> np.ndarray:
    """Force of one damper law [N] at damper velocities ``v`` [m/s] (any shape).

    Parameters
    ----------
    spec : DamperSpec or mapping
        The law (see the module docstring).
    v : array_like
        Damper velocity [m/s], positive in compression.

    Returns
    -------
    ndarray
        Force [N], same shape as ``v``: dissipative part (sign of ``v``), plus
        ``friction * tanh(v / friction_velocity)`` plus the ``gas_force`` offset.

    Notes
    -----
    Compression (``v >= 0``), knee ``k_c``, exponent ``n``:

    .. math:: F = c_{lc} k_c (\\min(v, k_c)/k_c)^n + c_{hc} \\max(v - k_c, 0)

    and the mirror image with the rebound parameters for ``v < 0``. The law is
    continuous at every knee by construction.
    """
    return _single(spec, v, "force")


def damping_rate(spec: DamperSpec | dict, v) -> np.ndarray:
    """dF/dv of one damper law [N s/m] at ``v`` [m/s]; conventions of :meth:`DamperBatch.rate`."""
    return _single(spec, v, "rate")


def smooth_damper_force(spec: DamperSpec | dict, v, width: float = DEFAULT_BLEND_WIDTH) -> np.ndarray:
    """Smooth variant of a piecewise damper law [N], for gradient-based optimisers.

    Parameters
    ----------
    spec : DamperSpec or mapping
    v : array_like
        Damper velocity [m/s].
    width : float, default 5 mm/s
        Blending width ``w`` [m/s] at the knees; keep it well below the knees.

    Returns
    -------
    ndarray
        Force [N], infinitely differentiable at the knees.

    Notes
    -----
    With the softplus :math:`s_w(x) = w \\ln(1 + e^{x/w})`, which satisfies
    :math:`\\max(0, x) < s_w(x) \\le \\max(0, x) + w\\ln 2`, the exact
    :math:`\\min(x, k)` of each direction (``x = |v|``) is replaced by the smooth
    minimum :math:`m(x) = x - s_w(x - k) + s_w(-k)`, which keeps ``m(0) = 0`` (so
    ``F(0)`` is exact and the other direction is untouched) and
    :math:`|m(x) - \\min(x, k)| \\le w \\ln 2`. Tables replace each interior hinge
    :math:`\\max(0, v - v_i)` of their hinge expansion by :math:`s_w(v - v_i)`.
    The friction term is already smooth (tanh) and unchanged. The deviation bound
    is :func:`smooth_error_bound`.
    """
    return _single(spec, v, "smooth_force", width)


def smooth_error_bound(spec: DamperSpec | dict, width: float = DEFAULT_BLEND_WIDTH) -> float:
    """Proven bound on ``|smooth_damper_force - damper_force|`` over all ``v`` [N].

    Notes
    -----
    Per direction the force is :math:`G(m) + c_h x` with
    :math:`G(m) = c_l k (m/k)^n - c_h m`, evaluated at the exact ``min(x, k)`` or
    at the smooth ``m(x)``; both lie in :math:`[0, k + s_w(-k)]` and differ by at
    most :math:`\\delta = w \\ln 2`. By the mean value theorem the error is at most
    :math:`\\delta \\sup |G'|`, and for :math:`n \\ge 1` :math:`G'(m) = n c_l
    (m/k)^{n-1} - c_h` is monotone, so the sup is reached at an end:

    .. math:: |\\Delta F| \\le w \\ln 2 \\max(|G'(0)|, |G'(k + s_w(-k))|)

    (for ``n = 1``: :math:`w \\ln 2 |c_l - c_h|`). Only one direction is active at a
    time, so the bound is the larger of the two. For a table with slope changes
    :math:`\\Delta s_i` each hinge errs by a value in :math:`(0, \\delta]` times
    :math:`\\Delta s_i`, so :math:`|\\Delta F| \\le \\delta \\max(\\sum \\Delta s_i^+,
    \\sum \\Delta s_i^-)`. For ``n < 1`` the low-speed slope is unbounded at 0 and
    the bound returned is ``inf``.
    """
    return float(DamperBatch.from_specs([spec]).smooth_error_bound(width)[0])
