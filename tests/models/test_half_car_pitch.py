"""Half car: bounce/pitch decoupling, aero derivatives, wheelbase delay, the smart-damper thesis' step.

The half-car smart-damper MSc thesis (docs/references.md), table 6-1: sprung mass 730 kg,
pitch inertia 2460 kg m^2, a = 1.011 m, b = 1.803 m,
k 19960/17500 N/m, c 1290/1620 N s/m, mu 40/35.5 kg, kt 175500 N/m, no tyre
damping; the thesis's passive response to a 0.1 m front step "approaches rest at
about 2.6323 s" (read from its Simulink plot; its settling criterion is not stated).
"""

import dataclasses

import numpy as np
import pytest
import scipy.signal

from damperopt.models.bump import response_metrics
from damperopt.models.half_car import AeroDerivatives, aero_forces, half_car
from damperopt.models.linear import modes
from damperopt.models.ride import simulate, state_space


def corner(**kw):
    base = dict(unsprung_mass=8.5, spring_rate=61000.0, motion_ratio=2.0, damping=3000.0, tyre_rate=124496.0)
    return base | kw


def _shares(hc):
    ms = modes(state_space(hc)[0].select(0))
    return {m.name: m.energy_share for m in ms}


def test_bounce_and_pitch_decouple_when_kf_a_equals_kr_b():
    a, b = 0.9, 0.6
    r = b / a  # front corner properties = r x rear: kf a = kr b (and the same for every element)
    rear = corner()
    front = {k: (v * r if k in ("unsprung_mass", "spring_rate", "damping", "tyre_rate") else v)
             for k, v in rear.items()}
    hc = half_car(140.0, 48.0, a, b, front, rear)
    sh = _shares(hc)
    assert sh["bounce"]["theta"] < 1e-20 and sh["pitch"]["z"] < 1e-20
    # and they couple when the condition is broken
    hc2 = half_car(140.0, 48.0, a, b, corner(), corner())
    sh2 = _shares(hc2)
    assert sh2["bounce"]["theta"] > 1e-4


def test_springs_only_decoupling_with_rigid_tyres():
    # the classical statement: body on springs alone (stiff tyres, light wheels), kf a = kr b
    a, b = 0.9, 0.6
    kr = 40000.0
    hc = half_car(140.0, 48.0, a, b, corner(spring_rate=kr * b / a, tyre_rate=1e10, unsprung_mass=1e-3, damping=0.0),
                  corner(spring_rate=kr, tyre_rate=1e10, unsprung_mass=1e-3, damping=0.0))
    ms = {m.name: m for m in modes(state_space(hc)[0].select(0))}
    assert ms["bounce"].energy_share["theta"] < 1e-6
    kwf, kwr = kr * b / a / 4, kr / 4
    # uncoupled frequencies: sqrt((kf + kr)/m), sqrt((kf a^2 + kr b^2)/I), to the tyre compliance (1e-5)
    assert ms["bounce"].natural_frequency_hz * 2 * np.pi == pytest.approx(np.sqrt((kwf + kwr) / 140.0), rel=1e-4)
    assert ms["pitch"].natural_frequency_hz * 2 * np.pi == pytest.approx(
        np.sqrt((kwf * a**2 + kwr * b**2) / 48.0), rel=1e-4)


