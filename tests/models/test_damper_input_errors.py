"""Bad input for dampers, vehicles and dyno files: one table, every message matched.

Each row: what is given, the callable that must reject it with InputError, and a regular
expression the message must match (the field path, the value and the allowed range).
"""

import copy
from pathlib import Path

import numpy as np
import pytest
import yaml

from damperopt.models.dampers import parse_damper
from damperopt.models.dyno import read_dyno
from damperopt.models.vehicle import apply_overrides, parse_vehicle
from damperopt.errors import InputError

VEHICLE = yaml.safe_load((Path(__file__).resolve().parents[2] / "examples" / "ure05e_vehicle.yaml").read_text())
DUAL = {"model": "dual_rate", "c": 3000, "e_d": 0.3, "knee": 0.05, "c_high": 1500}


def vehicle_with(path, value):
    doc = copy.deepcopy(VEHICLE)
    node = doc
    *head, last = path.split(".")
    for part in head:
        node = node[part]
    node[last] = value
    return doc


def loop_csv(cycles):
    t = np.arange(0, cycles, 0.002)
    x = 0.02 * np.sin(2 * np.pi * t)
    f = 3000 * np.gradient(x, t)
    lines = "\n".join(f"{a},{b},{c}" for a, b, c in zip(t, x, f))
    return "time_s,displacement_m,force_N\n" + lines + "\n"


CASES = [
    ("e_d = 1", lambda: parse_damper({**DUAL, "e_d": 1.0}, "front.damper"),
     r"front\.damper\.e_d = 1\.0: Input should be less than 1"),
    ("e_d = -1.2", lambda: parse_damper({**DUAL, "e_d": -1.2}, "front.damper"),
     r"front\.damper\.e_d = -1\.2: Input should be greater than -1"),
    ("negative coefficient", lambda: parse_damper({**DUAL, "c_high": -5}, "rear.damper"),
     r"rear\.damper\.c_high = -5: Input should be greater than or equal to 0"),
    ("negative knee", lambda: parse_damper({"model": "four_way", "low_speed_compression": 1, "low_speed_rebound": 1,
                                            "high_speed_compression": 1, "high_speed_rebound": 1,
                                            "knee_compression": -0.01, "knee_rebound": 0.05}, "damper"),
     r"damper\.knee_compression = -0\.01: Input should be greater than or equal to 0"),
    ("table velocities not increasing",
     lambda: parse_damper({"model": "table", "velocity": [-0.1, 0.1, 0.05], "force": [-1, 1, 2]}, "damper"),
     r"damper\.velocity = \[-0\.1, 0\.1, 0\.05\]: must be strictly increasing"),
    ("table forces decreasing",
     lambda: parse_damper({"model": "table", "velocity": [-0.1, 0.0, 0.1], "force": [-1, 5, 2]}, "damper"),
     r"damper\.force = \[-1, 5, 2\]: must be non-decreasing in velocity"),
    ("unknown damper model", lambda: parse_damper({"model": "magnetorheological"}, "front.damper"),
     r"front\.damper\.model = 'magnetorheological': unknown damper model; "
     r"known damper models: dual_rate, four_way, linear, table"),
    ("unknown vehicle key", lambda: parse_vehicle(vehicle_with("front.sprng_rate", 1)),
     r"front\.sprng_rate: unknown key \(allowed keys: .*spring_rate"),
    ("unknown top-level key", lambda: parse_vehicle({**VEHICLE, "colour": "orange"}),
     r"colour: unknown key \(allowed keys: aero, allow_implausible, cg_height"),
    ("unknown damper key", lambda: parse_vehicle(vehicle_with("front.damper.kne", 0.05)),
     r"front\.damper\.kne: unknown key"),
    ("mass <= 0", lambda: parse_vehicle(vehicle_with("sprung_mass", 0)),
     r"sprung_mass = 0: Input should be greater than 0"),
    ("weight distribution 1", lambda: parse_vehicle(vehicle_with("weight_distribution_front", 1.0)),
     r"weight_distribution_front = 1\.0: Input should be less than 1"),
    ("motion ratio <= 0", lambda: parse_vehicle(vehicle_with("rear.motion_ratio", -2)),
     r"rear\.motion_ratio = -2: Input should be greater than 0"),
    ("bad --set path", lambda: apply_overrides(VEHICLE, ["front.dampr.c=3000"]),
     r"--set front\.dampr\.c: unknown path 'front\.dampr' \(allowed keys: .*damper"),
    ("bad --set syntax", lambda: apply_overrides(VEHICLE, ["front.damper.c"]), r"expected PATH=VALUE"),
    ("dyno missing columns", lambda: read_dyno(_tmp("t.csv", "time_s,force_N\n0,1\n")),
     r"t\.csv: missing columns: need velocity_m_s,force_N .* or time_s,displacement_m,force_N "
     r"\(raw loops; missing displacement_m\)"),
    ("dyno too few cycles", lambda: read_dyno(_tmp("loops.csv", loop_csv(2))),
     r"loops\.csv: too few cycles: found \d complete compression and \d complete rebound strokes; "
     r"need at least 3 of each"),
    ("dyno not numeric", lambda: read_dyno(_tmp("n.csv", "velocity_m_s,force_N\n0.1,abc\n")),
     r"n\.csv: column force_N, line 2: value 'abc' is not a finite number"),
]

_TMP: list[Path] = []


def _tmp(name, text):
    p = _TMP[0] / name
    p.write_text(text)
    return p


@pytest.mark.parametrize("case, call, message", CASES, ids=[c[0] for c in CASES])
def test_bad_input(tmp_path, case, call, message):
    _TMP[:] = [tmp_path]
    with pytest.raises(InputError, match=message):
        call()
