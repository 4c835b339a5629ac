"""Full car: static equilibrium, steady skidpad against closed forms, bicycle-model yaw gain, mirror symmetry.

Provenance: the vehicle is the URE05e example (examples/ure05e_vehicle.yaml; van Rijk 2010,
table 3.1 corner data, handling keys assumed). The references are closed forms
derived by hand in this file (not the package's own helper):

* static tyre loads: sprung share + unsprung weight + aero share;
* roll gradient and axle load transfer with geometric (roll-centre), elastic
  (springs + bars, tyre compliance in series) and unsprung parts (Milliken, RCVD ch. 18,
  extended by the tyre roll compliance of each axle);
* linear bicycle model r/delta = u / (L + K u^2), K = m_f/C_f - m_r/C_r.

Tolerances: 2 % as the issue asks; the simulation's own departures are the
first-order residual step (h = 1 ms) and small-angle and load-sensitivity terms
of second order in the lateral acceleration, all well below that.
"""

import copy
from pathlib import Path

import numpy as np
import pytest

from damperopt.models.full_car import WHEELS, full_car_from_vehicle, simulate_full_car
from damperopt.models.handling import parse_handling_scenario, skidpad, step_steer
from damperopt.models.vehicle import load_vehicle

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "ure05e_vehicle.yaml"
G = 9.80665


@pytest.fixture(scope="module")
def doc():
    return load_vehicle(EXAMPLE).model_dump(exclude_none=True)


def _vehicle(doc, **changes):
    d = copy.deepcopy(doc)
    for path, value in changes.items():
        node = d
        parts = path.split("__")
        for p in parts[:-1]:
            node = node[p]
        node[parts[-1]] = value
    return load_vehicle(d)


def test_static_equilibrium_with_aero_and_no_drift(doc):
    v = _vehicle(doc, aero={"cl_a": 3.0, "balance_front": 0.45})
    u = 20.0
    car = full_car_from_vehicle(v, u)
    F = 0.5 * 1.225 * u**2 * 3.0
    ms, wdf = 278.2, 0.503
    expect = np.array([ms * G * wdf / 2 + 8.5 * G + F * 0.45 / 2] * 2 + [ms * G * (1 - wdf) / 2 + 8.75 * G
                                                                         + F * 0.55 / 2] * 2)
    np.testing.assert_allclose(car.p["fz0"][0], expect, rtol=1e-12)
    assert car.p["fz0"].sum() == pytest.approx((ms + 2 * 8.5 + 2 * 8.75) * G + F, rel=1e-12)
    # at rest on a flat road with no steer nothing moves
    run = simulate_full_car(car, 0.001, steps=2000, keep=[f"fz_{w}" for w in WHEELS] + ["roll_angle", "yaw_rate"])
    for i, w in enumerate(WHEELS):
        np.testing.assert_allclose(run.outputs[f"fz_{w}"][:, 0], expect[i], rtol=1e-12)
    assert np.max(np.abs(run.final_state)) < 1e-12
    # disturbed (body 10 mm up, 0.01 rad roll), it returns to the same static loads
    x0 = np.zeros((1, run.final_state.shape[1]))
    x0[0, :4] = 0.01 + 0.01 * car.p["y"][0]
    x0[0, 17] = 0.01
    run2 = simulate_full_car(car, 0.001, steps=4000, x0=x0, keep=[f"fz_{w}" for w in WHEELS])
    for i, w in enumerate(WHEELS):
        assert run2.outputs[f"fz_{w}"][-1, 0] == pytest.approx(expect[i], rel=1e-4)


def _analytic(v, ay):
    """Roll angle and per-axle load transfer (Fz_outer - Fz_inner)/2, by hand."""
    ms, wdf, L, h = v.sprung_mass, v.weight_distribution_front, v.wheelbase, v.cg_height
    hra = wdf * v.front.roll_centre_height + (1 - wdf) * v.rear.roll_centre_height
    hp = h - hra
    K_s, K_t, Gm, tr = [], [], [], []
    for ax, share in ((v.front, wdf), (v.rear, 1 - wdf)):
        t = ax.track
        K_s.append((ax.spring_rate / ax.motion_ratio**2) * t**2 / 2 + ax.anti_roll_stiffness)
        K_t.append(ax.tyre.vertical_rate * t**2 / 2)
        Gm.append(ms * share * ay * ax.roll_centre_height + 2 * ax.unsprung_mass * ay * ax.tyre.radius)
        tr.append(t)
    K_s, K_t, Gm, tr = map(np.array, (K_s, K_t, Gm, tr))
    phi = (ms * ay * hp + np.sum(K_s * Gm / (K_s + K_t))) / (np.sum(K_s * K_t / (K_s + K_t)) - ms * G * hp)
    psi = (K_s * phi + Gm) / (K_s + K_t)
    return phi, (K_s * (phi - psi) + Gm) / tr


@pytest.fixture(scope="module")
def flat_skidpad(doc):
    v = _vehicle(doc, front__anti_roll_stiffness=8000.0, rear__anti_roll_stiffness=4000.0,
                 front__roll_centre_height=0.04, rear__roll_centre_height=0.06)
    spec = parse_handling_scenario({"kind": "skidpad", "radius": 8.3, "lateral_acceleration": 6.0,
                                    "direction": "both", "duration": 3.0})
    return v, skidpad(v, spec)