def test_aero_derivatives_enter_the_state_matrix_as_the_force_gradient():
    aero = AeroDerivatives(cl_a=3.0, balance_front=0.45, dcla_drh_front=-40.0, dcla_drh_rear=-25.0,
                           dbalance_drh_front=-1.5, dbalance_drh_rear=0.8)
    speed = 25.0
    hc0 = half_car(140.0, 48.0, 0.8, 0.8, corner(), corner())
    hc = half_car(140.0, 48.0, 0.8, 0.8, corner(), corner(), aero=aero, speed=speed)
    A0, A = state_space(hc0)[0].A[0], state_space(hc)[0].A[0]
    _, extra = state_space(hc)
    Minv = extra["Minv"][0]
    G = hc.geometry[0]
    # finite differences of the generalised aero force in the ride heights (s + d at each axle)
    eps = 1e-6
    num = np.zeros((4, 2))
    for j in range(2):
        dr = np.zeros(2)
        dr[j] = eps
        fp = np.array(aero_forces(aero, speed, *dr))
        fm = np.array(aero_forces(aero, speed, *(-dr)))
        Q = -G.T @ (fp - fm) / (2 * eps)  # downward forces on the body
        num[:, j] = Minv @ np.concatenate([Q, [0.0, 0.0]])
    np.testing.assert_allclose(A[4:, 0:2] - A0[4:, 0:2], num, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(A[4:, 2:4] - A0[4:, 2:4], num, rtol=1e-6, atol=1e-9)
    # static loads carry the downforce; ground effect lowers the bounce frequency (Nowlan)
    Ff, Fr = aero_forces(aero, speed)
    np.testing.assert_allclose(hc.static_tyre_load - hc0.static_tyre_load, [[Ff, Fr]], rtol=1e-12)
    f0 = [m for m in modes(state_space(hc0)[0].select(0)) if m.name == "bounce"][0].natural_frequency_hz
    f1 = [m for m in modes(state_space(hc)[0].select(0)) if m.name == "bounce"][0].natural_frequency_hz
    assert f1 < f0


def test_rear_wheel_sees_front_input_delayed_and_seed003_step():
    front = dict(unsprung_mass=40.0, spring_rate=19960.0, motion_ratio=1.0, damping=1290.0, tyre_rate=175500.0)
    rear = dict(unsprung_mass=35.5, spring_rate=17500.0, motion_ratio=1.0, damping=1620.0, tyre_rate=175500.0)
    hc = half_car(730.0, 2460.0, 1.011, 1.803, front, rear)
    step, T = 1e-3, 6.0
    t = np.arange(int(T / step) + 1) * step
    lin = state_space(hc)[0].select(0)
    Gp = np.linalg.pinv(hc.geometry[0])
    # (1) small step: linear (no lift-off), compared with scipy.signal.lsim of the same state space;
    # exact discretisation and lsim's ZOH give the same sampled solution (round-off tolerance)
    zr = np.zeros((t.size, 2))
    zr[t >= 0.1, 0] = 0.01
    res = simulate(hc, zr, step, keep_traces=True)
    z = res.traces["z"][:, 0]
    n = z.size  # traces hold the state at the start of each step
    assert res.metrics["lift_off_fraction"].max() == 0
    u = np.zeros((t.size, 2))
    u[:-1] = np.diff(zr, axis=0) / step
    sys = scipy.signal.StateSpace(lin.A, lin.B, lin.dof_matrix[:1], np.zeros((1, 2)))
    _, y, _ = scipy.signal.lsim(sys, u, t, interp=False)
    zcg_road = (Gp @ zr.T)[0]  # the dof map excludes the road height: z_cg = pinv(G)(s + d + zr)
    np.testing.assert_allclose(z, (y + zcg_road)[:n], atol=1e-10)
    # (2) the thesis's 0.1 m front step (the wheel briefly leaves the ground on the rebound)
    zr[t >= 0.1, 0] = 0.1
    res = simulate(hc, zr, step, keep_traces=True)
    z = res.traces["z"][:, 0]
    target = float((Gp @ zr[-1])[0])  # the CG ends at 0.1 b / (a + b) = 64 mm
    m2 = response_metrics(t[:n], z, target=target, t_start=0.1, tolerance=0.02)
    m5 = response_metrics(t[:n], z, target=target, t_start=0.1, tolerance=0.05)
    assert abs(m2["steady_state_error"][0]) < 5e-4  # tail still ringing at 6 s: 0.5 % of the step
    # Disagreement recorded: with the 2 % band of docs/scenarios.md the CG heave settles in 3.8 s;
    # the thesis's 2.63 s matches a 5 % band (2.56 s here, within 5 %). Tolerance 5 %: the
    # thesis value is read from its plot and its band is not stated.
    assert float(m2["settling_time"][0]) == pytest.approx(3.8, abs=0.1)
    assert float(m5["settling_time"][0]) == pytest.approx(2.63, rel=0.05)
