"""Full car: roll steer and bump steer (Axle keys ``roll_steer``, ``bump_steer``).

Provenance: the URE05e example vehicle (examples/ure05e_vehicle.yaml) with linear tyres
without load sensitivity, so that the tyres' slip angles depend on the axle's lateral force
alone and the steady state is the linear bicycle model's. Reference: the closed-form
understeer gradient with roll steer (Gillespie, *Fundamentals of Vehicle Dynamics*, 1992,
ch. 6, "roll steer"), derived here in the model's signs: with the axle steer angles
``delta_rs = -eps phi`` (positive eps = towards the outside of the turn for outward roll),
``alpha_f - alpha_r = delta - eps_f phi + eps_r phi - L r / u`` gives

    delta = L / R + (m_f / C_f - m_r / C_r) a_y + (eps_f - eps_r) phi,
    K = m_f / C_f - m_r / C_r + (eps_f - eps_r) dphi/da_y.

The roll gradient is taken from the same run (it does not depend on the steer). With
linear tyres whose stiffness is proportional to load (no load sensitivity), both wheels of
an axle at the same slip angle and the unsprung masses counted in m_f, m_r, this steady
state is exact for the linear model: tolerance 1e-3 on the yaw-rate gain and the steer
balance (measured < 1e-5; the issue asks 2 %), 1 % on the change of K between runs.
"""

import copy
from pathlib import Path

import numpy as np
import pytest

from damperopt.errors import InputError
from damperopt.models.full_car import WHEELS, OUTPUTS, full_car_from_vehicle, simulate_full_car
from damperopt.models.vehicle import load_vehicle

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "ure05e_vehicle.yaml"
G = 9.80665
U = 16.0
STEP = 0.001


@pytest.fixture(scope="module")
def doc():
    d = load_vehicle(EXAMPLE).model_dump(exclude_none=True)
    lin = {"model": "linear", "nominal_load": 700.0, "cornering_stiffness": 25.0,
           "cornering_stiffness_load_sensitivity": 0.0, "relaxation_length": 0.25}
    d["front"]["tyre"]["lateral"] = lin
    d["rear"]["tyre"]["lateral"] = dict(lin, cornering_stiffness=30.0)
    return d


def _vehicle(doc, front=None, rear=None):
    d = copy.deepcopy(doc)
    d["front"].update(front or {})
    d["rear"].update(rear or {})
    return load_vehicle(d)


def _steady(v, delta, keep=("lateral_acceleration", "yaw_rate", "roll_angle"), duration=5.0):
    """Ramp the road-wheel angle to ``delta`` [rad] in 0.2 s and hold; last-second means."""
    car = full_car_from_vehicle(v, U)
    n = int(round(duration / STEP))
    rate = np.zeros(n)
    nr = int(round(0.2 / STEP))
    rate[:nr] = delta / (nr * STEP)
    run = simulate_full_car(car, STEP, steer_rate=rate, keep=list(keep))
    tail = slice(-int(1.0 / STEP), None)
    return car, run, {k: float(run.outputs[k][tail, 0].mean()) for k in keep}


def _bicycle_K(v):
    ms, wdf = v.sprung_mass, v.weight_distribution_front
    mf = ms * wdf + 2 * v.front.unsprung_mass
    mr = ms * (1 - wdf) + 2 * v.rear.unsprung_mass

    def C(ax, share):
        fz = ms * share * G / 2 + ax.unsprung_mass * G
        return 2 * ax.tyre.lateral.cornering_stiffness * fz

    return mf / C(v.front, wdf) - mr / C(v.rear, 1 - wdf)


# about 0.3 g at 16 m/s for this car
DELTA = 0.02


@pytest.mark.parametrize("eps_f, eps_r", [(0.0, 0.0), (0.15, 0.0), (0.0, 0.1), (0.1, -0.1)])
def test_understeer_gradient_with_roll_steer_matches_closed_form(doc, eps_f, eps_r):
    v = _vehicle(doc, {"roll_steer": eps_f}, {"roll_steer": eps_r})
    _, _, m = _steady(v, DELTA)
    ay, r, phi = m["lateral_acceleration"], m["yaw_rate"], m["roll_angle"]
    assert 0.2 * G < ay < 0.45 * G and phi > 0
    K = _bicycle_K(v) + (eps_f - eps_r) * phi / ay
    gain = U / (v.wheelbase + K * U**2)
    assert r / DELTA == pytest.approx(gain, rel=1e-3)
    # the steer balance of the closed form itself: delta = L r / u + K a_y
    assert v.wheelbase * r / U + K * ay == pytest.approx(DELTA, rel=1e-3)


