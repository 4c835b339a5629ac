"""``damperopt damper show|fit``: inspect a vehicle's dampers; fit a damper law to dyno data."""

from __future__ import annotations

import argparse
from pathlib import Path

from damperopt.jsonio import dumps

#: Standard damper velocities of ``damper show`` [m/s].
STANDARD_VELOCITIES = (0.0125, 0.025, 0.05, 0.1, 0.2, 0.3)


def add_parser(sub) -> None:
    p = sub.add_parser("damper", help="damper laws: show a vehicle's dampers, fit dyno data",
                       description="Inspect the damper laws of a vehicle file or fit a law to dyno data.")
    dsub = p.add_subparsers(dest="damper_command", metavar="ACTION", required=True)
    show = dsub.add_parser("show", help="force and damping ratio at standard velocities, C_crit, zeta",
                           description="Force and damping ratio at standard damper velocities, the corner's "
                                       "critical damping and zeta at low/high speed in both directions. zeta is "
                                       "the physical (wheel) ratio: c_wheel / (2 sqrt(k_wheel m_s)), c_wheel = "
                                       "c / MR^2, k_wheel = k / MR^2 (C_crit at the damper = 2 MR sqrt(k m_s)); "
                                       "the URE05e study's at-the-damper ratio c / (2 sqrt(k m_s)) = zeta * MR is "
                                       "given beside it, labelled.")
    show.add_argument("vehicle", metavar="VEHICLE.yaml")
    show.add_argument("--axle", choices=("front", "rear"), action="append",
                      help="axle to show (repeatable; default: every axle present)")
    show.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                      help="override a vehicle value (front.damper.c=3000)")
    show.add_argument("--units", choices=("si", "metric-mm", "imperial"), default="si",
                      help="units of the printed table (default si; --json is always SI)")
    show.add_argument("--json", action="store_true", help="print one JSON object (SI)")
    show.set_defaults(func=run_show)
    fit = dsub.add_parser("fit", help="fit a damper law to dyno data; prints parameters and RMS residual",
                          description="Fit a damper law to a dyno CSV (velocity_m_s,force_N peak points or "
                                      "time_s,displacement_m,force_N raw loops, compression positive).")
    fit.add_argument("dyno", metavar="DYNO.csv")
    fit.add_argument("--model", choices=("four_way", "dual_rate", "table"), required=True)
    fit.add_argument("--out", metavar="damper.yaml", help="write the fitted damper as YAML")
    fit.add_argument("--plot", metavar="fit.png", help="write the data and the fitted law")
    fit.add_argument("--digressive-above", type=float, metavar="KNEE",
                     help="table only: slope non-increasing above this speed [m/s]")
    fit.add_argument("--json", action="store_true", help="print one JSON object")
    fit.set_defaults(func=run_fit)


def show_axle(vehicle, axle: str) -> dict:
    """The ``damper show`` summary of one axle, as a JSON-ready dict."""
    import numpy as np

    from damperopt.models.dampers import damper_force
    from damperopt.models.damping import CONVENTIONS, PHYSICAL, corner_damping
    from damperopt.models.vehicle import corner_sprung_mass

    a = getattr(vehicle, axle)
    ms = corner_sprung_mass(vehicle, axle)
    tyre_rate = a.tyre.vertical_rate if a.tyre is not None else None
    s = corner_damping(a.damper, a.spring_rate, ms, a.motion_ratio, a.unsprung_mass, tyre_rate)
    v = np.array(STANDARD_VELOCITIES)
    v = np.concatenate([-v[::-1], v])
    f = damper_force(a.damper, v)
    bare = a.damper.model_copy(update={"friction": 0.0, "gas_force": 0.0})
    secant = damper_force(bare, v) / v
    return {
        "axle": axle,
        "damper": a.damper.model_dump(),
        "corner_sprung_mass_kg": ms,
        "motion_ratio": a.motion_ratio,
        "damping_ratio_convention": CONVENTIONS[PHYSICAL],
        "critical_damping_n_s_m": s.critical_damping_physical,
        "critical_damping_wheel_n_s_m": s.critical_damping_wheel,
        "critical_damping_ure05e_at_damper_n_s_m": s.critical_damping,
        "coefficients_n_s_m": s.coefficients,
        "zeta": s.zeta_wheel,
        "zeta_ure05e_at_damper": s.zeta,
        "body_frequency_hz": s.body_frequency_hz,
        "wheel_hop_frequency_hz": s.wheel_hop_frequency_hz,
        "clicks": _current_clicks(a, s.coefficients),
        "points": [{"velocity_m_s": float(vi), "force_n": float(fi),
                    "secant_zeta": float(ci / s.critical_damping_physical)}
                   for vi, fi, ci in zip(v, f, secant)],
    }


def _current_clicks(axle, coefficients: dict) -> dict:
    """The current damper on each adjuster's click map: the coefficient it sets, its continuous
    click position (None outside the map) and the nearest whole click."""
    from damperopt.models.clicks import ADJUSTER_QUANTITY, click_for, nearest_click

    out = {}
    for cmap in axle.click_maps or ():
        q = ADJUSTER_QUANTITY[cmap.adjuster]
        value = axle.damper.model_dump().get(q, coefficients.get(q))
        if not isinstance(value, (int, float)) or value <= 0:
            continue
        lo, hi = min(cmap.coefficient), max(cmap.coefficient)
        near, near_c = nearest_click(cmap, float(value))
        out[cmap.adjuster] = {"sets": q, "coefficient_n_s_m": float(value),
                              "click_position": float(click_for(cmap, value)) if lo <= value <= hi else None,
                              "nearest_click": near, "nearest_coefficient_n_s_m": near_c}
    return out


