"""``tyre.model: tir`` in a vehicle file, and ``damperopt tyre show``."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from damperopt.errors import InputError
from damperopt.models import magic_formula as mf
from damperopt.models.tir import read_tir
from damperopt.models.vehicle import load_vehicle

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data" / "tyres"
MF61 = DATA / "damperopt_fsae_10in_mf61.tir"
MF52 = DATA / "damperopt_fsae_13in_mf52.tir"


def _vehicle_with_tir(tmp_path: Path, front_tyre: dict) -> Path:
    data = yaml.safe_load((ROOT / "examples" / "ure05e_vehicle.yaml").read_text())
    data["front"]["tyre"] = front_tyre
    (tmp_path / "tyres").mkdir()
    shutil.copy(MF61, tmp_path / "tyres" / "front.tir")
    path = tmp_path / "car.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_tir_tyre_takes_vertical_values_from_the_file_relative_to_the_vehicle(tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)  # the file must be found relative to the vehicle file, not the working folder
    v = load_vehicle(_vehicle_with_tir(tmp_path, {"model": "tir", "file": "tyres/front.tir"}))
    t = v.front.tyre
    assert t.model == "tir" and Path(t.file) == (tmp_path / "tyres" / "front.tir").resolve()
    assert t.vertical_rate == 110000.0 and t.vertical_damping == 50.0
    assert t.radius == pytest.approx(0.2286 - 1100.0 / 110000.0, rel=1e-12)   # loaded radius at FNOMIN
    assert v.rear.tyre.model == "simple" and v.rear.tyre.vertical_rate == 124496


def test_values_stated_in_the_vehicle_win(tmp_path):
    v = load_vehicle(_vehicle_with_tir(tmp_path, {"model": "tir", "file": "tyres/front.tir",
                                                  "vertical_rate": 95000, "radius": 0.22}))
    assert v.front.tyre.vertical_rate == 95000 and v.front.tyre.radius == 0.22
    assert v.front.tyre.vertical_damping == 50.0


def test_tir_tyre_errors_name_the_field(tmp_path):
    with pytest.raises(InputError) as e:
        load_vehicle(_vehicle_with_tir(tmp_path, {"model": "tir", "file": "tyres/missing.tir"}))
    assert "front.tyre.file = 'tyres/missing.tir'" in str(e.value) and "cannot read" in str(e.value)
    assert e.value.field == "front.tyre.file"
    bad = tmp_path / "bad"
    bad.mkdir()
    path = _vehicle_with_tir(bad, {"model": "tir", "file": "tyres/front.tir"})
    tir = bad / "tyres" / "front.tir"
    tir.write_text(tir.read_text().replace("FITTYP                   = 61", "FITTYP = 7"))
    with pytest.raises(InputError, match=r"front.tyre.file = 'tyres/front.tir': .*front.tir:\d+: \[MODEL\] FITTYP = 7"):
        load_vehicle(path)
    other = tmp_path / "other"
    other.mkdir()
    with pytest.raises(InputError, match="model 'tir' needs the property file"):
        load_vehicle(_vehicle_with_tir(other, {"model": "tir", "vertical_rate": 1e5}))


def test_inline_vehicles_never_read_a_file_and_carry_the_content(tmp_path):
    """Over HTTP or in a job a vehicle is inline: a tyre file path is refused (no server
    file is read); the content travels as tyre.tir, so a job's hash covers it."""
    import copy

    v = load_vehicle(_vehicle_with_tir(tmp_path, {"model": "tir", "file": "tyres/front.tir"}))
    assert v.front.tyre.tir == MF61.read_text()
    doc = v.model_dump(exclude_none=True)
    from damperopt.models.vehicle import parse_vehicle

    again = parse_vehicle(copy.deepcopy(doc))            # inline: from the content, no file read
    assert again.front.tyre.vertical_rate == 110000.0 and again.front.tyre.lateral.model == "tir"
    doc2 = copy.deepcopy(doc)
    del doc2["front"]["tyre"]["tir"]
    with pytest.raises(InputError) as e:
        parse_vehicle(doc2, "vehicle")
    assert "vehicle.front.tyre.file" in str(e.value) and "read only for a vehicle read from a file" in str(e.value)
    assert e.value.field == "vehicle.front.tyre.file"
    bad = copy.deepcopy(doc)
    bad["front"]["tyre"] = {"model": "tir", "tir": MF61.read_text().replace("= 1.60 ", "= x ")}
    with pytest.raises(InputError, match=r"vehicle.front.tyre.tir: vehicle.front.tyre.tir:\d+: "
                                         r"\[LONGITUDINAL_COEFFICIENTS\] PCX1 = x: not a number"):
        parse_vehicle(bad, "vehicle")


def _cli(*argv):
    from damperopt.api.cli import main

    return main(list(argv))


def test_tyre_show_json(capsys):
    assert _cli("tyre", "show", str(MF52), "--json", "--load", "1200", "--camber", "1",
                "--slip-angles=-4,0,4", "--slip-ratios", "0,0.1") == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["magic_formula_version"] == "5.2" and doc["fittyp"] == 6
    assert "ISO-W" in doc["axes"] and "a positive slip angle gives a negative Fy" in doc["axes"]
    assert doc["unknown_keys"] == [k for k in read_tir(MF52).unknown]
    assert [ld["fz_N"] for ld in doc["loads"]] == [600.0, 1200.0, 1800.0]
    t = read_tir(MF52)
    g = math.radians(1)
    for ld in doc["loads"]:
        assert ld["slip_angle_deg"] == [-4.0, 0.0, 4.0] and ld["slip_ratio"] == [0.0, 0.1]
        np.testing.assert_allclose(ld["fy_N"], mf.fy0(t, ld["fz_N"], np.radians([-4, 0, 4]), g), rtol=1e-12)
        np.testing.assert_allclose(ld["fx_N"], mf.fx0(t, ld["fz_N"], [0, 0.1], g), rtol=1e-12)
        kya = -22.0 * 1500 * math.sin(2 * math.atan(ld["fz_N"] / 3300)) * (1 - 0.4 * g)
        assert ld["cornering_stiffness_N_per_rad"] == pytest.approx(kya, rel=1e-12)
        assert 1.0 < ld["peak_mu"] < 2.0


def test_tyre_show_text_and_plot(tmp_path, capsys):
    png = tmp_path / "curves.png"
    assert _cli("tyre", "show", str(MF61), "--plot", str(png)) == 0
    out = capsys.readouterr().out
    assert "MF 6.1 (FITTYP 61)" in out and "cornering stiffness" in out and "ISO-W" in out
    assert png.stat().st_size > 20000


def test_tyre_show_bad_input_exits_2(tmp_path, capsys):
    bad = tmp_path / "bad.tir"
    bad.write_text(MF61.read_text().replace("PDY1                     = 1.60", "PDY1 = abc"))
    assert _cli("tyre", "show", str(bad)) == 2
    err = capsys.readouterr().err
    assert "[LATERAL_COEFFICIENTS] PDY1 = abc: not a number" in err and "bad.tir:" in err
    assert _cli("tyre", "show", str(MF61), "--load", "-5") == 2
    assert "load = -5.0: must be a finite load > 0" in capsys.readouterr().err
