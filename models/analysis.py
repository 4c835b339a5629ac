"""Linear analysis of a vehicle file: the document behind ``damperopt analyse``.

One function, :func:`analyse_vehicle`, serves the CLI and the HTTP API. Damper
laws are linearised at their secant rate over +-0.1 m/s
(:func:`models.quarter_car.reference_damping`).
"""

from __future__ import annotations

import numpy as np

from damperopt.models.damping import CONVENTIONS, PHYSICAL
from damperopt.models.linear import modes
from damperopt.models.ride import G_ACC, state_space
from damperopt.errors import InputError

__all__ = ["ANALYSE_MODELS", "analyse_vehicle"]

ANALYSE_MODELS = ("eighth", "quarter", "half")


def _corner_info(vehicle, axle: str) -> dict:
    from damperopt.models.dampers import DamperBatch
    from damperopt.models.eighth_car import eighth_car
    from damperopt.models.quarter_car import reference_damping
    from damperopt.models.vehicle import corner_sprung_mass

    ax = getattr(vehicle, axle)
    ms = corner_sprung_mass(vehicle, axle)
    d = DamperBatch.from_specs([ax.damper])
    c0 = float(reference_damping(d, 1)[0])
    gas = float(np.asarray(d.force(np.zeros(1)))[0])
    e = eighth_car(ms, ax.spring_rate, ax.motion_ratio, c0, ax.inertance)
    return {
        "eighth": e,
        "critical_damping": {
            # physical: zeta = 1 of the sprung mass on its suspension (the eigenvalues' ratio)
            "physical_at_damper_n_s_m": e.critical_damping_damper,
            "physical_at_wheel_n_s_m": e.critical_damping_wheel,
            "reference_damping_at_damper_n_s_m": c0,
            "damping_ratio_physical": e.damping_ratio,
            # the URE05e study's at-the-damper convention, 2 sqrt(k m_s) with k at the damper
            "ure05e_at_damper_n_s_m": e.critical_damping_spec,
            "damping_ratio_ure05e_at_damper": e.damping_ratio_spec,
            "convention": CONVENTIONS[PHYSICAL],
        },
        "static_deflection_m": {
            "wheel": e.static_deflection_wheel * (1.0 - gas / (ms * G_ACC * ax.motion_ratio)),
            "damper": e.static_deflection_damper * (1.0 - gas / (ms * G_ACC * ax.motion_ratio)),
        },
    }


def analyse_vehicle(vehicle, model: str = "quarter", corner: str = "front") -> dict:
    """Linear analysis as a JSON-ready dict (docs/interfaces.md, ``analyse``).

    Parameters
    ----------
    vehicle : Vehicle
    model : {"eighth", "quarter", "half"}
    corner : {"front", "rear"}
        For the eighth and quarter car.

    Returns
    -------
    dict
        ``model``, ``corner``, ``modes`` (sorted by natural frequency, each with
        ``name``, ``eigenvalue`` [re, im], ``natural_frequency_hz``,
        ``damping_ratio``, ``shape``), ``critical_damping`` (physical first:
        ``physical_at_damper_n_s_m``, ``physical_at_wheel_n_s_m``,
        ``damping_ratio_physical``; then the URE05e study's at-the-damper
        ``ure05e_at_damper_n_s_m`` and ``damping_ratio_ure05e_at_damper``) and
        ``static_deflection_m`` per corner, and ``state_matrix``.
    """
    from damperopt.models.eighth_car import eighth_car_state_space
    from damperopt.models.half_car import half_car_from_vehicle
    from damperopt.models.quarter_car import quarter_car_from_vehicle

    if model not in ANALYSE_MODELS:
        raise InputError(f"model = {model!r}: must be one of {', '.join(ANALYSE_MODELS)}", field="model")
    if corner not in ("front", "rear"):
        raise InputError(f"corner = {corner!r}: must be front or rear", field="corner")
    corners = (corner,) if model in ("eighth", "quarter") else ("front", "rear")
    info = {c: _corner_info(vehicle, c) for c in corners}
    if model == "eighth":
        lin = eighth_car_state_space(info[corner]["eighth"])
    elif model == "quarter":
        lin = state_space(quarter_car_from_vehicle(vehicle, corner))[0].select(0)
    else:
        lin = state_space(half_car_from_vehicle(vehicle))[0].select(0)
    out = {
        "model": model,
        "modes": [m.to_dict() for m in modes(lin)],
        "critical_damping": {c: info[c]["critical_damping"] for c in corners},
        "static_deflection_m": {c: info[c]["static_deflection_m"] for c in corners},
        "states": list(lin.state_names),
        "state_matrix": np.asarray(lin.A).tolist(),
    }
    if model != "half":
        out["corner"] = corner
    return out
