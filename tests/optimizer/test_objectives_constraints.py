"""Per-scenario objectives, weights as shares, metric constraints, bound_by, at_bound, bad input.

References: the URE05e front quarter car with a linear damper on the study's road at
20 m/s (the shared job of conftest.py). Its body-acceleration optimum in closed form is
the minimum of the frequency-domain RMS of the linear model over the road's band
(models.linear.spectral_rms, as test_search_methods.py does for the tyre load): 1537
N s/m. The time-domain RMS of the job's one 60 s road realisation has its own minimum
at 1525 N s/m (0.8 % off; the curve is flat: +2.1 % and +1.2 % at -25 % and +25 % in
c, so the realisation shifts the minimum); a 25 N s/m grid must land within 2 %.

A metric constraint is checked against a direct evaluation of the metric
(optimizer.evaluate.evaluate_vehicles, the same runner): travel_rms falls monotonically
with c (spectral: 5.6, 3.9, 3.2 mm at 1000, 2000, 3000 N s/m), so ``travel_rms <= L``
with L its value at c0 = 2030 N s/m (off every grid and line point) keeps c >= c0.
"""

import copy
import json

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from damperopt.errors import InputError
from damperopt.models.linear import road_velocity_psd, spectral_rms
from damperopt.models.quarter_car import quarter_car, quarter_car_state_space
from damperopt.optimizer.evaluate import evaluate_vehicles, vehicle_with
from damperopt.optimizer.jobs import count_evaluations, parse_job
from damperopt.optimizer.result import JobResult
from damperopt.optimizer.run import run_job

URE = dict(sprung_mass=69.95, unsprung_mass=8.5, spring_rate=61000.0, motion_ratio=2.0, tyre_rate=124496.0)
BAND = (0.011 * 20.0, 2.83 * 20.0)  # [Hz] the study's road band at 20 m/s


def _spectral(c: float, output: str) -> float:
    lin = quarter_car_state_space(quarter_car(**URE, damping=c))
    return spectral_rms(lin, lambda f: road_velocity_psd(f, 20.0, c=2e-6), BAND)[0][lin.output_index(output)]


def _metric_at(job_doc, c: float, metric: str) -> float:
    """The straight line's metric at front c, evaluated directly (the job's own runner)."""
    job = parse_job(job_doc())
    v = vehicle_with(job.vehicle_spec(), {"front": {"c": float(c)}}, "linear")
    _, raw = evaluate_vehicles(job, [v], ["front"])
    return float(raw[0][metric][0, 0])


def _with_body(doc, weight_fz=1.0, weight_body=1.0):
    """The straight line twice: its tyre load (fz_dlc, the default) and its body acceleration."""
    body = copy.deepcopy(doc["scenarios"][0])
    body.update(name="body", metric="body_acc_rms", weight=weight_body)
    doc["scenarios"][0]["weight"] = weight_fz
    doc["scenarios"].append(body)
    return doc


def test_a_scenario_metric_finds_the_closed_form_body_acceleration_optimum(job_doc):
    c_star = minimize_scalar(lambda c: _spectral(c, "body_acc_corner"), bounds=(500, 8000), method="bounded",
                             options={"xatol": 0.5}).x
    assert c_star == pytest.approx(1537, abs=5)
    doc = job_doc(search={"parameters": {"c": [1000, 2500]}, "grid": {"c": 61}})
    doc["scenarios"][0]["metric"] = "body_acc_rms"
    res = run_job(parse_job(doc), None, plots=False)
    sc = res["scenarios"][0]
    assert sc["metric"] == "body_acc_rms" and "normaliser" not in sc  # one metric: not normalised
    assert sc["optimum"]["front"]["c"] == pytest.approx(c_star, rel=0.02)
    assert sc["objective"] == pytest.approx(sc["metrics"]["body_acc_rms"]["front"], rel=1e-12)
    assert res["optimum"]["front"] == sc["optimum"]["front"]
    assert res["at_bound"] == [] and res["warnings"] == []


