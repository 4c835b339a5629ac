"""``damperopt analyse VEHICLE.yaml --model eighth|quarter|half [--corner front|rear] [--json]``."""

from __future__ import annotations

import argparse

from damperopt.jsonio import dumps


def add_parser(sub) -> None:
    p = sub.add_parser("analyse", help="linear analysis: modes, natural frequencies, damping ratios",
                       description="Eigenvalues, natural frequencies, damping ratios and mode shapes of the "
                                   "eighth, quarter or half car, with critical damping and static deflection.")
    p.add_argument("vehicle_file", metavar="VEHICLE.yaml")
    p.add_argument("--model", default="quarter", metavar="MODEL", help="eighth, quarter or half (default quarter)")
    p.add_argument("--corner", choices=("front", "rear"), default="front")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="PATH=VALUE")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from damperopt.models.analysis import analyse_vehicle
    from damperopt.models.vehicle import load_vehicle

    vehicle = load_vehicle(args.vehicle_file, args.overrides)
    out = analyse_vehicle(vehicle, args.model, args.corner)
    if args.json:
        print(dumps(out))
        return 0
    print(f"{args.model} car" + (f", {out['corner']} corner" if "corner" in out else ""))
    print("zeta: physical damping ratios (from the eigenvalues)")
    from damperopt.api.cli.tables import render

    print(render(("mode", "f_n [Hz]", "zeta [-]", "eigenvalue [1/s]"),
                 [(m["name"], f"{m['natural_frequency_hz']:.3f}", f"{m['damping_ratio']:.3f}",
                   f"{m['eigenvalue'][0]:.3f} {m['eigenvalue'][1]:+.3f}i") for m in out["modes"]], right=(1, 2, 3)))
    for c, cd in out["critical_damping"].items():
        sd = out["static_deflection_m"][c]
        print(f"{c}: critical damping (physical, zeta = 1) {cd['physical_at_damper_n_s_m']:.0f} N s/m at the damper "
              f"= {cd['physical_at_wheel_n_s_m']:.0f} N s/m at the wheel; reference c = "
              f"{cd['reference_damping_at_damper_n_s_m']:.0f} N s/m: zeta {cd['damping_ratio_physical']:.3f} physical "
              f"(URE05e at-the-damper convention 2 sqrt(k m_s) = {cd['ure05e_at_damper_n_s_m']:.0f} N s/m: "
              f"{cd['damping_ratio_ure05e_at_damper']:.3f}); static deflection {sd['wheel'] * 1e3:.1f} mm "
              f"at the wheel, {sd['damper'] * 1e3:.1f} mm at the damper")
    return 0
