"""Revalving specifications: target forces per dyno velocity for the damper supplier.

Per axle, the compression and rebound forces at each dyno velocity at both ends of
the adjustment window, beside the current curve, with the header facts needed to
build it. Forces are at the damper shaft [N], as positive magnitudes; velocities
[m/s]. The ends of the window at each velocity are the minimum and maximum force
over the window's corners: the dual-rate force is monotone in each of c, e_d,
knee (for c_ls >= c_high) and c_high, so its extremes over the box lie at corners.
Every number is the damper law of :mod:`models.dampers` evaluated at that
velocity (tested).
"""

from __future__ import annotations

import io
import json
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np
import pandas as pd

from damperopt.models.dampers import DamperSpec, damper_force
from damperopt.optimizer.windows import Interval, box_corners
from damperopt.errors import InputError

__all__ = ["DEFAULT_VELOCITIES", "AxleRevalving", "RevalvingSpec", "axle_revalving", "revalving_from_dict", "CSV_COLUMNS"]

DEFAULT_VELOCITIES = (0.0125, 0.025, 0.05, 0.075, 0.1, 0.15, 0.2, 0.25, 0.3)
"""Dyno velocities [m/s] of docs/jobs.md."""

CSV_COLUMNS = ("axle", "velocity_m_s", "compression_min_N", "compression_max_N", "rebound_min_N",
               "rebound_max_N", "current_compression_N", "current_rebound_N")


@dataclass(frozen=True)
class AxleRevalving:
    """Target forces of one axle.

    Attributes
    ----------
    axle : str
    velocities : numpy.ndarray
        Dyno velocities [m/s], > 0.
    compression_min, compression_max, rebound_min, rebound_max : numpy.ndarray
        Force magnitudes at the window's ends [N].
    current_compression, current_rebound : numpy.ndarray
        Force magnitudes of the current damper [N].
    header : dict
        Motion ratio, C_crit [N s/m], damping ratios, knee [m/s], high-speed
        coefficient [N s/m], damper model.
    """

    axle: str
    velocities: np.ndarray
    compression_min: np.ndarray
    compression_max: np.ndarray
    rebound_min: np.ndarray
    rebound_max: np.ndarray
    current_compression: np.ndarray
    current_rebound: np.ndarray
    header: dict = field(default_factory=dict)

    def rows(self) -> list[dict]:
        return [
            {"axle": self.axle, "velocity_m_s": float(v), "compression_min_N": float(a), "compression_max_N": float(b),
             "rebound_min_N": float(c), "rebound_max_N": float(d), "current_compression_N": float(e),
             "current_rebound_N": float(f)}
            for v, a, b, c, d, e, f in zip(self.velocities, self.compression_min, self.compression_max,
                                           self.rebound_min, self.rebound_max, self.current_compression,
                                           self.current_rebound)
        ]


def axle_revalving(
    axle: str,
    window_damper: DamperSpec,
    intervals: Mapping[str, Interval],
    velocities: Sequence[float] = DEFAULT_VELOCITIES,
    current: DamperSpec | None = None,
    header: Mapping | None = None,
) -> AxleRevalving:
    """Target forces of one axle from its window.

    Parameters
    ----------
    axle : str
        ``front`` or ``rear``.
    window_damper : DamperSpec
        The searched damper law with its unsearched parameters; the window's
        parameters replace its fields at each corner.
    intervals : mapping
        Window intervals of the searched parameters (fields of ``window_damper``'s model).
    velocities : sequence of float
        Dyno velocities [m/s], each > 0.
    current : DamperSpec, optional
        The damper in the vehicle file (any law); default ``window_damper``.
    header : mapping, optional
        Extra header facts (motion ratio, C_crit, damping ratios, job name, spec hash).
    """
    current = window_damper if current is None else current
    v = np.asarray(velocities, dtype=float)
    if v.ndim != 1 or v.size == 0 or not np.all(v > 0):
        raise InputError(f"revalving.velocities = {list(velocities)}: must be a non-empty list of velocities > 0 m/s")
    unknown = [k for k in intervals if k not in type(window_damper).model_fields]
    if unknown:
        raise InputError(f"revalving: damper model {window_damper.model!r} has no parameter(s) {', '.join(unknown)}")
    comp, reb = [], []
    for corner in box_corners(intervals):
        spec = type(window_damper).model_validate({**window_damper.model_dump(), **corner})
        comp.append(damper_force(spec, v))
        reb.append(-damper_force(spec, -v))
    comp, reb = np.array(comp), np.array(reb)
    return AxleRevalving(
        axle=axle, velocities=v,
        compression_min=comp.min(0), compression_max=comp.max(0),
        rebound_min=reb.min(0), rebound_max=reb.max(0),
        current_compression=damper_force(current, v), current_rebound=-damper_force(current, -v),
        header={"damper_model": window_damper.model, "current_damper_model": current.model,
                "force_unit": "N at the damper shaft", "velocity_unit": "m/s at the damper shaft",
                **dict(header or {})},
    )


