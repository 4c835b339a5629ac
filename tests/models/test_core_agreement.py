"""The compiled stepping core (models.core) against the previous NumPy core
(tests/models/reference_numpy_core.py, the loops as they were before the core).

Both evaluate the same equations with the same damper tables, so they differ only by
round-off: floating-point sums taken in another order (BLAS blocks, FMA contraction)
and the core's own arcsinh (fdlibm logarithm) instead of libm's. The tolerance is
1e-9 relative to each quantity's scale (issue 11); the differences seen are ~1e-13.
Every case is built so that the nonlinear parts are exercised, and the test checks
that they were (lift-off fraction > 0, bump-stop contact, a tyre past its linear
range): a comparison of two linear runs would prove nothing about the residuals.
"""

from __future__ import annotations

import copy
import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

from damperopt.errors import InputError, SimulationDiverged
from damperopt.models.core import Corners, Stepper, run, sparse_form, suggested_step
from damperopt.models.dampers import DamperBatch
from damperopt.models.full_car import OUTPUTS, full_car_from_vehicle, simulate_full_car
from damperopt.models.half_car import half_car_from_vehicle
from damperopt.models.integrate import discretise, integrate
from damperopt.models.metrics import VELOCITY_BIN_EDGES, RideAccumulator
from damperopt.models.quarter_car import quarter_car, reference_damping
from damperopt.models.ride import simulate
from damperopt.models.vehicle import load_vehicle

RTOL = 1e-9
EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "ure05e_vehicle.yaml"


def _load_reference():
    """tests/models/reference_numpy_core.py (the suite imports test files by path)."""
    name = "reference_numpy_core"
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, Path(__file__).with_name(f"{name}.py"))
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        spec.loader.exec_module(mod)
    return sys.modules[name]


ref = _load_reference()


def _rough_road(steps, step, rms_rate, seed=3):
    """Road heights (steps+1,) from white road velocity of the given RMS [m/s]."""
    rng = np.random.default_rng(seed)
    return np.concatenate([[0.0], np.cumsum(rng.normal(0.0, rms_rate, steps)) * step])


def _close(a, b, what):
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = max(float(np.max(np.abs(b))), 1e-300)
    err = float(np.max(np.abs(a - b))) / scale if a.size else 0.0
    assert err <= RTOL, f"{what}: {err:.2e} relative to its scale"


def _same_ride(new, old):
    for k, v in old.metrics.items():
        if k == "wheels":
            continue
        if k == "samples":
            assert new.metrics[k] == v
            continue
        _close(new.metrics[k], v, k)
    assert set(new.traces) == set(old.traces)
    for k in old.traces:
        _close(new.traces[k], old.traces[k], k)
    if old.time is not None:
        np.testing.assert_array_equal(new.time, old.time)


def test_quarter_car_dual_rate_lift_off_bump_stop():
    """12 dual-rate corners (c 1000..8000 N s/m, asymmetric) with a bump stop 8 mm from
    static, on a road rough enough to lift the wheel: metrics and traces agree."""
    n, h, steps = 12, 1e-3, 3000
    d = DamperBatch.from_dual_rate(c=np.linspace(1000, 8000, n), e_d=0.3, knee=0.05, c_high=1500.0)
    model = quarter_car(69.95, 8.5, 61000.0, 2.0, reference_damping(d, n), 124496.0, tyre_damping=50.0,
                        bump_stop_gap=0.008, bump_stop_rate=60000.0, damper=d)
    zr = _rough_road(steps, h, 1.0)[:, None]
    new = simulate(model, zr, h, settle=0.2, keep_traces=True, trace_every=3)
    old = ref.simulate(model, zr, h, settle=0.2, keep_traces=True, trace_every=3)
    assert np.all(old.metrics["lift_off_fraction"] > 0.01)
    assert np.all(old.metrics["travel_peak"] > 0.008)  # the bump stop was hit
    _same_ride(new, old)


