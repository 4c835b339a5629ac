"""The supplier's revalving sheet: header = table = result.json, and every format carries the
same numbers (each read back: CSV with pandas, JSON, the Markdown table, the PDF's embedded
rows and, where poppler's pdftotext is installed, the PDF's printed text)."""

import copy
import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from damperopt.api.cli import main
from damperopt.models.dampers import damper_force, parse_damper
from damperopt.models.vehicle import load_vehicle
from damperopt.optimizer.revalving import POINT_NOTE, SHEET_COLUMNS, read_pdf_rows, revalving_sheet

ROOT = Path(__file__).resolve().parents[2]
LBF = 4.4482216152605   # N per lbf (0.45359237 kg x 9.80665 m/s^2, exact definitions)


@pytest.fixture(scope="module")
def quarter(tmp_path_factory):
    """The shipped quarter-car job (linear damper; its window has no width, 2 % intervals)."""
    out = tmp_path_factory.mktemp("q")
    assert main(["optimise", str(ROOT / "examples" / "quarter_car_job.yaml"), "--out", str(out), "--quiet",
                 "--no-cache"]) == 0
    return out, json.loads((out / "result.json").read_text())


def test_zero_width_window_is_a_point_recommendation_with_the_intervals_as_tolerance(quarter):
    out, doc = quarter
    sheet = revalving_sheet(doc)
    vehicle = load_vehicle(ROOT / "examples" / "ure05e_vehicle.yaml")
    for a in sheet.axles:
        w, opt = doc["windows"][a.axle]["c"], doc["optimum"][a.axle]["c"]
        assert w[0] == w[1] == opt                                   # the window has no width ...
        (iv,) = [s["intervals"][a.axle]["c"] for s in doc["scenarios"]]
        p = a.header["parameters"]["c"]
        assert a.header["status"] == POINT_NOTE                      # ... so it is not presented as a spec
        assert (p["min"], p["max"]) == (iv[0], iv[1]) and p["window"] == w and p["recommended"] == opt
        v = np.array([r["velocity_m_s"] for r in a.rows])
        assert v.max() >= 0.5
        current = getattr(vehicle, a.axle).damper
        for r in a.rows:                                             # table = header = the damper law
            vi = r["velocity_m_s"]
            assert r["compression_N"] == pytest.approx(opt * vi, abs=0.051)
            assert r["compression_min_N"] == pytest.approx(iv[0] * vi, abs=0.051)
            assert r["rebound_max_N"] == pytest.approx(iv[1] * vi, abs=0.051)
            assert r["current_compression_N"] == pytest.approx(float(damper_force(current, vi)), abs=0.051)
            assert r["current_rebound_N"] == pytest.approx(-float(damper_force(current, -vi)), abs=0.051)
            assert r["velocity_in_s"] == pytest.approx(vi / 0.0254, abs=5e-4)
            for k in ("compression", "rebound_min", "current_rebound"):
                assert r[f"{k}_lbf"] == pytest.approx(r[f"{k}_N"] / LBF, abs=0.05 / LBF + 0.005)  # both rounded
        # physical ratio: c / (2 MR sqrt(k m_s)); the URE05e one is MR times it
        hdr = a.header
        assert hdr["damping_ratio"]["low_speed_rebound"]["recommended"] == pytest.approx(
            opt / hdr["critical_damping_N_s_m"], abs=1e-4)
        assert hdr["damping_ratio_ure05e_at_damper"]["low_speed_rebound"]["recommended"] == pytest.approx(
            2 * hdr["damping_ratio"]["low_speed_rebound"]["recommended"], abs=2e-4)
        assert hdr["damping_ratio_convention"].startswith("physical")