@dataclass(frozen=True)
class RevalvingSpec:
    """The revalving specification of a job: header facts and each axle's targets."""

    header: dict
    axles: tuple[AxleRevalving, ...]

    def to_frame(self) -> pd.DataFrame:
        return pd.DataFrame([r for a in self.axles for r in a.rows()], columns=list(CSV_COLUMNS))

    def to_csv(self) -> str:
        buf = io.StringIO()
        df = self.to_frame()
        forces = [c for c in df.columns if c.endswith("_N")]
        df[forces] = df[forces].round(1)
        df.to_csv(buf, index=False)
        return buf.getvalue()

    def to_dict(self) -> dict:
        return {"header": self.header,
                "axles": {a.axle: {"header": a.header, "rows": a.rows()} for a in self.axles}}

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2)

    def to_markdown(self, plot_name: str | None = None) -> str:
        h = self.header
        lines = [f"# Revalving specification: {h.get('vehicle', '')}", ""]
        for k in ("job", "spec_hash", "vehicle", "version"):
            if k in h:
                lines.append(f"- **{k}**: {h[k]}")
        lines.append("- forces at the damper shaft [N], positive magnitudes; velocities at the damper shaft [m/s]")
        for a in self.axles:
            lines += ["", f"## {a.axle} axle", ""]
            for k, val in a.header.items():
                lines.append(f"- **{k}**: {val}")
            lines += ["", "| velocity [m/s] | compression min [N] | compression max [N] | rebound min [N] | "
                          "rebound max [N] | current compression [N] | current rebound [N] |",
                      "| ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
            for r in a.rows():
                lines.append(f"| {r['velocity_m_s']:.4g} | {r['compression_min_N']:.0f} | {r['compression_max_N']:.0f} | "
                             f"{r['rebound_min_N']:.0f} | {r['rebound_max_N']:.0f} | {r['current_compression_N']:.0f} | "
                             f"{r['current_rebound_N']:.0f} |")
        if plot_name:
            lines += ["", f"![force-velocity curves]({plot_name})"]
        return "\n".join(lines) + "\n"


def revalving_from_dict(doc: dict) -> RevalvingSpec:
    """Rebuild a :class:`RevalvingSpec` from its :meth:`RevalvingSpec.to_dict` form (as stored in a result)."""
    try:
        axles = []
        for axle, a in doc["axles"].items():
            rows = a["rows"]
            col = lambda k: np.array([r[k] for r in rows], float)  # noqa: E731
            axles.append(AxleRevalving(axle, col("velocity_m_s"), col("compression_min_N"), col("compression_max_N"),
                                       col("rebound_min_N"), col("rebound_max_N"), col("current_compression_N"),
                                       col("current_rebound_N"), dict(a.get("header", {}))))
        return RevalvingSpec(dict(doc.get("header", {})), tuple(axles))
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"revalving: malformed revalving document ({exc})") from None
