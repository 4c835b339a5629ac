"""``damperopt simulate --model full``: JSON keys per wheel (FL, FR, RL, RR) and handling keys
(docs/interfaces.md, docs/scenarios.md); a bad scenario exits 2 with the field named."""

import json
from pathlib import Path

from damperopt.api.cli import main

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "ure05e_vehicle.yaml"


def test_simulate_full_json(tmp_path, capsys):
    sc = tmp_path / "step.yaml"
    sc.write_text("kind: step_steer\nspeed: 16.1\nsteering_wheel_angle: 10\nduration: 2.0\n")
    assert main(["simulate", str(EXAMPLE), str(sc), "--model", "full", "--json",
                 "--set", "front.damper.c=3500"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["model"] == "full" and doc["scenario"] == "step_steer"
    m = doc["metrics"]
    for w in ("FL", "FR", "RL", "RR"):
        # a step steer on a flat road: the load transfer and travel, not a ride RMS (issue 17)
        assert {"fz_mean", "lift_off_fraction", "travel_peak"} == set(m[w])
    assert {"fz_mean", "roll_angle_mean", "lateral_acceleration_mean", "yaw_rate_mean",
            "steering_wheel_angle_mean", "speed"} <= set(m["handling"])
    assert {"steady_state", "response_time", "peak_response_time", "overshoot", "settling_time",
            "passes"} <= set(m["iso7401"]["yaw_rate"])


def test_simulate_full_bad_radius_exits_2(tmp_path, capsys):
    sc = tmp_path / "skid.yaml"
    sc.write_text("kind: skidpad\nradius: 0.5\nspeed: 5\n")
    assert main(["simulate", str(EXAMPLE), str(sc), "--model", "full"]) == 2
    assert "scenario.radius = 0.5" in capsys.readouterr().err
