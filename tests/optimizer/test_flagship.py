"""The flagship job, examples/ure05e.yaml (issue 18 item 4), run whole through the CLI.

What the issue asks of it and what holds today (docs/validation-ure05e.md):

* every window edge of c, e_d, knee and c_high names what bounds it (`bound_by`), and every
  parameter whose optimum or window edge sits on a search bound is flagged (`at_bound`) with
  a warning — checked here;
* the step-steer constraint shapes the answer: a J-turn ISO 7401 limit within 10 % of its
  bound at the recommendation or a window corner (`limits`) — checked here (the lateral-
  acceleration response time, 0.36 s against 0.4 s, at the most severe J-turn the car holds);
* the study's own severity, 90 deg at the steering wheel, spins this car: checked on the
  recommended dampers;
* "no window on a search bound" does NOT hold (the windows are envelopes of four objective
  scenarios' optima that disagree, several at the box's edges): not asserted, the result
  flags it and the doc explains it.

Slow: about 1-2 min on a loaded 2-core machine.
"""

import json
from pathlib import Path

import pytest

from damperopt.api.cli import main

ROOT = Path(__file__).resolve().parents[2]
JOB = ROOT / "examples" / "ure05e.yaml"
PARAMS = ("c", "e_d", "knee", "c_high")


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    out = tmp_path_factory.mktemp("flagship")
    assert main(["optimise", str(JOB), "--out", str(out), "--no-cache"]) == 0  # a real run, not the cache
    return json.loads((out / "result.json").read_text())


@pytest.mark.slow
def test_every_window_edge_names_what_bounds_it(result):
    scenarios = {s["name"] for s in result["scenarios"]}
    named = []
    for axle in ("front", "rear"):
        w = result["windows"][axle]
        for p in PARAMS:
            lo, hi = w[p]
            assert lo <= hi
            ends = w["bound_by"][p]
            assert len(ends) == 2 and all(isinstance(e, str) and e for e in ends), (axle, p, ends)
            named += ends
    # each end is a scenario's optimum, a limit ("scenario: metric ..."), or the search bound
    for e in named:
        assert e in scenarios or e == "search_bound" or e.split(":")[0] in scenarios | {"jturn", "braking"}, e
    # and the braking constraint decides at least one edge
    assert any(e.startswith("braking: pitch_peak") for e in named)


@pytest.mark.slow
def test_a_window_on_a_search_bound_is_flagged_and_warned(result):
    flagged = {(a["axle"], a["parameter"], a["side"]) for a in result["at_bound"]}
    for axle in ("front", "rear"):
        w = result["windows"][axle]
        for p in PARAMS:
            for side, end in zip(("low", "high"), w["bound_by"][p]):
                if end == "search_bound":
                    assert (axle, p, side) in flagged, (axle, p, side)
    for a in result["at_bound"]:
        assert any(f"{a['axle']}.{a['parameter']} sits on its search {a['side']} bound" in s
                   for s in result["warnings"])


@pytest.mark.slow
def test_the_j_turn_shapes_the_answer(result):
    jturn = [lim for lim in result["limits"] if lim["scenario"] == "jturn" and lim["metric"].startswith(
        ("yaw_rate.", "lateral_acceleration."))]
    assert jturn, "the J-turn's ISO 7401 limits are reported"
    margins = []
    for lim in jturn:
        points = [lim["recommendation"]] + list(lim["corners"])
        margins += [pt["margin"] for pt in points if pt["margin"] is not None]
    assert margins and min(margins) <= 0.10
    assert min(margins) >= 0.0  # feasible: the recommendation and the corners meet the limits


@pytest.mark.slow
def test_the_studys_90_degree_j_turn_spins_on_the_recommended_dampers(result):
    from damperopt.models.handling import parse_handling_scenario, step_steer
    from damperopt.models.vehicle import load_vehicle

    v = load_vehicle(ROOT / "examples" / "ure05e_vehicle.yaml").model_dump(exclude_none=True)
    for axle in ("front", "rear"):
        v[axle]["damper"].update(result["optimum"][axle])
    spec = parse_handling_scenario({"kind": "step_steer", "speed": 16.1, "steering_wheel_angle": 90,
                                    "delay": 0.5, "ramp_time": 0.1, "duration": 2.5, "step": 0.001})
    m = step_steer([load_vehicle(v)], spec)[0]["iso7401"]
    assert m["spun"] is True and m["yaw_rate"]["steady_state"] is None
