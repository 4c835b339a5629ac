"""Jobs end to end on the quarter car: windows, constraints, hashing, caching, bad input, export."""

import json

import numpy as np
import pandas as pd
import pytest

from damperopt.models.dampers import damper_force, parse_damper
from damperopt.optimizer.jobs import count_evaluations, parse_job, spec_hash
from damperopt.optimizer.run import run_job
from damperopt.errors import InputError


def _two_speeds(job_doc, **kw):
    """Two straight lines: the study's road at 20 m/s, and a wavy road (w = 3, long waves only)
    at 12 m/s. On a white-velocity road (w = 2) the tyre-load optimum does not depend on speed;
    on the wavy one body motion dominates and the optimum damping is higher."""
    doc = job_doc(**kw)
    slow = json.loads(json.dumps(doc["scenarios"][0]))
    slow.update(name="slow", speed=12.0, duration=40.0,
                road={"kind": "iso8608", "class": "C", "waviness": 3.0, "band": [0.011, 1.0], "length": 500,
                      "dx": 0.05, "seed": 2, "tracks": "identical"})
    doc["scenarios"].append(slow)
    return doc


def test_window_is_the_envelope_of_scenario_optima(job_doc, tmp_path):
    doc = _two_speeds(job_doc, search={"grid": {"c": 36}}, window={"points": 9})
    res = run_job(parse_job(doc), tmp_path)
    opt = {s["name"]: s["optimum"]["front"]["c"] for s in res["scenarios"]}
    assert opt["straight"] != opt["slow"]
    w = res["windows"]["front"]
    assert w["c"] == [min(opt.values()), max(opt.values())]
    lo_by = min(opt, key=opt.get)
    hi_by = max(opt, key=opt.get)
    assert w["bound_by"]["c"] == [lo_by, hi_by]
    # each scenario's own interval contains its optimum, within the (1 + tolerance) band
    for s in res["scenarios"]:
        a, b = s["intervals"]["front"]["c"]
        assert a <= s["optimum"]["front"]["c"] <= b
    # the recommended optimum lies inside the window, and the damping ratio is the physical one:
    # C_crit at the damper = MR^2 * 2 sqrt(k/MR^2 * m_s) = 2 MR sqrt(k m_s), MR = 2
    assert w["c"][0] <= res["optimum"]["front"]["c"] <= w["c"][1]
    assert w["critical_damping"] == pytest.approx(2 * 2.0 * np.sqrt(61000 * 69.95))
    assert w["damping_ratio"]["low_speed"][0] == pytest.approx(w["c"][0] / w["critical_damping"])
    assert set(res["artifacts"]) >= {"objective_vs_front_c.png", "damper_curves.png", "damper_velocity_histogram.png"}
    for name in res["artifacts"]:
        assert (tmp_path / name).stat().st_size > 5000


def test_constraints_remove_the_infeasible_part_of_the_envelope(job_doc):
    """A damper stroke the soft settings overrun. travel_peak falls with c, so every scenario's
    constrained optimum, and with them the window, must sit where c >= ~2900 N s/m; the wavy
    road's unconstrained optimum (2600) was below. (The shrinking of an envelope whose
    interior is infeasible is tested on its own in test_windows_revalving.py.)"""
    from damperopt.optimizer.evaluate import evaluate_vehicles, vehicle_with

    doc = _two_speeds(job_doc, search={"grid": {"c": 36}}, window={"points": 41})
    free = run_job(parse_job(doc), None, plots=False)
    probe = parse_job(doc)
    v = vehicle_with(probe.vehicle_spec(), {"front": {"c": 2900.0}}, "linear")
    _, raw = evaluate_vehicles(probe, [v], ["front"])
    stroke = float(max(r["travel_peak"][0, 0] for r in raw))  # the worst scenario's travel at 2900
    doc["vehicle"]["front"]["damper_stroke"] = stroke
    doc["constraints"] = {"travel_peak": "stroke"}
    res = run_job(parse_job(doc), None, plots=False)
    w0, w = free["windows"]["front"], res["windows"]["front"]
    assert w0["c"][0] < 2800  # unconstrained, the envelope reaches below
    assert 2800 <= w["c"][0] <= 3100  # grid step 200 N s/m
    for s in res["scenarios"]:
        assert s["optimum"]["front"]["c"] >= 2800
        assert max(s["metrics"]["travel_peak"].values()) <= stroke * 1.02
    assert w["c"][1] == w0["c"][1]


