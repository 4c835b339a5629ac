"""``damperopt damper show|fit`` end to end through api.cli.main."""

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from damperopt.api.cli import main

ROOT = Path(__file__).resolve().parents[2]
VEHICLE = ROOT / "examples" / "ure05e_vehicle.yaml"
DYNO = ROOT / "examples" / "dyno_peaks_example.csv"


def test_show_json(capsys):
    assert main(["damper", "show", str(VEHICLE), "--axle", "front", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    front = out["axles"]["front"]
    # URE05e C_crit 4131 N s/m in the study's at-the-damper convention (S. van Rijk, URE05e damper
    # study, TU Eindhoven 2010, eq. 2.6), rounded there; the physical one is MR = 2 times it
    assert front["critical_damping_ure05e_at_damper_n_s_m"] == pytest.approx(4131, abs=0.5)
    assert front["critical_damping_n_s_m"] == pytest.approx(2 * 4131, abs=1)
    assert front["zeta"]["low_speed_rebound"] == pytest.approx(3900 / front["critical_damping_n_s_m"])
    assert front["zeta_ure05e_at_damper"]["high_speed_compression"] == pytest.approx(0.363, abs=1e-3)
    assert front["zeta"]["high_speed_compression"] == pytest.approx(0.363 / 2, abs=1e-3)
    assert front["damping_ratio_convention"].startswith("physical")
    v = [p["velocity_m_s"] for p in front["points"]]
    assert min(v) == -0.3 and max(v) == 0.3 and 0.05 in v


def test_show_text_with_override(capsys):
    assert main(["damper", "show", str(VEHICLE), "--set", "rear.damper.e_d=0.6"]) == 0
    text = capsys.readouterr().out
    assert "[front]" in text and "[rear]" in text and "C_crit = 8263 N s/m" in text
    assert "URE05e at-the-damper convention 4131" in text


def test_show_units_imperial_and_metric_mm(capsys):
    """--units converts the printed table: 8263 N s/m = 47.18 lbf s/in = 8.263 N s/mm."""
    assert main(["damper", "show", str(VEHICLE), "--axle", "front", "--units", "imperial"]) == 0
    text = capsys.readouterr().out
    assert "C_crit = 47.18 lbf s/in" in text and "velocity [in/s]" in text and "force [lbf]" in text
    assert main(["damper", "show", str(VEHICLE), "--axle", "front", "--units", "metric-mm"]) == 0
    text = capsys.readouterr().out
    assert "C_crit = 8.263 N s/mm" in text and "velocity [mm/s]" in text


def test_fit_writes_yaml_and_plot(tmp_path, capsys):
    out, png = tmp_path / "damper.yaml", tmp_path / "fit.png"
    assert main(["damper", "fit", str(DYNO), "--model", "dual_rate", "--out", str(out), "--plot", str(png)]) == 0
    text = capsys.readouterr().out
    assert "RMS residual:" in text
    damper = yaml.safe_load(out.read_text())["damper"]
    # examples/dyno_peaks_example.csv was made from c = 3000, e_d = 0.3, knee 0.05, c_high 1500,
    # gas 60 N with 1 % + 2 N noise on 20 points: a few % is what 20 noisy points allow
    assert damper["c"] == pytest.approx(3000, rel=0.03) and damper["knee"] == pytest.approx(0.05, rel=0.05)
    assert png.stat().st_size > 1000


@pytest.mark.parametrize("model", ["four_way", "table"])
def test_fit_other_models_json(model, capsys):
    assert main(["damper", "fit", str(DYNO), "--model", model, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["model"] == model and out["rms_residual_n"] < 15


def test_force_velocity_plot(tmp_path):
    from damperopt.models.dampers import DualRateDamper
    from damperopt.optimizer.plots.dampers import plot_force_velocity

    p = tmp_path / "fv.png"
    plot_force_velocity({"old": DualRateDamper(c=11000, e_d=0.27, knee=0.05, c_high=3000),
                         "new": DualRateDamper(c=3000, e_d=0.3, knee=0.05, c_high=1500)}, p, critical_damping=8263)
    assert p.stat().st_size > 1000


def _peaks_csv(tmp_path, text):
    p = tmp_path / "dyno.csv"
    p.write_text(text)
    return p


@pytest.mark.parametrize("argv_tail, content, message", [
    # speed,force are accepted aliases now; a file with neither velocity nor force columns is refused
    (["damper", "fit", "{csv}", "--model", "table"], "time,temperature\n0,20\n1,21\n",
     "missing columns: need velocity_m_s,force_N"),
    (["damper", "show", str(VEHICLE), "--set", "front.damper.cc=1"], None, "unknown path 'front.damper.cc'"),
    (["damper", "show", str(VEHICLE), "--set", "front.damper.e_d=1.5"], None, "front.damper.e_d = 1.5"),
])
def test_bad_input_exits_2(tmp_path, capsys, argv_tail, content, message):
    argv = [a.replace("{csv}", str(_peaks_csv(tmp_path, content))) if content else a for a in argv_tail]
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_show_current_setting_in_clicks(tmp_path, capsys):
    """With the RT12e Öhlins TTX25 low-speed map on the front axle, the current c = 3000 N s/m is
    at the click position the map's own inverse interpolation gives (between 5: 4000 and 6: 2350)."""
    from damperopt.models.clicks import RT12E_OHLINS_TTX25_LOW_SPEED as RT12E, click_for, nearest_click

    doc = yaml.safe_load(VEHICLE.read_text())
    doc["front"]["click_maps"] = [RT12E]
    p = tmp_path / "v.yaml"
    p.write_text(yaml.safe_dump(doc))
    assert main(["damper", "show", str(p), "--axle", "front", "--json"]) == 0
    cl = json.loads(capsys.readouterr().out)["axles"]["front"]["clicks"]["low_speed"]
    c = doc["front"]["damper"]["c"]
    assert cl["coefficient_n_s_m"] == c and cl["click_position"] == pytest.approx(float(click_for(RT12E, c)))
    assert (cl["nearest_click"], cl["nearest_coefficient_n_s_m"]) == nearest_click(RT12E, c)
    assert main(["damper", "show", str(p), "--axle", "front"]) == 0
    assert f"nearest click {cl['nearest_click']}" in capsys.readouterr().out
