"""``damperopt tyre show FILE.tir``: the Magic Formula curves of a tyre property file."""

from __future__ import annotations

import argparse
import json


def _floats(text: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected comma-separated numbers such as 1,2,4") from None


def add_parser(sub) -> None:
    p = sub.add_parser("tyre", help="tyre property files (.tir): Magic Formula curves",
                       description="Inspect a TNO/MF-Tyre property file (MF 5.2, MF 6.1/6.2).")
    tsub = p.add_subparsers(dest="tyre_command", metavar="ACTION", required=True)
    show = tsub.add_parser(
        "show", help="Fy(alpha), Fx(kappa) at three loads, cornering stiffness, peak mu",
        description="The pure-slip curves Fy(alpha) and Fx(kappa) at 0.5, 1 and 1.5 x the load, the cornering "
                    "and slip stiffness, peak mu and relaxation lengths, from the property file's Magic Formula. "
                    "Signs in the ISO-W (TYDEX) axes the property file assumes (stated in the output); turn "
                    "slip ignored; forces at the file's reference speed.")
    show.add_argument("tir", metavar="FILE.tir")
    show.add_argument("--load", type=float, metavar="N", help="central load [N] (default: FNOMIN of the file)")
    show.add_argument("--camber", type=float, default=0.0, metavar="DEG", help="inclination angle [deg] (default 0)")
    show.add_argument("--slip-angles", type=_floats, metavar="DEG,...",
                      help="slip angles of the Fy points [deg] (default -12..12; write --slip-angles=-4,0,4 when the list starts with a minus)")
    show.add_argument("--slip-ratios", type=_floats, metavar="R,...",
                      help="slip ratios of the Fx points [-] (default -0.2..0.2)")
    show.add_argument("--plot", metavar="curves.png", help="write Fy(alpha), Fx(kappa), combined slip, load sensitivity")
    show.add_argument("--json", action="store_true", help="print one JSON object")
    show.set_defaults(func=run_show)


def run_show(args: argparse.Namespace) -> int:
    from damperopt.models import magic_formula as mf
    from damperopt.models.tir import read_tir

    tyre = read_tir(args.tir)
    doc = mf.show_document(tyre, args.load, args.camber,
                           args.slip_angles if args.slip_angles is not None else mf.DEFAULT_SLIP_ANGLES_DEG,
                           args.slip_ratios if args.slip_ratios is not None else mf.DEFAULT_SLIP_RATIOS)
    if args.plot:
        from damperopt.optimizer.plots.tyres import plot_tyre

        plot_tyre(tyre, args.plot, args.load, args.camber)
        doc["plot"] = args.plot
    if args.json:
        print(json.dumps(doc, indent=2))
        return 0
    print(f"{doc['file']}: MF {doc['magic_formula_version']} (FITTYP {doc['fittyp']}), {doc['tyre_side']} tyre, "
          f"FNOMIN {doc['nominal_load_N']:.0f} N, R0 {doc['unloaded_radius_m']:.4f} m, camber {doc['camber_deg']:g} deg")
    print(f"axes: {doc['axes']}")
    for n in doc["notes"]:
        print(f"note: {n}")
    for u in doc["unknown_keys"]:
        print(f"note: unknown key kept, not used: {u}")
    for ld in doc["loads"]:
        print(f"\nFz = {ld['fz_N']:.0f} N: cornering stiffness {ld['cornering_stiffness_N_per_rad']:.0f} N/rad, "
              f"slip stiffness {ld['slip_stiffness_N']:.0f} N, peak mu {ld['peak_mu']:.3f} lateral / "
              f"{ld['peak_mu_longitudinal']:.3f} longitudinal, relaxation {ld['relaxation_length_lateral_m']:.3f} m "
              f"lateral / {ld['relaxation_length_longitudinal_m']:.3f} m longitudinal")
        print("  alpha [deg]   Fy [N]")
        for a, f in zip(ld["slip_angle_deg"], ld["fy_N"]):
            print(f"  {a:11.2f} {f:8.0f}")
        print("  kappa [-]     Fx [N]")
        for k, f in zip(ld["slip_ratio"], ld["fx_N"]):
            print(f"  {k:9.3f} {f:10.0f}")
    if args.plot:
        print(f"\nplot: {args.plot}")
    return 0
