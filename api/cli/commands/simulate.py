"""``damperopt simulate VEHICLE.yaml SCENARIO.yaml --model quarter|half|full [--corner front|rear] [--set P=V ...]
[--out traces.csv] [--json]``.

Printed metrics carry their units, trace columns are named ``<quantity>_<unit>``, and each
scenario kind prints only the metrics that mean something for it (a steer manoeuvre on a
flat road has no tyre-load fluctuation to speak of). A skidpad that slid or a run that
diverged (the car spun) exits 1 with the reason.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import sys

from damperopt.jsonio import dumps

#: Units of every metric simulate prints (docs/scenarios.md).
METRIC_UNITS = {
    "fz_rms": "N", "fz_dlc": "-", "fz_mean": "N", "lift_off_fraction": "-", "body_acc_rms": "m/s^2",
    "travel_rms": "m", "travel_peak": "m", "damper_velocity_rms": "m/s", "drift": "m",
    "settling_time": "s", "peak_overshoot": "-", "steady_state_error": "m", "peak": "m", "final": "m",
    "input_start_s": "s", "roll_angle_mean": "rad", "lateral_acceleration_mean": "m/s^2",
    "yaw_rate_mean": "rad/s", "steering_wheel_angle_mean": "deg", "speed": "m/s", "response_time": "s",
    "overshoot": "-", "lateral_acceleration": "m/s^2", "yaw_rate": "rad/s", "roll_angle": "rad",
    "roll_rate": "rad/s", "road_wheel_angle": "rad", "gain_yaw_rate": "1/s", "peak_yaw_rate": "rad/s",
    # event scenarios (models.events)
    "fz_min": "N", "fz_peak": "N", "lift_off_time": "s", "body_acc_peak": "m/s^2", "damper_velocity_peak": "m/s",
    "pitch_peak": "rad", "pitch_rate_peak": "rad/s", "roll_rate_peak": "rad/s",
}

#: Units of the trace columns, by the quantity's name (before the wheel or axle suffix).
TRACE_UNITS = {
    "body_acc": "m_s2", "body_z": "m", "damper_velocity": "m_s", "fz": "N", "travel": "m", "z_s": "m",
    "zr": "m", "lateral_acceleration": "m_s2", "road_wheel_angle": "rad", "roll_angle": "rad",
    "roll_rate": "rad_s", "yaw_rate": "rad_s", "steering_wheel_angle_deg": "", "pitch": "rad",
}

#: Per-wheel metrics of a steer manoeuvre on a flat road: the load transfer and the travel it
#: takes, not a ride-quality RMS (an RMS of a step is not a fluctuation).
STEER_WHEEL_METRICS = ("fz_mean", "lift_off_fraction", "travel_peak")
#: What the handling block means on a straight line: only the speed (the rest is ~0 by symmetry).
STRAIGHT_HANDLING = ("speed",)


def trace_column(name: str) -> str:
    """A trace column name with its unit: ``fz_FL`` -> ``fz_FL_N``, ``yaw_rate`` -> ``yaw_rate_rad_s``."""
    for q in sorted(TRACE_UNITS, key=len, reverse=True):
        if name == q or name.startswith(q + "_"):
            unit = TRACE_UNITS[q]
            return f"{name}_{unit}" if unit else name
    return name


def units_of(metrics: dict) -> dict:
    """The unit of every metric name found in a metrics document."""
    found: dict = {}

    def walk(d):
        for k, v in d.items():
            if isinstance(v, dict):
                walk(v)
            elif k in METRIC_UNITS:
                found[k] = METRIC_UNITS[k]
    walk(metrics)
    return dict(sorted(found.items()))


def _line(m: dict) -> str:
    return ", ".join(f"{k} {v:.4g} {METRIC_UNITS.get(k, '').strip('-')}".rstrip() for k, v in m.items()
                     if isinstance(v, float))


def relevant_metrics(kind: str, metrics: dict, has_road: bool) -> dict:
    """The full car's metrics document with only what means something for ``kind``."""
    wheels = ("FL", "FR", "RL", "RR")
    out = {}
    for label, block in metrics.items():
        if isinstance(block, dict) and label in wheels:
            if kind in ("step_steer", "ramp_steer", "pulse_steer", "sine_sweep") and not has_road:
                block = {k: v for k, v in block.items() if k in STEER_WHEEL_METRICS}
            out[label] = block
        elif label == "handling" and kind == "straight_line":
            out[label] = {k: v for k, v in block.items() if k in STRAIGHT_HANDLING}
        elif isinstance(block, dict) and "handling" in block:   # a skidpad direction
            out[label] = relevant_metrics(kind, block, has_road)
        else:
            out[label] = block
    return out


