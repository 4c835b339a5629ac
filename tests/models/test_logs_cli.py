"""``damperopt log show|compare|road`` end to end on a synthesised MoTeC log."""

import json
from pathlib import Path

import pytest
import yaml

from damperopt.api.cli import main
from damperopt.models.logs.synthetic import synthesise_log, write_motec_csv
from damperopt.models.vehicle import load_vehicle
from damperopt.roads.profile import parse_road

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
DATA = Path(__file__).resolve().parents[1] / "data" / "logs"

@pytest.fixture(scope="module")
def VEHICLE(tmp_path_factory):
    """The URE05e example as it was when these figures were pinned: no anti-roll bars (the
    example now carries the study's bars, which change the static loads the log reconstructs)."""
    d = yaml.safe_load((EXAMPLES / "ure05e_vehicle.yaml").read_text())
    d["front"]["anti_roll_stiffness"] = 0.0
    d["rear"]["anti_roll_stiffness"] = 0.0
    p = tmp_path_factory.mktemp("vehicle") / "ure05e_vehicle.yaml"
    p.write_text(yaml.safe_dump(d))
    return str(p)

ROAD = {"kind": "iso8608", "gd_n0": 256e-6, "waviness": 2.0, "length": 1500.0, "seed": 3}


@pytest.fixture(scope="module")
def log_file(tmp_path_factory, VEHICLE):
    t, ch = synthesise_log(load_vehicle(VEHICLE), ROAD, 15.0, 60.0, rate=500.0, noise=5e-5, quantum=2e-5)
    p = tmp_path_factory.mktemp("logs") / "run.csv"
    write_motec_csv(p, t, ch)
    return p


def test_show_json(log_file, capsys, tmp_path, VEHICLE):
    assert main(["log", "show", str(log_file), "--vehicle", VEHICLE, "--json", "--plot", str(tmp_path)]) == 0
    out = json.loads(capsys.readouterr().out)
    d = out["dampers"]["FL"]
    assert set(d["shares"]) == {"low_speed_bump", "high_speed_bump", "low_speed_rebound", "high_speed_rebound"}
    assert sum(d["shares"].values()) == pytest.approx(1.0)
    assert 0.05 < d["velocity_rms_m_s"] < 0.5
    assert sum(d["histogram"]["fraction"]) == pytest.approx(1.0)
    assert out["log"]["format"] == "motec" and out["log"]["rate_hz"] == 500.0
    assert (tmp_path / "histogram_FL.png").stat().st_size > 1000
    wl = out["derived"]["wheel_load"]["FL"]
    assert 0.0 < wl["dlc"] < 1.0 and wl["mean_n"] == pytest.approx((69.95 + 8.5) * 9.80665, rel=1e-6)
    assert out["derived"]["heave_rms_m"] > 0


def test_road_writes_a_spec_a_job_can_use(log_file, tmp_path, capsys, VEHICLE):
    out = tmp_path / "road.yaml"
    png = tmp_path / "psd.png"
    assert main(["log", "road", str(log_file), VEHICLE, "--out", str(out), "--speed", "10:", "--plot", str(png)]) == 0
    assert png.stat().st_size > 1000
    assert "Gd(n0)" in capsys.readouterr().out
    text = out.read_text()
    assert "interval" in text  # beside the values, as comments
    spec = parse_road(yaml.safe_load(text))
    assert spec.kind == "iso8608"
    assert spec.gd_n0 == pytest.approx(256e-6, rel=0.2) and spec.waviness == pytest.approx(2.0, abs=0.2)


def test_compare_with_a_road_file(log_file, tmp_path, capsys, VEHICLE):
    road = tmp_path / "road.yaml"
    road.write_text(yaml.safe_dump({"road": dict(ROAD, seed=12)}))
    assert main(["log", "compare", str(log_file), VEHICLE, "--road", str(road), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["road_source"] == "given"
    assert out["corners"]["FL"]["ks_statistic"] < 0.05
    assert out["speed_m_s"] == pytest.approx(15.0)


def test_bad_input_exits_2(capsys):
    assert main(["log", "show", str(DATA / "motec_i2_export.csv")]) == 2
    assert "damper_FL: at 100 Hz" in capsys.readouterr().err
    assert main(["log", "show", str(DATA / "motec_i2_export.csv"), "--speed", "a:b"]) == 2
    assert "speed = 'a:b'" in capsys.readouterr().err