def test_quarter_car_linear_damper_and_per_member_road():
    """No damper law (linear damping in the state matrix) and a road per member."""
    n, h, steps = 5, 5e-4, 2000
    model = quarter_car(69.95, 8.5, 61000.0, 2.0, np.linspace(500, 4000, n), 124496.0)
    zr = np.stack([_rough_road(steps, h, 0.3, seed=s) for s in range(n)], axis=1)[:, :, None]
    _same_ride(simulate(model, zr, h, settle=0.1), ref.simulate(model, zr, h, settle=0.1))


def _ure05e_batch(n, bump=None):
    doc = load_vehicle(EXAMPLE).model_dump(exclude_none=True)
    out = []
    for i, c in enumerate(np.linspace(1000.0, 8000.0, n)):
        d = copy.deepcopy(doc)
        d["front"]["damper"]["c"] = float(c)
        d["rear"]["damper"]["c"] = float(c) * 0.9
        d["rear"]["damper"]["e_d"] = -0.2 + 0.1 * i
        if bump:
            d["front"]["bump_stop"] = dict(bump)
            d["rear"]["bump_stop"] = dict(bump)
        out.append(load_vehicle(d))
    return out


def test_half_car_dual_rate_lift_off_bump_stop():
    """Half cars (heave and pitch) with dual-rate dampers and bump stops, rear wheel
    delayed by the wheelbase, on a road that lifts the wheels."""
    vs = _ure05e_batch(4, bump={"gap": 0.006, "rate": 50000.0})
    model = half_car_from_vehicle(vs, speed=15.0)
    h, steps = 1e-3, 2500
    z = _rough_road(steps + 200, h, 1.0)
    lag = int(round(1.6 / 15.0 / h))
    zr = np.stack([z[lag:lag + steps + 1], z[:steps + 1]], axis=1)
    new = simulate(model, zr, h, settle=0.1, keep_traces=True)
    old = ref.simulate(model, zr, h, settle=0.1, keep_traces=True)
    assert np.all(old.metrics["lift_off_fraction"] > 0.0)
    assert np.all(old.metrics["travel_peak"] > 0.006)
    _same_ride(new, old)


def test_full_car_step_steer_rough_road_all_outputs():
    """Full cars (Magic Formula tyres, dual-rate dampers, bump stops) in a step steer to
    beyond the tyres' linear range on a rough two-track road: every output, every step,
    and the final state agree."""
    vs = _ure05e_batch(6, bump={"gap": 0.008, "rate": 50000.0})
    car = full_car_from_vehicle(vs, 16.0)
    h, steps = 1e-3, 2500
    steer = np.zeros(steps)
    steer[300:400] = np.radians(5.0) / 0.1
    rng = np.random.default_rng(5)
    rv = rng.normal(0.0, 1.0, (steps, 4))
    got_new, got_old = [], []
    new = simulate_full_car(car, h, road_velocity=rv, steer_rate=steer, keep=OUTPUTS, keep_every=2,
                            on_outputs=lambda k0, Y: got_new.append((k0, {k: v.copy() for k, v in Y.items()})))
    old = ref.simulate_full_car(car, h, road_velocity=rv, steer_rate=steer, keep=OUTPUTS, keep_every=2,
                                on_outputs=lambda k0, Y: got_old.append((k0, Y)))
    np.testing.assert_array_equal(new.time, old.time)
    fz = np.stack([old.outputs[f"fz_{w}"] for w in ("FL", "FR", "RL", "RR")])
    assert np.mean(fz <= 0.0) > 0.005  # lift-off
    travel = np.stack([old.outputs[f"travel_{w}"] for w in ("FL", "FR", "RL", "RR")])
    assert travel.max() > 0.008  # bump stops
    assert np.max(np.abs(old.outputs["slip_angle_FL"])) > 0.06  # past the tyre's linear range
    for k in OUTPUTS:
        _close(new.outputs[k], old.outputs[k], k)
    _close(new.final_state, old.final_state, "final state")
    # the chunked outputs: the same samples in the same order
    cat = lambda got, k: np.concatenate([Y[k] for _, Y in got], axis=0)  # noqa: E731
    for k in ("fz_RL", "body_acc_FR", "damper_velocity_FL", "lateral_acceleration", "path_offset"):
        _close(cat(got_new, k), cat(got_old, k), f"on_outputs {k}")


