"""``damperopt simulate`` with every shipped scenario file (examples/scenarios/), in process
through the CLI's main: one file per scenario kind the registry runs, on every model that runs
it; shortened runs (the files' own physics, fewer seconds) so the test stays fast."""

import json
from pathlib import Path

import pytest
import yaml

from damperopt.api.cli import main
from damperopt.api.cli.commands.simulate import METRIC_UNITS
from damperopt.models.scenario_registry import FAMILIES, kinds_for

ROOT = Path(__file__).resolve().parents[2]
VEHICLE = ROOT / "examples" / "ure05e_vehicle.yaml"
SCENARIOS = ROOT / "examples" / "scenarios"
CASES = [(kind, model) for model in FAMILIES for kind in kinds_for(model)]


def test_every_registered_kind_has_an_example_file():
    assert {p.stem for p in SCENARIOS.glob("*.yaml")} == {k for k, _ in CASES}


def _short(kind, tmp_path):
    doc = yaml.safe_load((SCENARIOS / f"{kind}.yaml").read_text())
    assert doc["kind"] == kind
    doc["duration"] = min(doc.get("duration", 3.0), {"sine_sweep": 4.0, "skidpad": 2.0}.get(kind, 3.0))
    if kind == "skidpad":
        doc["settle"] = 1.0
    p = tmp_path / f"{kind}.yaml"
    p.write_text(yaml.safe_dump(doc))
    return p


@pytest.mark.parametrize("kind, model", CASES)
def test_simulate_each_example(kind, model, tmp_path, capsys):
    assert main(["simulate", str(VEHICLE), str(_short(kind, tmp_path)), "--model", model, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["scenario"] == kind
    # every metric printed has its unit, and only those that mean something are there
    assert set(out["units"]) <= set(METRIC_UNITS)
    blocks = out["metrics"]
    if kind == "skidpad":   # one block per direction
        (blocks,) = blocks.values()
        assert blocks["slid"] is False
    wheels = [m for w, m in blocks.items() if w in ("FL", "FR", "RL", "RR", "front", "rear")]
    assert wheels
    if kind in ("step_steer", "ramp_steer", "pulse_steer", "sine_sweep"):
        assert all("fz_rms" not in m and "body_acc_rms" not in m for m in wheels)
        assert all("fz_mean" in m for m in wheels)
    else:
        assert all("fz_rms" in m for m in wheels)
    if model == "full" and kind == "straight_line":
        assert set(out["metrics"]["handling"]) == {"speed"}
    # the text form prints units too
    assert main(["simulate", str(VEHICLE), str(_short(kind, tmp_path)), "--model", model]) == 0
    text = capsys.readouterr().out
    assert " N," in text or " N\n" in text


def test_trace_columns_carry_units(tmp_path, capsys):
    out = tmp_path / "t.csv"
    assert main(["simulate", str(VEHICLE), str(_short("bump", tmp_path)), "--model", "quarter", "--out", str(out)]) == 0
    cols = out.read_text().splitlines()[0].split(",")
    assert cols[0] == "t_s" and "fz_front_N" in cols and "travel_front_m" in cols and "body_acc_front_m_s2" in cols
    out = tmp_path / "s.csv"
    assert main(["simulate", str(VEHICLE), str(_short("step_steer", tmp_path)), "--model", "full", "--out",
                 str(out)]) == 0
    cols = out.read_text().splitlines()[0].split(",")
    assert {"yaw_rate_rad_s", "fz_FL_N", "lateral_acceleration_m_s2", "steering_wheel_angle_deg"} <= set(cols)


def test_a_slid_skidpad_exits_1_with_the_reason(tmp_path, capsys):
    """8.3 m at 11 m/s (a_y 14.6 m/s^2) is beyond the URE05e example's tyres."""
    doc = yaml.safe_load(_short("skidpad", tmp_path).read_text())
    doc["speed"] = 11.0
    p = tmp_path / "fast.yaml"
    p.write_text(yaml.safe_dump(doc))
    assert main(["simulate", str(VEHICLE), str(p), "--model", "full"]) == 1
    captured = capsys.readouterr()
    assert "slid: True" in captured.out and "the car slid: the tyres cannot give the axle forces" in captured.err


def test_help_names_every_model_and_kind(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["simulate", "--help"])
    assert exc.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    for kind, model in CASES:
        assert kind in text and model in text
    assert "examples/scenarios/" in text


def test_a_diverged_run_exits_1_with_the_reason(tmp_path, capsys, monkeypatch):
    """A run whose integration diverges (the stepping core's typed SimulationDiverged) is a
    failed run, not bad input: exit 1 and the reason on stderr."""
    import damperopt.models.scenarios as scenarios
    from damperopt.errors import SimulationDiverged

    def diverge(*_a, **_k):
        raise SimulationDiverged("state not finite at t = 1.234 s", time=1.234, step=0.001)

    monkeypatch.setattr(scenarios, "run_scenario", diverge)
    assert main(["simulate", str(VEHICLE), str(_short("bump", tmp_path)), "--model", "quarter"]) == 1
    err = capsys.readouterr().err
    assert "the run diverged" in err and "t = 1.234 s" in err


def test_a_spun_step_steer_exits_1_with_the_reason(tmp_path, capsys):
    """The URE05e study's 90 deg J-turn at 58 km/h spins the example car (body sideslip beyond
    the step steer's spin_sideslip): exit 1, the reason on stderr."""
    doc = yaml.safe_load(_short("step_steer", tmp_path).read_text())
    doc["steering_wheel_angle"] = 90.0
    p = tmp_path / "j.yaml"
    p.write_text(yaml.safe_dump(doc))
    code = main(["simulate", str(VEHICLE), str(p), "--model", "full"])
    captured = capsys.readouterr()
    assert code == 1 and "spun: True" in captured.out and "the car spun" in captured.err