def test_every_format_carries_the_same_numbers(quarter, tmp_path):
    out, doc = quarter
    sheet = revalving_sheet(doc)
    rows = [r for a in sheet.axles for r in a.rows]
    # CSV (what optimise wrote, and export writes the same)
    csv = pd.read_csv(out / "revalving.csv")
    assert list(csv.columns) == list(SHEET_COLUMNS)
    assert csv.to_dict("records") == rows
    assert main(["export", str(out / "result.json"), "--format", "csv", "--out", str(tmp_path / "x.csv")]) == 0
    assert (tmp_path / "x.csv").read_text() == (out / "revalving.csv").read_text()
    # JSON
    js = json.loads((out / "revalving.json").read_text())
    assert [r for a in js["axles"].values() for r in a["rows"]] == rows
    # Markdown: no Python text, every table cell the same number
    md = (out / "revalving.md").read_text()
    assert "None" not in md and "{'" not in md and "[" + "'" not in md
    md_rows = [ln for ln in md.splitlines() if re.match(r"^\| \d", ln)]
    forces = ("compression", "compression_min", "compression_max", "rebound", "rebound_min", "rebound_max",
              "current_compression", "current_rebound")
    expected = []
    for a in sheet.axles:            # per axle a table in N, then one in lbf
        for unit in ("N", "lbf"):
            expected += [[r["velocity_m_s"], r["velocity_in_s"], *(r[f"{k}_{unit}"] for k in forces)] for r in a.rows]
    assert [[float(x) for x in ln.strip("| ").split(" | ")] for ln in md_rows] == expected
    # PDF: one page; its embedded rows, and its printed table where pdftotext is available
    pdf = out / "revalving.pdf"
    assert pdf.read_bytes().count(b"/Type /Page\n") + pdf.read_bytes().count(b"/Type /Page ") >= 1
    assert read_pdf_rows(pdf) == rows
    assert main(["export", str(out / "result.json"), "--format", "pdf", "--out", str(tmp_path / "x.pdf")]) == 0
    assert read_pdf_rows(tmp_path / "x.pdf") == rows
    if shutil.which("pdftotext"):
        text = subprocess.run(["pdftotext", "-layout", str(pdf), "-"], capture_output=True, text=True,
                              check=True).stdout
        for r in rows:
            assert f"{r['compression_min_N']:.1f}" in text and f"{r['current_rebound_N']:.1f}" in text
        info = subprocess.run(["pdfinfo", str(pdf)], capture_output=True, text=True).stdout
        assert re.search(r"Pages:\s+1\b", info)


def test_window_with_width_is_the_band_and_header_knee_is_the_table_knee(quarter):
    """A dual-rate result (built from the quarter one): c has a window, e_d none; the band is the
    window for c, the intervals for e_d, and the table is the law at the band's corners with the
    header's fixed knee."""
    _, doc = quarter
    d = copy.deepcopy(doc)
    rec = {"model": "dual_rate", "c": 3000.0, "e_d": 0.2, "knee": 0.0833, "c_high": 1400.0, "friction": 0.0,
           "gas_force": 0.0, "progressivity": 1.0}
    d["revalving"]["axles"] = {"front": copy.deepcopy(doc["revalving"]["axles"]["front"])}
    d["revalving"]["axles"]["front"]["header"]["recommended_damper"] = rec
    d["optimum"] = {"front": {"c": 3000.0, "e_d": 0.2}}
    d["windows"] = {"front": {"c": [2500.0, 3500.0], "e_d": [0.2, 0.2]}}
    d["scenarios"] = [{"name": "a", "intervals": {"front": {"c": [2000.0, 3600.0], "e_d": [0.1, 0.4]}}},
                      {"name": "b", "intervals": {"front": {"c": [2400.0, 4000.0], "e_d": [0.15, 0.3]}}}]
    (a,) = revalving_sheet(d).axles
    p = a.header["parameters"]
    assert (p["c"]["min"], p["c"]["max"], p["c"]["tolerance_from"]) == (2500.0, 3500.0, "window")
    assert (p["e_d"]["min"], p["e_d"]["max"]) == (0.15, 0.3)          # intersection of the intervals
    assert a.header["status"] == "adjustment window"
    assert a.header["fixed_parameters"]["knee"] == 0.0833
    corners = [parse_damper({**rec, "c": c, "e_d": e}) for c in (2500, 3500) for e in (0.15, 0.3)]
    for r in a.rows:
        v = r["velocity_m_s"]
        assert r["compression_min_N"] == pytest.approx(min(float(damper_force(s, v)) for s in corners), abs=0.051)
        assert r["rebound_max_N"] == pytest.approx(max(-float(damper_force(s, -v)) for s in corners), abs=0.051)
        assert r["compression_N"] == pytest.approx(float(damper_force(parse_damper(rec), v)), abs=0.051)
    md = revalving_sheet(d, units="imperial").to_markdown()
    assert "knee [in/s] (not searched)**: 3.28" in md and "lbf s/in" in md and "None" not in md