def test_full_car_per_member_linear_part_and_path_input():
    """Members with their own linear part (per-member damper reference, different
    anti-roll bars) and a path-following input: the non-shared stepping path."""
    vs = _ure05e_batch(3)
    docs = [v.model_dump(exclude_none=True) for v in vs]
    for i, d in enumerate(docs):
        d["front"]["anti_roll_stiffness"] = 100.0 * i
    vs = [load_vehicle(d) for d in docs]
    car = full_car_from_vehicle(vs, 10.0, feedback=(0.3, 0.2), common_reference=False)
    h, steps = 1e-3, 1500
    path = np.full(steps, 10.0 / 20.0)
    keep = ("yaw_rate", "lateral_acceleration", "fz_FL", "fy_RR", "path_offset")
    new = simulate_full_car(car, h, path_rate=path, keep=keep)
    old = ref.simulate_full_car(car, h, path_rate=path, keep=keep)
    for k in keep:
        _close(new.outputs[k], old.outputs[k], k)


def test_ride_accumulator_matches_the_numpy_accumulator():
    """The compiled accumulator (RideAccumulator.add) against the NumPy one, with
    velocities exactly on the histogram edges and outside them, and lifted samples."""
    rng = np.random.default_rng(2)
    T, nw, B = 400, 2, 7
    fz = rng.normal(700.0, 300.0, (T, nw, B)).clip(0.0, None)
    acc = rng.normal(0.0, 5.0, (T, nw, B))
    travel = rng.normal(0.0, 0.01, (T, nw, B))
    vel = rng.normal(0.0, 0.2, (T, nw, B))
    vel[::7] = rng.choice(np.concatenate([VELOCITY_BIN_EDGES, [-1.0, 1.0]]), vel[::7].shape)
    static = rng.uniform(600, 800, (B, nw))
    a, b = RideAccumulator(B, ("f", "r"), static), ref.RideAccumulator(B, ("f", "r"), static)
    for s in (slice(0, 150), slice(150, 400)):
        a.add(fz[s], acc[s], travel[s], vel[s])
        b.add(fz[s], acc[s], travel[s], vel[s])
    ra, rb = a.result(), b.result()
    np.testing.assert_array_equal(ra["damper_velocity_histogram"], rb["damper_velocity_histogram"])
    np.testing.assert_array_equal(ra["lift_off_fraction"], rb["lift_off_fraction"])
    for k in ("fz_rms", "fz_mean", "body_acc_rms", "travel_rms", "travel_peak", "damper_velocity_rms", "drift"):
        _close(ra[k], rb[k], k)


def test_core_arcsinh_matches_numpy():
    """The vectorised arcsinh of the damper-table look-up against np.arcsinh."""
    from damperopt.models._compiled import _asinh_lanes
    from numba import njit

    @njit
    def call(x):
        out = np.empty_like(x)
        ib = np.empty(x.size, np.int64)
        _asinh_lanes(x, out, ib, ib.view(np.float64), x.size)
        return out

    x = np.concatenate([np.linspace(-600, 600, 20001), np.geomspace(1e-12, 1e12, 2001),
                        -np.geomspace(1e-12, 1e12, 2001), [0.0, -0.0, 1e150, -1e150]])
    got, want = call(x), np.arcsinh(x)
    assert np.all(np.abs(got - want) <= 4e-16 * np.maximum(np.abs(want), 1.0))


def test_core_atan_and_sin_match_numpy():
    """The vectorised atan and sin of the Magic Formula against numpy (libm) over the
    ranges the tyre law uses (B alpha of either sign up to saturation, C atan(.) < pi)."""
    from numba import njit

    from damperopt.models._compiled import _atan_lanes, _sin_lanes

    @njit
    def call(x):
        a, s = np.empty_like(x), np.empty_like(x)
        _atan_lanes(x, a, x.size)
        _sin_lanes(x, s, x.size)
        return a, s

    x = np.concatenate([np.linspace(-50.0, 50.0, 200001), np.geomspace(1e-12, 1e8, 2001),
                        -np.geomspace(1e-12, 1e8, 2001), [0.0, 0.66, 2.41421356237309504880, np.pi / 2]])
    a, _ = call(x)
    assert np.all(np.abs(a - np.arctan(x)) <= 4.5e-16 * np.maximum(np.abs(np.arctan(x)), 1e-300))
    y = np.linspace(-2.0 * np.pi, 2.0 * np.pi, 200001)
    _, s = call(y)
    assert np.max(np.abs(s - np.sin(y))) <= 3e-16


