"""Event scenarios (models.events) against independent references.

- braking/acceleration pitch equilibrium during the hold against the closed form
  ``theta = dW/L ((1-A_f)/k_wf + 1/k_tf + (1-A_r)/k_wr + 1/k_tr)``, ``dW = -m a_x h / L``,
  derived by hand in the module docstring (half and full car, with and without anti
  fractions). Tolerance 1e-8 relative (measured 4e-11): a 4 s hold with the pitch mode damped at
  ~0.3 leaves < 1e-9 of the transient; the discretisation of the linear part is exact.
- a quarter car with a linear damper over a half-sine kerb against scipy solve_ivp of the
  linear ODE (rtol 1e-10). The core holds the road velocity over each 0.5 ms step (the road
  is piecewise linear between its samples) and reads the damper law from its table, so
  peaks and the body trace agree to O(h^2): measured <= 2.3e-5 relative, 2e-4 allowed.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from damperopt.models.events import pitch_equilibrium, simulate_event
from damperopt.models.scenario_registry import parse_for, run
from damperopt.models.vehicle import load_vehicle
from damperopt.roads.events import kerb_height

VEHICLE = "examples/ure05e_vehicle.yaml"


def _vehicle(*sets):
    return load_vehicle(VEHICLE, list(sets))


def _hold_pitch(v, model, kind, a_x):
    spec = parse_for({"kind": kind, "speed": 15.0, "a_x": a_x, "start": 0.1, "ramp": 0.2, "hold": 4.0,
                      "release": 0.2, "duration": 5.0}, model)
    r = simulate_event(v, spec, model, traces=True)
    t, th = r.traces["t"], r.traces["theta"][:, 0]
    return th[np.searchsorted(t, 0.1 + 0.2 + 3.95)]


@pytest.mark.parametrize("model", ["half", "full"])
@pytest.mark.parametrize("kind, sets", [
    ("braking", ()),
    ("braking", ("front.anti_dive=0.4", "rear.anti_dive=0.25")),
    ("acceleration", ()),
    ("acceleration", ("rear.anti_squat=0.6", "front.anti_squat=0.1")),
])
def test_pitch_equilibrium_matches_the_closed_form(model, kind, sets):
    v = _vehicle(*sets)
    a = 9.0
    a_x = -a if kind == "braking" else a
    expected = pitch_equilibrium(v, a_x, model)
    got = _hold_pitch(v, model, kind, a)
    assert got == pytest.approx(expected, rel=1e-8)
    # the closed form itself, written out independently for the A = 0 case: m a_x h / L over
    # the pitch stiffness L^2 / (1/k_f + 1/k_r) of the ride rates (springs in series with tyres)
    if not sets:
        n = 2.0 if model == "full" else 1.0
        m = v.sprung_mass if model == "full" else v.front.corner_sprung_mass + v.rear.corner_sprung_mass
        kf = 1 / (1 / (n * v.front.spring_rate / v.front.motion_ratio ** 2) + 1 / (n * v.front.tyre.vertical_rate))
        kr = 1 / (1 / (n * v.rear.spring_rate / v.rear.motion_ratio ** 2) + 1 / (n * v.rear.tyre.vertical_rate))
        k_pitch = v.wheelbase ** 2 / (1 / kf + 1 / kr)
        assert got == pytest.approx(-m * a_x * v.cg_height / v.wheelbase * v.wheelbase / k_pitch, rel=1e-6)


def test_anti_dive_reduces_the_pitch_and_full_anti_leaves_only_the_tyres():
    v0, v1 = _vehicle(), _vehicle("front.anti_dive=1", "rear.anti_dive=1")
    th0, th1 = _hold_pitch(v0, "half", "braking", 9.0), _hold_pitch(v1, "half", "braking", 9.0)
    assert 0 < th1 < 0.2 * th0
    # 100 % anti: the springs see no load transfer, only the tyres deflect
    m = v0.front.corner_sprung_mass + v0.rear.corner_sprung_mass
    dW = m * 9.0 * v0.cg_height / v0.wheelbase
    assert th1 == pytest.approx(dW / v0.wheelbase * (1 / v0.front.tyre.vertical_rate + 1 / v0.rear.tyre.vertical_rate),
                                rel=1e-6)


def test_quarter_car_over_a_half_sine_kerb_matches_solve_ivp():
    v = _vehicle("front.damper.e_d=0", "front.damper.knee=0", "front.damper.c_high=2500")  # linear, 2500 N s/m
    f = v.front
    ms, mu, mr = f.corner_sprung_mass, f.unsprung_mass, f.motion_ratio
    kw, cw, kt = f.spring_rate / mr ** 2, 2500.0 / mr ** 2, f.tyre.vertical_rate
    speed, H, L, before, h = 10.0, 0.008, 1.0, 0.1, 0.0005
    spec = parse_for({"kind": "kerb", "speed": speed, "kerb": {"shape": "half_sine", "height": H, "length": L},
                      "before": before, "duration": 1.5, "step": h}, "quarter")
    r = simulate_event(v, spec, "quarter", traces=True)

    def zr(t):
        return kerb_height("half_sine", H, L, speed * (t - before))

    def zr_dot(t):
        xi = speed * (t - before)
        return np.where((xi >= 0) & (xi <= L), H * np.pi * speed / L * np.cos(np.pi * xi / L), 0.0)

    def rhs(t, y):
        zs, zu, vs, vu = y
        fs = kw * (zs - zu) + cw * (vs - vu)
        return [vs, vu, -fs / ms, (fs - kt * (zu - zr(t))) / mu]

    t = r.traces["t"]
    sol = solve_ivp(rhs, (0, t[-1]), [0, 0, 0, 0], t_eval=t, rtol=1e-10, atol=1e-13, method="DOP853",
                    max_step=h, first_step=h / 4)
    zs, zu, vs, vu = sol.y
    acc = -(kw * (zs - zu) + cw * (vs - vu)) / ms
    fz = (ms + mu) * 9.80665 - kt * (zu - zr(t))
    assert fz.min() > 0  # no lift-off: the linear ODE is the whole model
    m = r.metrics
    assert m["body_acc_peak"][0, 0] == pytest.approx(np.abs(acc).max(), rel=2e-4)
    assert m["fz_peak"][0, 0] == pytest.approx(fz.max(), rel=2e-4)
    assert m["fz_min"][0, 0] == pytest.approx(fz.min(), rel=2e-4)
    assert m["damper_velocity_peak"][0, 0] == pytest.approx(np.abs(vs - vu).max() / mr, rel=2e-4)
    np.testing.assert_allclose(r.traces["z"][:, 0], zs, atol=2e-4 * np.abs(zs).max())
    assert m["lift_off_time"][0, 0] == 0.0


def _kerb_metrics(v, model="quarter", shape="half_sine", height=0.02, length=0.3, speed=12.0):
    spec = parse_for({"kind": "kerb", "speed": speed, "kerb": {"shape": shape, "height": height, "length": length},
                      "duration": 2.5}, model)
    return simulate_event(v, spec, model)


@pytest.mark.parametrize("model", ["quarter", "half"])
def test_more_low_speed_damping_settles_the_body_sooner(model):
    ts = [_kerb_metrics(_vehicle(f"front.damper.c={c}", f"rear.damper.c={c}"), model).body["settling_time"][0]
          for c in (1000, 2000, 3500)]
    assert np.all(np.isfinite(ts)) and ts[0] > ts[1] > ts[2], ts


def test_more_high_speed_damping_raises_the_kerbs_peak_body_acceleration():
    acc = [_kerb_metrics(_vehicle(f"front.damper.c_high={c}", "front.damper.knee=0.03"), "quarter",
                         shape="step", height=0.015, length=0.4).metrics["body_acc_peak"][0, 0]
           for c in (500, 1500, 3000)]
    assert acc[0] < acc[1] < acc[2], acc


def test_a_one_sided_kerb_rolls_the_full_car_a_centred_one_does_not():
    v = _vehicle()
    one = parse_for({"kind": "kerb", "speed": 12.0, "kerb": {"height": 0.02, "length": 0.3, "tracks": "left"}}, "full")
    both = parse_for({"kind": "kerb", "speed": 12.0, "kerb": {"height": 0.02, "length": 0.3, "tracks": "both"}}, "full")
    r1, r2 = simulate_event(v, one, "full"), simulate_event(v, both, "full")
    assert r1.body["roll_rate_peak"][0] > 0.05  # [rad/s]
    assert r2.body["roll_rate_peak"][0] < 1e-9
    # the centred kerb pitches the car, both tracks load alike
    assert r2.body["pitch_peak"][0] > 1e-3
    np.testing.assert_allclose(r2.metrics["fz_peak"][0, 0], r2.metrics["fz_peak"][0, 1], rtol=1e-9)
    assert r1.metrics["fz_peak"][0, 0] > 1.5 * r1.metrics["fz_peak"][0, 1]  # FL on the kerb, FR not


def test_registry_runs_events_for_jobs_with_event_metrics():
    v = _vehicle()
    spec = parse_for({"kind": "braking", "speed": 15.0, "a_x": 8.0}, "half")
    out = run([v, _vehicle("front.damper.c=4000", "rear.damper.c=4000")], spec, "half", ("front", "rear"))
    for k in ("settling_time", "pitch_peak", "fz_min", "fz_dlc", "body_acc_peak", "lift_off_time"):
        assert out[k].shape == (2, 2) and np.all(np.isfinite(out[k]))
    out = run(v, parse_for({"kind": "kerb", "speed": 12.0, "kerb": {"height": 0.02, "length": 0.3}}, "full"),
              "full", ("front",))
    assert out.wheels == ("FL", "FR") and out["travel_peak"].shape == (1, 2)
