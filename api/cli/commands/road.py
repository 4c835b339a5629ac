"""``damperopt road ROAD.yaml --out road.csv [--plot psd.png]``: generate a road and check its PSD."""

from __future__ import annotations

import argparse
from pathlib import Path

from damperopt.jsonio import dumps


def add_parser(sub) -> None:
    p = sub.add_parser("road", help="generate a two-track road profile and print its PSD check",
                       description="Generate the road a YAML/JSON file describes (a document with a top-level "
                                   "'road' key, or the road mapping itself), write x_m,z_left_m,z_right_m and "
                                   "print the PSD check: fitted Gd(n0) and w against the target.")
    p.add_argument("road_file", metavar="ROAD.yaml")
    p.add_argument("--out", metavar="road.csv", help="CSV file to write (x_m,z_left_m,z_right_m)")
    p.add_argument("--plot", metavar="psd.png", help="write the PSD check plot")
    p.add_argument("--json", action="store_true", help="print the PSD check as JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from damperopt.roads.profile import generate, write_csv
    from damperopt.roads.psd_check import psd_check
    from damperopt.spec import load_document

    doc = load_document(args.road_file)
    spec = doc.get("road", doc) if isinstance(doc.get("road"), dict) else doc
    road = generate(spec, base_dir=Path(args.road_file).resolve().parent)
    if args.out:
        write_csv(road, args.out)
    check = psd_check(road)
    if args.plot:
        from damperopt.optimizer.plots.roads import plot_psd_check

        plot_psd_check(check, args.plot, title=f"PSD check: {Path(args.road_file).name}")
    if args.json:
        out = {
            "length_m": road.length, "dx_m": road.dx, "band": list(check.band),
            "fitted": {"gd_n0": check.fitted_gd_n0, "w": check.fitted_w, "class": check.fitted_class},
            "target": None if check.target_gd_n0 is None else {"gd_n0": check.target_gd_n0, "w": check.target_w},
            "variance_m2": check.variance, "target_variance_m2": check.target_variance,
            "octaves": [{"n_lo": o.n_lo, "n_hi": o.n_hi, "ratio": o.ratio} for o in check.octaves],
        }
        print(dumps(out))
    else:
        print(f"road: {road.length:g} m at dx = {road.dx:g} m" + (f", written to {args.out}" if args.out else ""))
        print(check.summary())
    return 0