def test_revalving_numbers_are_the_damper_law(job_doc, tmp_path):
    doc = _two_speeds(job_doc, search={"damper_model": "dual_rate", "parameters": {"c": [2000, 5000], "e_d": [0.0, 0.5]},
                                       "grid": {"c": 4, "e_d": 3}}, window={"points": 5})
    res = run_job(parse_job(doc), tmp_path)
    df = pd.read_csv(tmp_path / "revalving.csv", comment="#")
    w = res["windows"]["front"]
    assert w["low_speed_rebound"] == pytest.approx([w["c"][0] * (1 + w["e_d"][0]), w["c"][1] * (1 + w["e_d"][1])])
    assert w["low_speed_compression"] == pytest.approx([w["c"][0] * (1 - w["e_d"][1]), w["c"][1] * (1 - w["e_d"][0])])
    # the sheet's band: the window where it has width, else the scenario intervals (revalving sheet tests)
    band = json.loads((tmp_path / "revalving.json").read_text())["axles"]["front"]["header"]["parameters"]
    for p in ("c", "e_d"):
        if w[p][1] > w[p][0]:
            assert [band[p]["min"], band[p]["max"]] == w[p]
    corners = [parse_damper({"model": "dual_rate", "c": c, "e_d": e, "knee": 0.05, "c_high": 1500})
               for c in (band["c"]["min"], band["c"]["max"]) for e in (band["e_d"]["min"], band["e_d"]["max"])]
    current = parse_damper(doc["vehicle"]["front"]["damper"])
    for _, row in df[df.axle == "front"].iterrows():
        v = row.velocity_m_s
        comp = [float(damper_force(s, v)) for s in corners]
        reb = [-float(damper_force(s, -v)) for s in corners]
        assert row.compression_min_N == pytest.approx(min(comp), abs=0.051)  # CSV rounds to 0.1 N
        assert row.compression_max_N == pytest.approx(max(comp), abs=0.051)
        assert row.rebound_min_N == pytest.approx(min(reb), abs=0.051)
        assert row.rebound_max_N == pytest.approx(max(reb), abs=0.051)
        assert row.current_compression_N == pytest.approx(float(damper_force(current, v)), abs=0.051)
    md = (tmp_path / "revalving.md").read_text()
    assert res["spec_hash"] in md and "damper_curves.png" in md


def test_same_job_same_hash_same_result_and_cache_hit(job_doc, tmp_path, monkeypatch):
    import damperopt.optimizer.evaluate as ev

    doc = job_doc(search={"grid": {"c": 8}})
    a, b = parse_job(doc), parse_job(json.loads(json.dumps(doc)))
    assert spec_hash(a) == spec_hash(b) and len(spec_hash(a)) == 64
    assert spec_hash(parse_job(job_doc(search={"grid": {"c": 9}}))) != spec_hash(a)
    r1 = run_job(a, None, cache_dir=tmp_path, plots=False)
    calls = []
    real = ev.scenario_batch
    monkeypatch.setattr(ev, "scenario_batch", lambda *args, **kw: calls.append(1) or real(*args, **kw))
    r2 = run_job(b, None, cache_dir=tmp_path, plots=False)
    assert calls == []  # everything came from the cache
    for r in (r1, r2):
        r.pop("elapsed_s")
    assert r1 == r2
    r3 = run_job(b, None, plots=False)  # no cache: recomputed, same numbers
    r3.pop("elapsed_s")
    assert calls and r3 == r1