def test_weights_are_shares_and_terms_are_normalised_by_the_baseline(job_doc):
    runs = {}
    for w in ((1.0, 0.0), (0.0, 1.0), (1.0, 1.0)):
        doc = _with_body(job_doc(search={"parameters": {"c": [1000, 5000]}, "grid": {"c": 41}}), *w)
        runs[w] = run_job(parse_job(doc), None, plots=False)
    for w, first in (((1.0, 0.0), "straight"), ((0.0, 1.0), "body")):
        r = runs[w]
        own = next(s for s in r["scenarios"] if s["name"] == first)
        # a share of 0: the other scenario's optimum alone (to round-off: the term is normalised)
        assert r["optimum"]["front"]["c"] == pytest.approx(own["optimum"]["front"]["c"], rel=1e-12), w
    fz_opt = runs[(1.0, 0.0)]["optimum"]["front"]["c"]
    body_opt = runs[(0.0, 1.0)]["optimum"]["front"]["c"]
    assert body_opt < 2000 < 3000 < fz_opt
    both = runs[(1.0, 1.0)]
    assert body_opt < both["optimum"]["front"]["c"] < fz_opt
    # two metrics: each term over its value with the file's dampers, so the baseline scores 1
    assert both["baseline"]["objective"] == pytest.approx(1.0, abs=1e-12)
    for s in both["scenarios"]:
        assert s["normaliser"] == pytest.approx(both["baseline"]["per_scenario"][s["name"]], rel=1e-12)
    rec = parse_job(_with_body(job_doc()))
    v = vehicle_with(rec.vehicle_spec(), {"front": dict(both["optimum"]["front"])}, "linear")
    ev, _ = evaluate_vehicles(rec, [v], ["front"])
    norm = [s["normaliser"] for s in both["scenarios"]]
    assert both["objective"] == pytest.approx(np.mean(ev.objectives[0] / norm), rel=1e-9)
    assert both["objective_change"] == pytest.approx(both["objective"] - 1.0, rel=1e-9)


def test_a_max_constraint_cuts_the_window_where_the_monotone_metric_crosses_its_limit(job_doc):
    c0 = 2030.0
    limit = _metric_at(job_doc, c0, "travel_rms")
    assert _metric_at(job_doc, 1900.0, "travel_rms") > limit > _metric_at(job_doc, 2200.0, "travel_rms")
    doc = _with_body(job_doc(search={"parameters": {"c": [1000, 5000]}, "grid": {"c": 41}}, window={"points": 21}))
    doc["constraints"] = {"metrics": [{"scenario": "straight", "metric": "travel_rms", "max": limit}]}
    res = run_job(parse_job(doc), None, plots=False)
    label = f"straight: travel_rms <= {limit:g}"
    w = res["windows"]["front"]
    # the body optimum (1525 unconstrained) is stopped by the limit: the window's low edge is
    # where travel_rms crosses it, to 0.1 N s/m (the grid step is 100), and the limit bounds it
    assert w["c"][0] == pytest.approx(c0, abs=0.1)
    assert _metric_at(job_doc, w["c"][0], "travel_rms") <= limit
    assert w["bound_by"]["c"] == [label, "straight"]
    (lim,) = res["limits"]
    assert lim["label"] == label and lim["scenario"] == "straight" and lim["metric"] == "travel_rms"
    assert lim["binding"] and lim["active"] and lim["bounds"] == ["front.c low"]
    assert lim["recommendation"]["value"] == pytest.approx(
        _metric_at(job_doc, res["optimum"]["front"]["c"], "travel_rms"), rel=1e-9)
    # at the window's corners: the low one on the limit, the high one well inside it
    by_c = {c["setting"]["c"]: c for c in lim["corners"]}
    assert set(by_c) == set(w["c"])
    assert by_c[w["c"][0]]["margin"] == pytest.approx(0.0, abs=1e-6)
    assert by_c[w["c"][1]]["margin"] == pytest.approx(1 - by_c[w["c"][1]]["value"] / limit, rel=1e-9)
    assert by_c[w["c"][1]]["margin"] > 0.1
    assert lim["worst_margin"] == pytest.approx(0.0, abs=1e-6)
    assert res["warnings"] == []
    assert res["evaluations"] <= count_evaluations(parse_job(doc))


