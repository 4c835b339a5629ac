"""``damperopt log show|compare|road``: logged damper data (MoTeC, AiM, plain CSV).

Parse the arguments, make one call into :mod:`damperopt.models.logs.report`, print.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def _common(p, vehicle_positional: bool) -> None:
    p.add_argument("log", metavar="LOG.csv", help="MoTeC i2 / AiM Race Studio CSV export or a plain CSV")
    if vehicle_positional:
        p.add_argument("vehicle", metavar="VEHICLE.yaml")
    p.add_argument("--map", metavar="map.yaml", help="channel map: damperopt channel -> log column")
    p.add_argument("--speed", metavar="LO:HI", help="use samples with speed in [LO, HI] m/s")
    p.add_argument("--ay", metavar="LO:HI", help="use samples with |lateral acceleration| in [LO, HI] m/s^2")
    p.add_argument("--time", metavar="T0:T1", help="use samples with time in [T0, T1] s (from the log's start)")
    p.add_argument("--window-ms", type=float, default=20.0, metavar="MS",
                   help="Savitzky-Golay window of the damper velocity [ms] (default 20)")
    p.add_argument("--json", action="store_true", help="print one JSON object")


def add_parser(sub) -> None:
    p = sub.add_parser("log", help="logged damper data: histogram and shares, model comparison, road identification",
                       description="Read a damper log (MoTeC i2 CSV, AiM Race Studio CSV or plain CSV; units "
                                   "converted to SI), derive damper velocities and compare them with the model "
                                   "or identify the road (docs/logged-data.md).")
    lsub = p.add_subparsers(dest="log_command", metavar="ACTION", required=True)
    show = lsub.add_parser("show", help="damper-velocity RMS, histogram and the four shares per damper")
    _common(show, vehicle_positional=False)
    show.add_argument("--vehicle", metavar="VEHICLE.yaml", help="for the knees, heave/pitch/roll and understeer")
    show.add_argument("--knee", type=float, metavar="V", help="knee velocity of the shares [m/s]")
    show.add_argument("--plot", metavar="DIR", help="write one histogram PNG per damper")
    show.set_defaults(func=run_show)
    cmp_ = lsub.add_parser("compare", help="the logged histograms beside the quarter car's on a road")
    _common(cmp_, vehicle_positional=True)
    cmp_.add_argument("--road", metavar="ROAD.yaml", help="road spec (default: the road identified from the log)")
    cmp_.add_argument("--knee", type=float, metavar="V", help="knee velocity of the shares [m/s]")
    cmp_.add_argument("--plot", metavar="DIR", help="write one histogram PNG per damper")
    cmp_.set_defaults(func=run_compare)
    road = lsub.add_parser("road", help="identify the road's Gd(n0) and waviness; write a road spec")
    _common(road, vehicle_positional=True)
    road.add_argument("--out", metavar="road.yaml", required=True, help="road spec to write")
    road.add_argument("--band", metavar="F0:F1", default="1:25", help="temporal band of the fit [Hz] (default 1:25)")
    road.add_argument("--plot", metavar="psd.png", help="write the identified PSD, the fit and the ISO classes")
    road.set_defaults(func=run_road)


def _segment(args) -> dict:
    from damperopt.models.logs.report import parse_range

    return {k: parse_range(getattr(args, k), k) for k in ("speed", "ay", "time")}


def _dump(obj) -> None:
    from damperopt.jsonio import dumps

    print(dumps(obj, indent=2))


def _shares_line(s: dict) -> str:
    return (f"LS bump {100 * s['low_speed_bump']:5.1f} %  HS bump {100 * s['high_speed_bump']:5.1f} %  "
            f"LS reb {100 * s['low_speed_rebound']:5.1f} %  HS reb {100 * s['high_speed_rebound']:5.1f} %")


def _log_line(info: dict) -> str:
    gaps = sum(len(c.get("gaps", [])) for c in info["channels"].values() if isinstance(c, dict))
    sel = "" if info.get("selected_s") is None else f", {info['selected_s']:.1f} s selected"
    return (f"log: {info['source']} ({info['format']}), {info['rate_hz']:g} Hz, {info['duration_s']:.1f} s{sel}, "
            f"jitter {100 * info['jitter']:.1f} %, {gaps} gap(s)")


def run_show(args: argparse.Namespace) -> int:
    from damperopt.models.logs.report import plot_histograms, show

    out = show(args.log, args.map, vehicle=args.vehicle, knee=args.knee, segment=_segment(args),
               window_ms=args.window_ms)
    if args.plot:
        out["plots"] = [str(p) for p in plot_histograms(out, args.plot)]
    if args.json:
        _dump(out)
        return 0
    print(_log_line(out["log"]))
    for c, d in out["dampers"].items():
        print(f"damper {c}: v_rms {1e3 * d['velocity_rms_m_s']:6.1f} mm/s, knee {1e3 * d['knee_m_s'][0]:g}/"
              f"{1e3 * d['knee_m_s'][1]:g} mm/s: {_shares_line(d['shares'])}")
    for k, v in (out.get("derived") or {}).items():
        if k == "wheel_load":
            for c, d in v.items():
                print(f"wheel load {c}: {d}" if c == "not_estimated" else
                      f"wheel load {c}: mean {d['mean_n']:.0f} N, rms {d['rms_n']:.0f} N, DLC {d['dlc']:.3f}")
        elif v is not None:
            print(f"{k}: {v:.4g}")
    return 0


def run_compare(args: argparse.Namespace) -> int:
    from damperopt.models.logs.report import compare, plot_histograms

    out = compare(args.log, args.vehicle, road=args.road, channel_map=args.map, knee=args.knee,
                  segment=_segment(args), window_ms=args.window_ms)
    if args.plot:
        out["plots"] = [str(p) for p in plot_histograms(out, args.plot)]
    if args.json:
        _dump(out)
        return 0
    print(_log_line(out["log"]))
    classes = ", ".join(f"{c['speed_m_s']:.1f} m/s ({100 * c['share']:.0f} %)" for c in out["speed_classes"])
    print(f"model: quarter car per corner at {classes}, {out['simulated_s']:g} s simulated, on "
          f"{out['road']} ({out['road_source']})")
    for c, d in out["corners"].items():
        print(f"damper {c}: KS {d['ks_statistic']:.3f}, L1 bins {d['l1_bin_error']:.3f}; v_rms log "
              f"{1e3 * d['log']['velocity_rms_m_s']:.1f} / model {1e3 * d['model']['velocity_rms_m_s']:.1f} mm/s")
        print(f"  log   {_shares_line(d['log']['shares'])}")
        print(f"  model {_shares_line(d['model']['shares'])}")
    return 0


def run_road(args: argparse.Namespace) -> int:
    from damperopt.models.logs.report import parse_range, road

    est = road(args.log, args.vehicle, channel_map=args.map, segment=_segment(args),
               band_hz=parse_range(args.band, "band"), window_ms=args.window_ms)
    Path(args.out).write_text(est.to_yaml(Path(args.log).name), encoding="utf-8")
    if args.plot:
        from damperopt.models.logs.report import plot_road

        plot_road(est, args.plot)
    if args.json:
        _dump(est.to_dict())
    else:
        (g0, g1), (w0, w1) = est.gd_n0_interval, est.waviness_interval
        print(f"road: Gd(n0) = {est.gd_n0:.4g} m^3 ({g0:.4g} .. {g1:.4g}), w = {est.waviness:.3f} "
              f"({w0:.3f} .. {w1:.3f}), {100 * est.confidence:g} % intervals; ISO 8608 class {est.iso_class}; "
              f"fitted over {est.band_n[0]:.3g}-{est.band_n[1]:.3g} cycles/m; written to {args.out}")
    for w in est.details.get("warnings", []):
        print(f"warning: {w}", file=sys.stderr)
    return 0
