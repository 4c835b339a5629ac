"""``damperopt road``: output file, printout, plot, and exit status 2 for bad input."""

import json
import subprocess
import sys

import numpy as np
import pandas as pd

from damperopt.api.cli import main


def test_road_command_writes_csv_plot_and_check(tmp_path, capsys):
    spec = tmp_path / "road.yaml"
    spec.write_text("road: {kind: psd, c: 2.0e-6, w: 2, length: 1234, dx: 0.05, seed: 1}\n")
    out, plot = tmp_path / "road.csv", tmp_path / "psd.png"
    assert main(["road", str(spec), "--out", str(out), "--plot", str(plot)]) == 0
    text = capsys.readouterr().out
    assert "fitted Gd(n0)" in text and "target Gd(n0) = 0.0002 m^3 (class C)" in text
    df = pd.read_csv(out)
    assert list(df.columns) == ["x_m", "z_left_m", "z_right_m"]
    assert len(df) == 24681 and np.isclose(df.x_m.iloc[-1], 1234.0)
    assert plot.stat().st_size > 10_000 and plot.read_bytes()[:4] == b"\x89PNG"


def test_road_command_json(tmp_path, capsys):
    spec = tmp_path / "road.json"
    spec.write_text(json.dumps({"kind": "iso8608", "class": "B", "length": 3000, "seed": 2}))
    assert main(["road", str(spec), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["target"]["gd_n0"] == 64e-6 and doc["fitted"]["class"] == "B"
    assert abs(doc["fitted"]["w"] - 2) < 0.1


def test_bad_input_exits_2_without_traceback(tmp_path):
    spec = tmp_path / "bad.yaml"
    spec.write_text("road: {kind: iso8608, class: A, dx: 0.5}\n")
    proc = subprocess.run([sys.executable, "-m", "damperopt.api.cli", "road", str(spec)], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "road.dx = 0.5: too coarse" in proc.stderr and "Traceback" not in proc.stderr
    proc = subprocess.run([sys.executable, "-m", "damperopt.api.cli", "road", str(tmp_path / "missing.yaml")],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "file not found" in proc.stderr