def test_a_constraint_that_never_binds_is_flagged(job_doc):
    doc = job_doc(search={"grid": {"c": 15}})
    doc["constraints"] = {"metrics": [{"scenario": "straight", "metric": "travel_peak", "max": 0.5},
                                      {"scenario": "straight", "metric": "fz_dlc", "min": 0.01}]}
    res = run_job(parse_job(doc), None, plots=False)
    assert [lim["binding"] for lim in res["limits"]] == [False, False]
    assert [lim["active"] for lim in res["limits"]] == [False, False]
    assert res["limits"][1]["sense"] == "min" and res["limits"][1]["recommendation"]["margin"] > 0.9
    assert all("never binds" in lim["note"] for lim in res["limits"])
    assert res["warnings"] == [f"not binding: straight: travel_peak <= 0.5; straight: fz_dlc >= 0.01: never binds: "
                               "satisfied at every one of the 18 points the search evaluated (the whole grid)"]


def test_at_bound_when_the_box_is_too_narrow_and_not_otherwise(job_doc, tmp_path):
    wide = run_job(parse_job(job_doc(search={"grid": {"c": 15}})), None, plots=False)
    assert wide["at_bound"] == [] and "search_bound" not in wide["windows"]["front"]["bound_by"]["c"]
    narrow = run_job(parse_job(job_doc(search={"parameters": {"c": [1000, 2500]}, "grid": {"c": 7}})), tmp_path)
    (flag,) = narrow["at_bound"]
    assert flag == {"axle": "front", "parameter": "c", "side": "high", "search_bound": 2500.0,
                    "what": ["optimum", "window low", "window high", "scenario straight"]}
    assert narrow["windows"]["front"]["bound_by"]["c"] == ["search_bound", "search_bound"]
    assert len(narrow["warnings"]) == 1 and narrow["warnings"][0].startswith("at_bound: front.c")
    written = json.loads((tmp_path / "result.json").read_text())
    assert written["at_bound"] == narrow["at_bound"]
    JobResult.model_validate(written)


def test_the_cli_prints_the_warnings(job_doc, tmp_path, capsys):
    import yaml

    from damperopt.api.cli import main

    doc = job_doc(search={"parameters": {"c": [1000, 2500]}, "grid": {"c": 4}}, window={"points": 5})
    doc["scenarios"][0]["duration"] = 10.0
    doc["constraints"] = {"metrics": [{"scenario": "straight", "metric": "travel_peak", "max": 0.5}]}
    path = tmp_path / "job.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert main(["optimise", str(path), "--out", str(tmp_path / "out"), "--no-cache", "--quiet"]) == 0
    err = capsys.readouterr().err
    assert "warning: at_bound: front.c sits on its search high bound 2500" in err
    assert "warning: not binding: straight: travel_peak <= 0.5: never binds" in err


def _bad(job_doc, change):
    doc = job_doc()
    change(doc)
    return doc


def _scenario(**kw):
    return lambda d: d["scenarios"][0].update(kw)


def _limits(*items):
    return lambda d: d.update(constraints={"metrics": list(items)})


def _two(**kw):
    def change(d):
        other = copy.deepcopy(d["scenarios"][0])
        other.update(name="other", **kw)
        d["scenarios"].append(other)
    return change


