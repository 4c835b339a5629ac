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
                                       "C_crit = 2 sqrt(k m_s) at the damper and zeta at low/high speed in both "
                                       "directions (damper form; the wheel form is zeta / MR).")
    show.add_argument("vehicle", metavar="VEHICLE.yaml")
    show.add_argument("--axle", choices=("front", "rear"), action="append",
                      help="axle to show (repeatable; default: every axle present)")
    show.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                      help="override a vehicle value (front.damper.c=3000)")
    show.add_argument("--json", action="store_true", help="print one JSON object")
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
    from damperopt.models.damping import corner_damping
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
        "critical_damping_n_s_m": s.critical_damping,
        "critical_damping_wheel_n_s_m": s.critical_damping_wheel,
        "coefficients_n_s_m": s.coefficients,
        "zeta": s.zeta,
        "zeta_wheel": s.zeta_wheel,
        "body_frequency_hz": s.body_frequency_hz,
        "wheel_hop_frequency_hz": s.wheel_hop_frequency_hz,
        "points": [{"velocity_m_s": float(vi), "force_n": float(fi), "secant_zeta": float(ci / s.critical_damping)}
                   for vi, fi, ci in zip(v, f, secant)],
    }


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
    print(f"{vehicle.name}: damper laws at the damper shaft (compression +); zeta = c / C_crit, "
          "C_crit = 2 sqrt(k m_s) at the damper")
    for a, s in out["axles"].items():
        z = s["zeta"]
        print(f"\n[{a}] {s['damper']['model']}  m_s = {s['corner_sprung_mass_kg']:.2f} kg  MR = {s['motion_ratio']:g}"
              f"  C_crit = {s['critical_damping_n_s_m']:.0f} N s/m (at the wheel {s['critical_damping_wheel_n_s_m']:.0f})")
        c = s["coefficients_n_s_m"]
        print(f"  low speed : compression {c['low_speed_compression']:7.0f} N s/m  zeta {z['low_speed_compression']:.2f}"
              f" | rebound {c['low_speed_rebound']:7.0f} N s/m  zeta {z['low_speed_rebound']:.2f}")
        print(f"  high speed: compression {c['high_speed_compression']:7.0f} N s/m  zeta {z['high_speed_compression']:.2f}"
              f" | rebound {c['high_speed_rebound']:7.0f} N s/m  zeta {z['high_speed_rebound']:.2f}")
        if s["body_frequency_hz"] is not None:
            hop = s["wheel_hop_frequency_hz"]
            print(f"  body {s['body_frequency_hz']:.2f} Hz" + (f", wheel hop {hop:.1f} Hz" if hop else ""))
        print("  velocity [mm/s]   force [N]   secant zeta")
        for pt in s["points"]:
            print(f"  {pt['velocity_m_s'] * 1e3:14.1f} {pt['force_n']:11.1f} {pt['secant_zeta']:12.2f}")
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