def test_export_cli_writes_the_revalving_spec(job_doc, tmp_path, capsys):
    from damperopt.api.cli import main

    job_file = tmp_path / "job.json"
    job_file.write_text(json.dumps(job_doc(search={"grid": {"c": 6}})))
    out = tmp_path / "out"
    assert main(["optimise", str(job_file), "--out", str(out), "--quiet", "--no-cache"]) == 0
    printed = capsys.readouterr().out
    assert "front  c" in printed and "objective: baseline" in printed
    assert main(["export", str(out / "result.json"), "--format", "csv", "--out", str(tmp_path / "x.csv")]) == 0
    assert (tmp_path / "x.csv").read_text() == (out / "revalving.csv").read_text()
    assert main(["export", str(out / "result.json"), "--format", "md"]) == 0
    assert "# Revalving sheet" in capsys.readouterr().out
    assert main(["export", str(tmp_path / "nope.json")]) == 2


def _bad(job_doc, **kw):
    return job_doc(**kw)


@pytest.mark.parametrize("change, message", [
    ({"search": {"method": "newton"}}, r"search\.method = 'newton': unknown method; allowed: grid, scipy, surrogate, casadi"),
    ({"objective": {"metric": "grip"}}, r"objective\.metric = 'grip': unknown metric; allowed: fz_dlc"),
    ({"search": {"damper_model": "dual_rate", "parameters": {"e_d": [-1.2, 0.5]}, "grid": {"e_d": 3}}},
     r"search\.parameters\.e_d = \[-1\.2, 0\.5\]: bounds must satisfy low <= high, within strictly between -1 and 1"),
    ({"search": {"parameters": {"c": [5000, 1000]}}}, r"search\.parameters\.c = \[5000\.0, 1000\.0\]: bounds must satisfy low <= high"),
    ({"search": {"parameters": {"knee": [0.0, 0.1]}, "grid": {"knee": 3}}},
     r"search\.parameters\.knee: the linear damper has no parameter 'knee'; allowed: c"),
    ({"search": {"grid": {"c": 500}, "max_evaluations": 100}},
     r"search: the job needs \d+ evaluations, more than search\.max_evaluations = 100"),
    ({"search": {"grid": {}}}, r"search\.grid: give a number of points for c"),
    ({"name": "Bad Name!"}, r"name = 'Bad Name!': String should match pattern"),
    ({"model": "quarter", "scenarios": [{"name": "j", "kind": "step_steer", "speed": 16.1,
                                          "steering_wheel_angle": 90}]},
     r"scenarios\.0\.kind = 'step_steer': "),
    ({"scenarios": [{"name": "s", "kind": "straight_line", "speed": -3, "road": {"kind": "flat"}}]},
     r"scenarios\.0\.speed = -3"),
    ({"search": {"axles": ["front", "front"]}}, r"search\.axles = \['front', 'front'\]: give front and/or rear, each once"),
    ({"constraints": {"step_steer": {}}}, r"constraints\.step_steer: the job has no step_steer scenario"),
    ({"windoww": {}}, r"windoww: unknown key"),
])
def test_bad_jobs_are_refused_before_any_simulation(job_doc, change, message, monkeypatch):
    import damperopt.optimizer.evaluate as ev

    monkeypatch.setattr(ev, "scenario_batch", lambda *a, **k: pytest.fail("simulated a bad job"))
    doc = job_doc(**change)
    with pytest.raises(InputError, match=message):
        parse_job(doc)


def test_count_evaluations_matches_the_run(job_doc):
    job = parse_job(job_doc(search={"grid": {"c": 10}}))
    res = run_job(job, None, plots=False)
    assert res["evaluations"] <= count_evaluations(job)


@pytest.mark.slow
def test_parallel_workers_give_the_same_result(job_doc):
    """Splitting batches over joblib workers must not change a single number."""
    job = parse_job(job_doc(search={"grid": {"c": 6}}))
    one = run_job(job, None, n_jobs=1, plots=False)
    two = run_job(job, None, n_jobs=2, plots=False)
    for r in (one, two):
        r.pop("elapsed_s")
    assert one == two
