"""``damperopt analyse`` and ``damperopt simulate``: JSON shape, exit codes, --set, --out.

The vehicle is the URE05e corner data (van Rijk 2010, table 3.1; wheelbase and pitch
inertia assumed), written to a temporary YAML file."""

import csv
import json

import pytest
import yaml

from damperopt.api.cli import main

CORNER = {"spring_rate": 61000.0, "motion_ratio": 2.0, "unsprung_mass": 8.5,
          "tyre": {"vertical_rate": 124496.0}, "damper": {"model": "linear", "c": 3000.0}}
VEHICLE = {"name": "URE05e", "wheelbase": 1.6, "inertia": {"roll": 25.0, "pitch": 95.0, "yaw": 110.0},
           "front": CORNER | {"corner_sprung_mass": 69.95}, "rear": CORNER | {"corner_sprung_mass": 69.15}}


@pytest.fixture
def files(tmp_path):
    v = tmp_path / "car.yaml"
    v.write_text(yaml.safe_dump(VEHICLE))
    s = tmp_path / "straight.yaml"
    s.write_text(yaml.safe_dump({"kind": "straight_line", "speed": 20.0, "settle": 0.5, "duration": 2.0,
                                 "road": {"kind": "psd", "c": 2e-7, "w": 2, "length": 60, "dx": 0.05, "seed": 2}}))
    return v, s, tmp_path


@pytest.mark.parametrize("model,names", [("eighth", ["bounce"]), ("quarter", ["bounce", "wheel_hop"]),
                                         ("half", ["bounce", "pitch", "rear_wheel_hop", "front_wheel_hop"])])
def test_analyse_json(files, capsys, model, names):
    v, _, _ = files
    assert main(["analyse", str(v), "--model", model, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["model"] == model
    f = [m["natural_frequency_hz"] for m in out["modes"]]
    assert f == sorted(f)
    assert sorted(m["name"] for m in out["modes"]) == sorted(names)
    for m in out["modes"]:
        assert set(m) >= {"name", "eigenvalue", "natural_frequency_hz", "damping_ratio", "shape"}
    # the URE05e study's at-the-damper C_crit = 2 sqrt(61000 * 69.95) = 4131 N s/m (van Rijk 2010, eq. 2.6)
    assert out["critical_damping"]["front"]["ure05e_at_damper_n_s_m"] == pytest.approx(4131, abs=1)
    assert out["critical_damping"]["front"]["physical_at_damper_n_s_m"] == pytest.approx(2 * 4131, abs=2)


def test_simulate_json_set_and_out(files, capsys):
    v, s, tmp = files
    trace = tmp / "tr.csv"
    assert main(["simulate", str(v), str(s), "--model", "half", "--set", "front.damper.c=4000",
                 "--out", str(trace), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["model"] == "half" and out["scenario"] == "straight_line"
    assert set(out["metrics"]) == {"front", "rear"}
    for key in ("fz_rms", "fz_dlc", "lift_off_fraction", "body_acc_rms", "travel_rms", "travel_peak",
                "damper_velocity_rms", "drift", "damper_velocity_histogram"):
        assert key in out["metrics"]["front"]
    with open(trace) as fh:
        rows = list(csv.reader(fh))
    assert rows[0][0] == "t_s" and "fz_front_N" in rows[0] and len(rows) > 1000


def test_simulate_quarter_rear_and_bad_input_exit_2(files, capsys):
    v, s, tmp = files
    assert main(["simulate", str(v), str(s), "--model", "quarter", "--corner", "rear", "--json"]) == 0
    assert set(json.loads(capsys.readouterr().out)["metrics"]) == {"rear"}
    assert main(["simulate", str(v), str(s), "--set", "front.unsprung_mass=-1"]) == 2
    assert "front.unsprung_mass" in capsys.readouterr().err
    bad = tmp / "bad.yaml"
    bad.write_text(yaml.safe_dump({"kind": "skidpad", "speed": 11.0}))
    assert main(["simulate", str(v), str(bad)]) == 2
    assert "full-car handling models" in capsys.readouterr().err