def test_flat_skidpad_roll_gradient_and_load_transfer(flat_skidpad):
    v, res = flat_skidpad
    m = res["counterclockwise"][0]  # left turn: right wheels outer, roll positive
    hd = m["handling"]
    ay = hd["lateral_acceleration_mean"]
    assert ay == pytest.approx(6.0, rel=0.01)
    phi, dfz = _analytic(v, ay)
    assert hd["roll_angle_mean"] == pytest.approx(phi, rel=0.02)
    assert phi > 0
    fz = hd["fz_mean"]
    assert (fz["FR"] - fz["FL"]) / 2 == pytest.approx(dfz[0], rel=0.02)
    assert (fz["RR"] - fz["RL"]) / 2 == pytest.approx(dfz[1], rel=0.02)
    # roll gradient [deg/g] quoted for the record: about 3.7 deg/g for this soft, assumed setup
    assert np.degrees(phi) / (ay / G) == pytest.approx(np.degrees(hd["roll_angle_mean"]) / (ay / G), rel=0.02)


def test_clockwise_and_counterclockwise_mirror(flat_skidpad):
    _, res = flat_skidpad
    cw, ccw = res["clockwise"][0], res["counterclockwise"][0]
    h1, h2 = cw["handling"], ccw["handling"]
    for k in ("roll_angle_mean", "lateral_acceleration_mean", "yaw_rate_mean", "steering_wheel_angle_mean"):
        assert h1[k] == pytest.approx(-h2[k], rel=1e-9, abs=1e-12)
    mirror = {"FL": "FR", "FR": "FL", "RL": "RR", "RR": "RL"}
    for w, wm in mirror.items():
        assert h1["fz_mean"][w] == pytest.approx(h2["fz_mean"][wm], rel=1e-9)
    # clockwise turns right: the left wheels are outer and carry more load
    assert h1["fz_mean"]["FL"] > h1["fz_mean"]["FR"] and h1["fz_mean"]["RL"] > h1["fz_mean"]["RR"]
    assert h1["yaw_rate_mean"] < 0 and h1["roll_angle_mean"] < 0


def test_small_steer_yaw_gain_matches_bicycle_model(doc):
    lin = {"model": "linear", "nominal_load": 700.0, "cornering_stiffness": 25.0,
           "cornering_stiffness_load_sensitivity": -0.3, "relaxation_length": 0.25}
    v = _vehicle(doc, front__tyre__lateral=lin, rear__tyre__lateral=dict(lin, cornering_stiffness=30.0))
    u = 16.1
    spec = parse_handling_scenario({"kind": "step_steer", "speed": u, "steering_wheel_angle": 2.0,
                                    "duration": 4.0})
    m = step_steer(v, spec)[0]
    r_ss = m["iso7401"]["yaw_rate"]["steady_state"]
    delta = np.radians(2.0) / v.steering_ratio
    ms, wdf, L = v.sprung_mass, v.weight_distribution_front, v.wheelbase
    mf = ms * wdf + 2 * v.front.unsprung_mass
    mr = ms * (1 - wdf) + 2 * v.rear.unsprung_mass

    def C(ax, share):
        fz = ms * share * G / 2 + ax.unsprung_mass * G
        lt = ax.tyre.lateral
        return 2 * lt.cornering_stiffness * fz * (1 + lt.cornering_stiffness_load_sensitivity
                                                  * (fz - lt.nominal_load) / lt.nominal_load)

    K = mf / C(v.front, wdf) - mr / C(v.rear, 1 - wdf)
    gain = u / (L + K * u**2)
    assert r_ss / delta == pytest.approx(gain, rel=0.02)


def test_rough_skidpad_outer_wheels_carry_more_and_fluctuate_differently(doc):
    # The study's 11 m/s (1.49 g on R = 8.3 m) is beyond the assumed example tyres (mu 1.6 with load
    # sensitivity): the car slides there (see test_full_car_transients_errors). 10 m/s is 1.23 g.
    # The example vehicle as it was when this test was written: no anti-roll bars (the example
    # now has the study's bars, rear the stiffer, and slides at 10 m/s with the assumed tyres).
    v = _vehicle(doc, front__anti_roll_stiffness=0.0, rear__anti_roll_stiffness=0.0)
    spec = parse_handling_scenario({
        "kind": "skidpad", "radius": 8.3, "speed": 10.0, "direction": "clockwise", "duration": 5.0,
        "road": {"kind": "psd", "c": 2.0e-6, "w": 2.0, "length": 200, "dx": 0.05, "seed": 3,
                 "band": [0.05, 10.0], "tracks": "correlated"}})
    m = skidpad(v, spec)["clockwise"][0]
    assert not m["slid"], m["slid_reason"]
    # clockwise: left wheels outer
    for outer, inner in (("FL", "FR"), ("RL", "RR")):
        assert m["handling"]["fz_mean"][outer] > m["handling"]["fz_mean"][inner] + 300
        a, b = m[outer]["fz_rms"], m[inner]["fz_rms"]
        assert a > 0 and b > 0
        assert abs(a - b) / max(a, b) > 0.02