def add_parser(sub) -> None:
    p = sub.add_parser("simulate", help="simulate one scenario and print its metrics",
                       description="Run one scenario file and print its metrics with units: straight_line or bump "
                                   "on the quarter or half car (per axle: front/rear), or straight_line, skidpad, "
                                   "step_steer, ramp_steer, pulse_steer, sine_sweep on the full car (per wheel "
                                   "FL, FR, RL, RR, handling and ISO 7401 blocks); the events kerb, braking and "
                                   "acceleration on quarter, half and full (per wheel and a body block). "
                                   "Examples: examples/scenarios/. "
                                   "Exit 1 if a skidpad slid or the run diverged (the car spun).")
    p.add_argument("vehicle_file", metavar="VEHICLE.yaml")
    p.add_argument("scenario_file", metavar="SCENARIO.yaml")
    p.add_argument("--model", default="quarter", metavar="MODEL",
                   help="quarter, half (ride scenarios) or full (the full-car scenarios); default quarter")
    p.add_argument("--corner", choices=("front", "rear"), default="front",
                   help="the quarter car's corner (default front)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="PATH=VALUE",
                   help="override a vehicle field, e.g. front.damper.c=3000 (repeatable)")
    p.add_argument("--out", metavar="traces.csv",
                   help="write the time histories as CSV (columns <quantity>_<unit>, t_s first)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from damperopt.models.scenarios import run_scenario
    from damperopt.models.vehicle import load_vehicle
    from damperopt.spec import load_document

    from damperopt.errors import SimulationDiverged

    vehicle = load_vehicle(args.vehicle_file, args.overrides)
    doc = load_document(args.scenario_file)
    if args.model not in ("quarter", "half", "full"):
        from damperopt.errors import InputError

        raise InputError(f"--model = {args.model!r}: must be one of quarter, half, full", field="--model")
    try:
        from damperopt.models.events import EVENT_KINDS
        if isinstance(doc, dict) and doc.get("kind") in EVENT_KINDS:
            return _run_event(args, vehicle, doc)
        if args.model == "full":
            return _run_full(args, vehicle, doc)
        out = run_scenario(vehicle, doc, args.model, args.corner, keep_traces=bool(args.out),
                           base_dir=Path(args.scenario_file).resolve().parent)
    except SimulationDiverged as exc:
        print(f"damperopt: simulate: the run diverged (the car spun or left the road): {exc}", file=sys.stderr)
        return 1
    res = out.pop("result")
    if args.out:
        names = sorted(res.traces)
        data = np.column_stack([res.time] + [res.traces[k][:, 0] for k in names])
        np.savetxt(args.out, data, delimiter=",", header=",".join(["t_s"] + [trace_column(k) for k in names]),
                   comments="", fmt="%.9g")
    out["units"] = units_of(out["metrics"])
    if args.json:
        print(dumps(out))
        return 0
    print(f"{out['model']} car, {out['scenario']}")
    for wheel, m in out["metrics"].items():
        if wheel == "sprung_mass":
            print("sprung mass: " + _line(m))
            continue
        print(f"{wheel}: " + _line(m))
    return 0


def _run_event(args, vehicle, doc) -> int:
    """A kerb, braking or acceleration event (models.events) on any model: metrics only."""
    from damperopt.errors import InputError
    from damperopt.models.events import simulate_document

    if args.out:
        raise InputError("--out: the event scenarios (kerb, braking, acceleration) report metrics only",
                         field="--out")
    out = simulate_document(vehicle, doc, args.model, args.corner,
                            base_dir=Path(args.scenario_file).resolve().parent)
    out["units"] = units_of(out["metrics"])
    if args.json:
        print(dumps(out))
        return 0
    print(f"{out['model']} car, {out['scenario']}")
    for wheel, m in out["metrics"].items():
        print(f"{wheel}: " + _line(m))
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
        np.savetxt(args.out, data, delimiter=",", header=",".join(["t_s"] + [trace_column(k) for k in names]),
                   comments="", fmt="%.9g")
    out["metrics"] = relevant_metrics(out["scenario"], out["metrics"], bool(doc.get("road")))
    out["units"] = units_of(out["metrics"])
    blocks = out["metrics"]
    blocks = blocks if "handling" not in blocks else {"": blocks}
    slid = [(label or out["scenario"], "the car slid: " + str(m.get("slid_reason")))
            for label, m in blocks.items() if m.get("slid")]
    slid += [(label or out["scenario"], str(m["iso7401"].get("reason") or "the car spun"))
             for label, m in blocks.items()
             if isinstance(m.get("iso7401"), dict) and (m["iso7401"].get("spun") or m["iso7401"].get("steady") is False)]
    if args.json:
        print(dumps(out))
        return _slid_exit(slid)
    print(f"full car, {out['scenario']}")
    for label, m in blocks.items():
        if label:
            print(f"[{label}]")
        for wheel in ("FL", "FR", "RL", "RR"):
            print(f"{wheel}: " + _line(m[wheel]))
        print("handling: " + _line(m["handling"]))
        if "iso7401" in m:
            for key in ("yaw_rate", "lateral_acceleration"):
                r = m["iso7401"][key]
                unit = METRIC_UNITS[key]
                if not isinstance(r.get("steady_state"), float):
                    print(f"{key}: no ISO 7401 numbers (no steady state), passes {r['passes']}")
                    continue
                print(f"{key}: " + ", ".join(
                    f"{k} {r[k]:.4g} {unit if k == 'steady_state' else METRIC_UNITS.get(k, '').strip('-')}".rstrip()
                    for k in ("steady_state", "response_time", "overshoot", "settling_time")
                    if isinstance(r.get(k), float)) + f", passes {r['passes']}")
        if "slid" in m:
            print(f"slid: {m['slid']}" + (f" ({m['slid_reason']})" if m["slid"] else ""))
        iso = m.get("iso7401")
        if isinstance(iso, dict) and "spun" in iso:
            print(f"spun: {iso['spun']}, steady state: {iso.get('steady')}"
                  + (f" ({iso['reason']})" if iso.get("reason") else ""))
    return _slid_exit(slid)


def _slid_exit(slid: list) -> int:
    """Exit 1 with the reason when a skidpad slid or a steer manoeuvre spun or found no steady
    state (its metrics are not a result)."""
    for label, reason in slid:
        print(f"damperopt: simulate: {label}: {reason}", file=sys.stderr)
    return 1 if slid else 0