def test_old_result_without_the_sheet_facts_is_refused_by_name(quarter, tmp_path):
    _, doc = quarter
    d = copy.deepcopy(doc)
    del d["revalving"]["axles"]["front"]["header"]["recommended_damper"]
    p = tmp_path / "old.json"
    p.write_text(json.dumps(d))
    assert main(["export", str(p), "--format", "md"]) == 2


def test_sheet_in_clicks_from_the_vehicles_click_map(job_doc, tmp_path):
    """A vehicle whose front damper has the RT12e Öhlins TTX25 low-speed map: the sheet gives the
    tolerance band and the window in clicks, checked against the map's own interpolation."""
    from damperopt.models.clicks import RT12E_OHLINS_TTX25_LOW_SPEED as RT12E, coefficient_at
    from damperopt.optimizer.jobs import parse_job
    from damperopt.optimizer.run import run_job

    doc = job_doc(search={"grid": {"c": 15}}, scenarios=[{**job_doc()["scenarios"][0], "duration": 20.0}])
    doc["vehicle"]["front"]["click_maps"] = [RT12E]
    res = run_job(parse_job(doc), tmp_path)
    (a,) = revalving_sheet(res).axles
    band = a.header["parameters"]["c"]
    cl = a.header["clicks"]["low_speed"]
    assert cl["sets"] == "c" and cl["tolerance"]["window"] == [band["min"], band["max"]]
    for click in range(4, 26):
        assert (click in cl["tolerance"]["clicks"]) == (band["min"] <= coefficient_at(RT12E, click) <= band["max"])
    w = res["windows"]["front"]["c"]
    assert cl["window"]["window"] == w
    md = (tmp_path / "revalving.md").read_text()
    assert "clicks, low_speed adjuster (sets c)" in md and "None" not in md
    from damperopt.api.cli.commands.optimise import format_windows

    table = format_windows(res)       # what optimise prints: the windows, also in clicks
    tol = cl["tolerance"]["clicks"]
    assert re.search(rf"front\s+clicks low_speed \(tolerance\)\s+{tol[0]}\s+{tol[-1]}\s+click", table)


def test_plot_zeta_one_line_is_physical_critical_damping(quarter):
    """The sheet's force-velocity plot draws zeta = 1 at F = C_crit v with C_crit the physical
    critical damping at the damper, 2 MR sqrt(k m_s) (URE05e front: 8263 N s/m), whose
    eigenvalue check is tests/models/test_damping.py."""
    import matplotlib.pyplot as plt

    from damperopt.models.damping import critical_damping_physical
    from damperopt.optimizer.plots.dampers import draw_sheet_axle

    _, doc = quarter
    a = revalving_sheet(doc).axles[0]
    fig, ax = plt.subplots()
    draw_sheet_axle(ax, a, zetas=(1.0,))
    texts = [t for t in ax.texts if t.get_text() == "ζ = 1 (physical)"]
    assert len(texts) == 1
    (line,) = [ln for ln in ax.lines if ln.get_linestyle() == ":"]
    (v0, v1), (f0, f1) = line.get_xdata(), line.get_ydata()
    slope = (f1 - f0) / ((v1 - v0) * 1e-3)          # x in mm/s
    hdr = doc["revalving"]["axles"][a.axle]["header"]
    expected = float(critical_damping_physical(hdr["spring_rate_N_m"], hdr["corner_sprung_mass_kg"],
                                               hdr["motion_ratio"]))
    assert slope == pytest.approx(expected, rel=1e-4) and expected == pytest.approx(8263, abs=1)
    plt.close(fig)