@pytest.mark.parametrize("change, message, field", [
    (_scenario(metric="grip"),
     r"^scenarios\.0\.metric = 'grip': unknown metric for a straight_line scenario; allowed: fz_rms, fz_dlc, fz_mean, "
     r"lift_off_fraction, body_acc_rms, travel_rms, travel_peak, damper_velocity_rms, drift$", "scenarios.0.metric"),
    (_scenario(metric="damper_velocity_histogram"), r"^scenarios\.0\.metric = 'damper_velocity_histogram': unknown",
     "scenarios.0.metric"),
    (_limits({"scenario": "straight", "metric": "grip", "max": 1}),
     r"^constraints\.metrics\.0\.metric = 'grip': unknown metric for scenario 'straight' \(straight_line\); "
     r"allowed: fz_rms, fz_dlc", "constraints.metrics.0.metric"),
    (_limits({"scenario": "kerb", "metric": "travel_peak", "max": 0.02}),
     r"^constraints\.metrics\.0\.scenario = 'kerb': the job has no such scenario; its scenarios: straight$",
     "constraints.metrics.0.scenario"),
    (_limits({"scenario": "straight", "metric": "travel_peak"}),
     r"^constraints\.metrics\.0: max, min: neither is given; give max and/or min", "constraints.metrics.0"),
    (_limits({"scenario": "straight", "metric": "travel_peak", "min": 0.03, "max": 0.02}),
     r"^constraints\.metrics\.0\.min = 0\.03, max = 0\.02: min must be <= max", "constraints.metrics.0"),
    (_limits({"scenario": "straight", "metric": "travel_peak", "maximum": 0.02}),
     r"^constraints\.metrics\.0\.maximum: unknown key", "constraints.metrics.0.maximum"),
    (_scenario(weight=-1.0), r"^scenarios\.0\.weight = -1\.0: Input should be greater than or equal to 0",
     "scenarios.0.weight"),
    (_scenario(weight=0.0), r"^scenarios: the objective scenarios' weights are all 0; give at least one a weight > 0",
     "scenarios"),
    (_two(weight=-0.5), r"^scenarios\.1\.weight = -0\.5: Input should be greater than or equal to 0",
     "scenarios.1.weight"),
    (lambda d: d.update(objective={"metric": "grip"}), r"^objective\.metric = 'grip': unknown metric; allowed: fz_dlc",
     "objective.metric"),
    (lambda d: d.update(objective={"normalise": "median"}), r"^objective\.normalise = 'median'",
     "objective.normalise"),
])
def test_bad_objectives_and_constraints_are_refused(job_doc, change, message, field, monkeypatch):
    import damperopt.optimizer.evaluate as ev

    monkeypatch.setattr(ev, "scenario_batch", lambda *a, **k: pytest.fail("simulated a bad job"))
    with pytest.raises(InputError, match=message) as info:
        parse_job(_bad(job_doc, change))
    assert info.value.field == field


def test_a_constraint_scenario_has_no_objective_metric(job_doc):
    doc = _bad(job_doc, _two(role="constraint", metric="travel_peak"))
    with pytest.raises(InputError, match=r"^scenarios\.1\.metric = 'travel_peak': only an objective scenario has an "
                                         r"objective metric; limit a constraint scenario's metric under "
                                         r"constraints\.metrics$"):
        parse_job(doc)


def test_to_boundary_closes_on_a_closed_form_boundary():
    """A limit x0^2 + x1^2 <= 2 (normalised excess (r^2 - 2) / 2) and an outcome-like limit
    (excess -1 / +1 across x0 = 0.3): each bracket's feasible end lands on the boundary,
    feasible, to 1e-6 of sqrt(2) for the smooth one (brackets as wide as a line step), within the bisection's 2^-6 for the step."""
    from damperopt.optimizer.pipeline.boundary import to_boundary
    from damperopt.optimizer.search import Evaluation, Evaluator

    def simulate(X):
        below = X[:, 1] < -5  # the step limit below x1 = -5, the circle above
        smooth = np.where(below, -1.0, ((X ** 2).sum(axis=1) - 2.0) / 2.0)
        step = np.where(below, np.where(X[:, 0] > 0.3, 1.0, -1.0), -1.0)
        E = np.stack([smooth, step], axis=1)
        V = np.maximum(E, 0).sum(axis=1)
        return Evaluation(X[:, :1], V, [None] * len(X), ("circle", "step"), E)

    ev = Evaluator(("x0", "x1"), np.array([-10.0, -10.0]), np.array([10.0, 10.0]), ("s",), np.ones(1), simulate)
    ok = np.array([[1.2, 0.0], [0.9, 0.9], [0.0, -6.0]])  # brackets of a line step: one feasible, one not
    bad = np.array([[1.6, 0.0], [1.1, 1.1], [1.0, -6.0]])
    B = to_boundary(ev, ok, bad)
    assert np.hypot(*B[0]) == pytest.approx(np.sqrt(2), abs=1e-6) and B[0, 1] == 0
    assert np.hypot(*B[1]) == pytest.approx(np.sqrt(2), abs=1e-6) and B[1, 0] == pytest.approx(B[1, 1])
    assert np.hypot(*B[:2].T).max() <= np.sqrt(2)  # the feasible end: never outside
    assert 0.3 - 1.0 / 2 ** 6 <= B[2, 0] <= 0.3 and B[2, 1] == -6.0