def test_roll_steer_changes_K_by_eps_difference_times_roll_gradient(doc):
    def K_of(eps_f, eps_r):
        v = _vehicle(doc, {"roll_steer": eps_f}, {"roll_steer": eps_r})
        _, _, m = _steady(v, DELTA)
        return (DELTA - v.wheelbase * m["yaw_rate"] / U) / m["lateral_acceleration"], \
            m["roll_angle"] / m["lateral_acceleration"]

    K0, grad0 = K_of(0.0, 0.0)
    K1, grad1 = K_of(0.2, 0.05)
    assert grad1 == pytest.approx(grad0, rel=1e-3)  # roll gradient does not depend on the steer
    assert K1 - K0 == pytest.approx((0.2 - 0.05) * grad0, rel=0.01)
    assert K1 > K0  # front roll steer to the outside understeers
    K2, _ = K_of(0.0, 0.15)
    assert K2 < K0  # rear roll steer to the outside oversteers
    assert K2 - K0 == pytest.approx(-0.15 * grad0, rel=0.01)


def test_zero_coefficients_are_bit_identical_to_no_keys(doc):
    plain = _vehicle(doc)
    d = copy.deepcopy(doc)
    d["front"].pop("roll_steer", None), d["front"].pop("bump_steer", None)
    d["rear"].pop("roll_steer", None), d["rear"].pop("bump_steer", None)
    without = load_vehicle(d)
    zero = _vehicle(doc, {"roll_steer": 0.0, "bump_steer": 0.0}, {"roll_steer": 0.0, "bump_steer": 0.0})
    a, b = full_car_from_vehicle(without, U), full_car_from_vehicle(zero, U)
    for M in ("A", "B", "E", "C"):
        assert np.array_equal(getattr(a, M), getattr(b, M))
    keep = ("lateral_acceleration", "yaw_rate", "roll_angle", "fz_FL", "slip_angle_RR")
    ra = _steady(without, DELTA, keep, duration=1.0)[1]
    rb = _steady(zero, DELTA, keep, duration=1.0)[1]
    for k in keep:
        assert np.array_equal(ra.outputs[k], rb.outputs[k])
    assert plain.front.roll_steer == 0.0 and plain.rear.bump_steer == 0.0


def test_left_turn_mirrors_right_turn_with_roll_and_bump_steer(doc):
    v = _vehicle(doc, {"roll_steer": 0.1, "bump_steer": 0.5}, {"roll_steer": -0.05, "bump_steer": -0.3})
    keep = ["lateral_acceleration", "yaw_rate", "roll_angle"] + [f"{k}_{w}" for k in ("fz", "slip_angle", "fy")
                                                               for w in WHEELS]
    _, left, _ = _steady(v, DELTA, keep, duration=2.0)
    _, right, _ = _steady(v, -DELTA, keep, duration=2.0)
    for k in ("lateral_acceleration", "yaw_rate", "roll_angle"):
        scale = np.max(np.abs(left.outputs[k]))
        np.testing.assert_allclose(right.outputs[k], -left.outputs[k], rtol=0, atol=1e-9 * scale)
    mirror = {"FL": "FR", "FR": "FL", "RL": "RR", "RR": "RL"}
    for w, wm in mirror.items():
        np.testing.assert_allclose(right.outputs[f"fz_{w}"], left.outputs[f"fz_{wm}"], rtol=1e-9)
        for k in ("slip_angle", "fy"):
            scale = np.max(np.abs(left.outputs[f"{k}_{wm}"]))
            np.testing.assert_allclose(right.outputs[f"{k}_{w}"], -left.outputs[f"{k}_{wm}"], rtol=0,
                                       atol=1e-9 * scale)