def run_show(args: argparse.Namespace) -> int:
    from damperopt.models.vehicle import load_vehicle
    from damperopt.errors import InputError

    vehicle = load_vehicle(args.vehicle, args.set)
    axles = args.axle or [a for a in ("front", "rear") if getattr(vehicle, a) is not None]
    for a in axles:
        if getattr(vehicle, a) is None:
            raise InputError(f"{args.vehicle}: {a}: required field is missing (asked for with --axle {a})", field=a)
    try:
        out = {"vehicle": vehicle.name, "axles": {a: show_axle(vehicle, a) for a in axles}}
    except InputError as exc:
        raise InputError(f"{args.vehicle}: {exc}", field=exc.field) from None
    if args.json:
        print(dumps(out))
        return 0
    from damperopt.units import output_units

    u = output_units(args.units)
    fu, vu, cu = u.label("force"), u.label("velocity"), u.label("damping")
    print(f"{vehicle.name}: damper laws at the damper shaft (compression +); zeta is the physical (wheel) ratio "
          "c_wheel / (2 sqrt(k_wheel m_s)); 'URE05e' is the study's at-the-damper ratio c / (2 sqrt(k m_s)) "
          "= zeta * MR")
    for a, s in out["axles"].items():
        z, zs = s["zeta"], s["zeta_ure05e_at_damper"]
        print(f"\n[{a}] {s['damper']['model']}  m_s = {u.value(s['corner_sprung_mass_kg'], 'mass'):.2f} "
              f"{u.label('mass')}  MR = {s['motion_ratio']:g}"
              f"  C_crit = {u.value(s['critical_damping_n_s_m'], 'damping'):.4g} {cu} at the damper "
              f"(URE05e at-the-damper convention {u.value(s['critical_damping_ure05e_at_damper_n_s_m'], 'damping'):.4g})")
        c = s["coefficients_n_s_m"]
        for speed in ("low", "high"):
            kc, kr = f"{speed}_speed_compression", f"{speed}_speed_rebound"
            print(f"  {speed + ' speed':<10}: compression {u.value(c[kc], 'damping'):8.4g} {cu}  zeta {z[kc]:.2f} "
                  f"(URE05e {zs[kc]:.2f}) | rebound {u.value(c[kr], 'damping'):8.4g} {cu}  zeta {z[kr]:.2f} "
                  f"(URE05e {zs[kr]:.2f})")
        for adj, cl in s["clicks"].items():
            pos = "outside the map" if cl["click_position"] is None else f"click position {cl['click_position']:.2f}"
            print(f"  clicks ({adj}, sets {cl['sets']}): {u.value(cl['coefficient_n_s_m'], 'damping'):.4g} {cu} is "
                  f"{pos}; nearest click {cl['nearest_click']} "
                  f"({u.value(cl['nearest_coefficient_n_s_m'], 'damping'):.4g} {cu})")
        if s["body_frequency_hz"] is not None:
            hop = s["wheel_hop_frequency_hz"]
            print(f"  body {s['body_frequency_hz']:.2f} Hz" + (f", wheel hop {hop:.1f} Hz" if hop else ""))
        print(f"  {'velocity [' + vu + ']':>16} {'force [' + fu + ']':>12} {'secant zeta':>12}")
        for pt in s["points"]:
            print(f"  {u.value(pt['velocity_m_s'], 'velocity'):16.4g} {u.value(pt['force_n'], 'force'):12.1f} "
                  f"{pt['secant_zeta']:12.2f}")
    return 0


def run_fit(args: argparse.Namespace) -> int:
    import yaml

    from damperopt.models.dyno import fit_damper, read_dyno

    data = read_dyno(args.dyno)
    kwargs = {}
    if args.digressive_above is not None:
        if args.model != "table":
            from damperopt.errors import InputError

            raise InputError("--digressive-above: only with --model table", field="--digressive-above")
        kwargs["digressive_above"] = args.digressive_above
    fit = fit_damper(data, args.model, **kwargs)
    params = fit.spec.model_dump()
    if args.out:
        Path(args.out).write_text(yaml.safe_dump({"damper": params}, sort_keys=False), encoding="utf-8")
    if args.plot:
        from damperopt.optimizer.plots.dampers import plot_fit

        plot_fit(data, fit, args.plot)
    if args.json:
        print(dumps({"model": fit.model, "parameters": params, "rms_residual_n": fit.rms_residual,
                          "n_points": fit.n_points, "form": data.form}, indent=2))
        return 0
    print(f"{Path(args.dyno).name}: {fit.n_points} points ({data.form}); {fit.model} fit")
    for k, val in params.items():
        if isinstance(val, list):
            val = "[" + ", ".join(f"{x:.4g}" for x in val) + "]"
        elif isinstance(val, float):
            val = f"{val:.5g}"
        print(f"  {k}: {val}")
    print(f"RMS residual: {fit.rms_residual:.2f} N")
    return 0