def _unstable(step=1.5e-3):
    """A free 1-DOF mass on an explicit residual spring of 1000 rad/s: at h = 1.5 ms it
    grows by (1 + h^2 w^2 / 4) per step (the case of test_ride_input_errors)."""
    A = np.array([[[0.0, 1.0], [0.0, 0.0]]])
    return discretise(A, np.zeros((1, 2, 1)), np.array([[[0.0], [1.0]]]), step)


def test_divergence_caught_at_the_same_time_with_one_suggested_step():
    """The same unstable system in the compiled core (the spring as a bump stop of a
    corner whose 'suspension extension' is the position) and in the NumPy loop: the same
    chunk is reported, and the suggestion is the rule's step, below the step used."""
    disc = _unstable()
    M = sparse_form(np.concatenate([disc.Phi, disc.Gu, disc.Gr, disc.Gr], axis=-1))
    one = np.ones((1, 1))
    # the spring -1e6 x as the sum of two one-sided residuals on the position x: a bump
    # stop (inv_mr = -1, gap 0: -1e6 x for x > 0) and a tyre (kt = -1e6, Fz0 = 0: -1e6 x
    # for x < 0)
    corners = Corners(np.array([0]), np.array([0]), np.array([1]), sparse_form(np.zeros((1, 1, 2))),
                      inv_mr=-one, c0=0 * one, offset=0 * one, gap=0 * one, kbs=1e6 * one,
                      fz0=0 * one, kt=-1e6 * one, ct=0 * one)
    st = Stepper(disc.step, M, 2, 1, corners)
    with pytest.raises(SimulationDiverged) as new:
        run(st, np.array([[1e-3, 0.0]]), np.zeros((20000, 1)), recommended=2e-4)
    with pytest.raises(InputError) as old:
        ref.integrate(disc, np.array([[1e-3, 0.0]]), np.zeros((20000, 1)),
                      lambda x, u: (-1e6 * x[:1], x[:1]), lambda *a: None, suggest_step=2e-4)
    t_old = float(str(old.value).split("before t = ")[1].split(" s")[0])
    assert new.value.time == pytest.approx(t_old, rel=1e-3)
    assert new.value.step == 1.5e-3 and new.value.suggested_step == 2e-4
    assert "use step <= 0.0002 s" in str(new.value)
    # the NumPy loop that remains for Python residuals reports through the same check
    with pytest.raises(SimulationDiverged) as kept:
        integrate(disc, np.array([[1e-3, 0.0]]), np.zeros((20000, 1)), lambda x, u: (-1e6 * x[:1], x[:1]),
                  lambda *a: None, suggest_step=2e-4)
    assert kept.value.time == new.value.time and kept.value.suggested_step == 2e-4


@pytest.mark.parametrize("step, rule, want", [(1e-3, 2e-4, 2e-4), (1e-3, 1.6e-3, 5e-4), (1e-3, None, 5e-4)])
def test_suggested_step_never_above_the_step_used(step, rule, want):
    assert suggested_step(step, rule) == want <= step


def test_full_car_spin_off_raises_simulation_diverged():
    """A car asked to follow a 5 m circle at 25 m/s leaves it: its path offset passes the
    divergence limit (how the skidpad scenario detects a car that slid), reported by
    type with a suggestion below the step."""
    vs = _ure05e_batch(2)
    car = full_car_from_vehicle(vs, 25.0, feedback=(2.0, 0.5))
    h, steps = 1e-3, 6000
    with pytest.raises(SimulationDiverged) as e:
        simulate_full_car(car, h, path_rate=np.full(steps, 25.0 / 5.0), keep=(), limit=20.0)
    assert 0 < e.value.time <= steps * h and e.value.suggested_step < h
    with pytest.raises(InputError, match="diverged"):
        ref.simulate_full_car(car, h, path_rate=np.full(steps, 25.0 / 5.0), keep=(), limit=20.0)