def test_bump_steer_in_heave_gives_symmetric_toe_and_no_yaw(doc):
    beta_f, beta_r = 1.0, -0.5
    v = _vehicle(doc, {"bump_steer": beta_f}, {"bump_steer": beta_r})
    car = full_car_from_vehicle(v, U)
    # all four wheels over a 20 mm step-up ramp (0.1 s): pure heave, straight line
    n = int(round(2.0 / STEP))
    rv = np.zeros((n, 4))
    rv[:100] = 0.02 / 0.1
    keep = ["yaw_rate", "lateral_velocity", "roll_angle"] + [f"{k}_{w}" for k in ("slip_angle", "travel")
                                                             for w in WHEELS]
    run = simulate_full_car(car, STEP, road_velocity=rv, keep=keep)
    o = {k: run.outputs[k][:, 0] for k in keep}
    assert np.max(np.abs(o["yaw_rate"])) < 1e-12
    assert np.max(np.abs(o["lateral_velocity"])) < 1e-12
    assert np.max(np.abs(o["roll_angle"])) < 1e-12
    # toe: left and right opposite (toe-out in bump, left wheel to the left), nonzero
    for axle, (L, R), beta in (("front", ("FL", "FR"), beta_f), ("rear", ("RL", "RR"), beta_r)):
        aL, aR = o[f"slip_angle_{L}"], o[f"slip_angle_{R}"]
        assert np.max(np.abs(aL)) > 1e-4
        np.testing.assert_allclose(aL, -aR, rtol=0, atol=1e-12)
    # the toe is beta * wheel travel (toe-out in bump), through the tyre's relaxation
    # (sigma/u alpha' + alpha = alpha_kin): checked against solve_ivp of that first-order lag
    # driven by the model's own travel trace (tolerance 1e-3 of the peak toe: linear
    # interpolation of the 1 ms travel samples; measured 8e-5)
    from scipy.integrate import solve_ivp

    tau = 0.25 / U
    for w, beta, mr in (("FL", beta_f, v.front.motion_ratio), ("RL", beta_r, v.rear.motion_ratio)):
        kin = beta * o[f"travel_{w}"] * mr  # travel output is damper travel, compression positive
        sol = solve_ivp(lambda tt, a: (np.interp(tt, run.time, kin) - a) / tau, (0.0, run.time[-1]), [0.0],
                        t_eval=run.time, max_step=5e-4, rtol=1e-8, atol=1e-12)
        peak = np.max(np.abs(kin))
        assert peak > 4e-3
        np.testing.assert_allclose(o[f"slip_angle_{w}"], sol.y[0], rtol=0, atol=1e-3 * peak)
    assert np.max(o["slip_angle_FL"]) > 4e-3  # the front wheels compress first and toe out


def test_bump_steer_in_roll_is_an_axle_steer_towards_the_outside(doc):
    # toe-out in bump on both wheels: in a left turn the right (outer) wheel compresses and
    # toes out to the right, the left extends and toes in, to the right too. The linear
    # tyre's cornering stiffness is proportional to its load (cornering_stiffness is per unit
    # load), so the axle steers by the load-weighted mean of the two toe angles,
    # (Fz_L beta w_L - Fz_R beta w_R) / (Fz_L + Fz_R) < 0, and K grows by minus that over a_y,
    # with the wheel travels w and loads measured in the same run.
    keep = ("lateral_acceleration", "yaw_rate", "travel_FL", "travel_FR", "fz_FL", "fz_FR")
    beta = 0.4
    K = {}
    for name, front in (("none", {}), ("bump", {"bump_steer": beta})):
        v = _vehicle(doc, front)
        _, _, m = _steady(v, DELTA, keep)
        K[name] = (DELTA - v.wheelbase * m["yaw_rate"] / U) / m["lateral_acceleration"]
        mr = v.front.motion_ratio
        w_L, w_R = m["travel_FL"] * mr, m["travel_FR"] * mr  # wheel travel, compression positive
        f_L, f_R = m["fz_FL"], m["fz_FR"]
        assert w_R > 0 > w_L and f_R > f_L
        steer = (f_L * beta * w_L - f_R * beta * w_R) / (f_L + f_R)
        dK = -steer / m["lateral_acceleration"]
    assert steer < 0  # towards the outside of the (left) turn
    assert K["bump"] > K["none"]
    assert K["bump"] - K["none"] == pytest.approx(dK, rel=0.005)


@pytest.mark.parametrize("key, value", [("roll_steer", 0.6), ("roll_steer", -0.51), ("bump_steer", 2.5),
                                        ("bump_steer", float("nan"))])
def test_out_of_range_coefficients_are_refused_naming_the_field(doc, key, value):
    d = copy.deepcopy(doc)
    d["front"][key] = value
    with pytest.raises(InputError) as e:
        load_vehicle(d)
    assert f"front.{key}" in str(e.value)


def test_outputs_unchanged():
    assert "road_wheel_angle" in OUTPUTS
