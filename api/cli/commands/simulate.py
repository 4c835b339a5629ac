"""``damperopt simulate VEHICLE.yaml SCENARIO.yaml --model quarter|half [--corner front|rear] [--set P=V ...]
[--out traces.csv] [--json]``."""

from __future__ import annotations

import argparse
from pathlib import Path

from damperopt.jsonio import dumps


def add_parser(sub) -> None:
    p = sub.add_parser("simulate", help="simulate one ride scenario and print its metrics",
                       description="Run a straight_line or bump scenario with the quarter or half car and print "
                                   "the ride metrics per wheel (front/rear).")
    p.add_argument("vehicle_file", metavar="VEHICLE.yaml")
    p.add_argument("scenario_file", metavar="SCENARIO.yaml")
    p.add_argument("--model", default="quarter", metavar="MODEL",
                   help="quarter, half (ride scenarios) or full (the full-car scenarios); default quarter")
    p.add_argument("--corner", choices=("front", "rear"), default="front")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="PATH=VALUE",
                   help="override a vehicle field, e.g. front.damper.c=3000 (repeatable)")
    p.add_argument("--out", metavar="traces.csv", help="write the time histories as CSV")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from damperopt.models.scenarios import run_scenario
    from damperopt.models.vehicle import load_vehicle
    from damperopt.spec import load_document

    vehicle = load_vehicle(args.vehicle_file, args.overrides)
    doc = load_document(args.scenario_file)
    if args.model == "full":
        return _run_full(args, vehicle, doc)
    out = run_scenario(vehicle, doc, args.model, args.corner, keep_traces=bool(args.out),
                       base_dir=Path(args.scenario_file).resolve().parent)
    res = out.pop("result")
    if args.out:
        names = sorted(res.traces)
        data = np.column_stack([res.time] + [res.traces[k][:, 0] for k in names])
        np.savetxt(args.out, data, delimiter=",", header=",".join(["t_s"] + names), comments="", fmt="%.9g")
    if args.json:
        print(dumps(out))
        return 0
    print(f"{out['model']} car, {out['scenario']}")
    for wheel, m in out["metrics"].items():
        if wheel == "sprung_mass":
            print("sprung mass: " + ", ".join(f"{k} {v:.4g}" for k, v in m.items()))
            continue
        print(f"{wheel}: " + ", ".join(f"{k} {v:.4g}" for k, v in m.items() if isinstance(v, float)))
    return 0


def _run_full(args, vehicle, doc) -> int:
    """``--model full``: the full-car scenarios of models.handling (issue 5)."""
    import numpy as np

    from damperopt.models.handling import simulate_metrics
    from damperopt.errors import InputError

    out = simulate_metrics(vehicle, doc, keep_traces=bool(args.out))
    traces = out.pop("traces", None)
    if args.out:
        if traces is None:
            raise InputError("--out: the full car keeps traces for the steer scenarios (step_steer, ramp_steer, "
                             "pulse_steer, sine_sweep) only", field="--out")
        names = sorted(k for k in traces if k != "t")
        data = np.column_stack([traces["t"]] + [traces[k] for k in names])
        np.savetxt(args.out, data, delimiter=",", header=",".join(["t_s"] + names), comments="", fmt="%.9g")
    if args.json:
        print(dumps(out))
        return 0
    print(f"full car, {out['scenario']}")
    blocks = out["metrics"]
    blocks = blocks if "handling" not in blocks else {"": blocks}
    for label, m in blocks.items():
        if label:
            print(f"[{label}]")
        for wheel in ("FL", "FR", "RL", "RR"):
            print(f"{wheel}: " + ", ".join(f"{k} {v:.4g}" for k, v in m[wheel].items() if isinstance(v, float)))
        print("handling: " + ", ".join(f"{k} {v:.4g}" for k, v in m["handling"].items() if isinstance(v, float)))
        if "iso7401" in m:
            for key in ("yaw_rate", "lateral_acceleration"):
                r = m["iso7401"][key]
                print(f"{key}: " + ", ".join(f"{k} {r[k]:.4g}" for k in ("steady_state", "response_time",
                                                                          "overshoot", "settling_time")
                                              if isinstance(r.get(k), float)) + f", passes {r['passes']}")
        if "slid" in m:
            print(f"slid: {m['slid']}" + (f" ({m['slid_reason']})" if m["slid"] else ""))
    return 0
