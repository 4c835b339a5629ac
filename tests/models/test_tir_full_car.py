"""The full car with ``tyre.model: tir`` tyres: the Magic Formula inside the compiled loop.

References: the lateral force each corner applies is the property file's Magic Formula
(``models.magic_formula.fy0`` at the corner's slip angle and load, in the vehicle axes,
mirrored on the right-hand side); the small-steer yaw-rate gain is the linear bicycle
model's ``r/delta = u / (L + K u^2)``, ``K = m_f/C_f - m_r/C_r`` with the MF's own cornering
stiffness at the static loads, ``C = 2 |Kya(Fz_static)|`` per axle (2 %, as the full car's
own bicycle test: second-order load-transfer and shift terms stay well below it).
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from damperopt.models import magic_formula as mf
from damperopt.models.full_car import full_car_from_vehicle, simulate_full_car
from damperopt.models.handling import parse_handling_scenario, step_steer
from damperopt.models.tir import read_tir
from damperopt.models.vehicle import load_vehicle, parse_vehicle

ROOT = Path(__file__).resolve().parents[2]
TIR = ROOT / "tests" / "data" / "tyres" / "damperopt_fsae_10in_mf61.tir"
G = 9.80665


@pytest.fixture(scope="module")
def car_doc():
    d = load_vehicle(ROOT / "examples" / "ure05e_vehicle.yaml").model_dump(exclude_none=True)
    d = copy.deepcopy(d)
    for axle in ("front", "rear"):
        d[axle]["tyre"] = {"model": "tir", "file": str(TIR), "vertical_rate": d[axle]["tyre"]["vertical_rate"],
                           "radius": d[axle]["tyre"]["radius"]}
    return parse_vehicle(d, base_dir=ROOT).model_dump(exclude_none=True)  # as read from a vehicle file


def test_tir_tyre_without_lateral_takes_the_files_lateral_law(car_doc):
    v = load_vehicle(car_doc)
    lt = v.front.tyre.lateral
    t = read_tir(TIR)
    assert lt.model == "tir" and lt.measured_side == "left"
    np.testing.assert_array_equal(lt.packed, mf.pack_lateral(t))
    assert lt.nominal_load == 1100.0
    assert lt.cornering_stiffness == pytest.approx(abs(float(mf.cornering_stiffness(t, 1100.0))) / 1100.0)
    assert lt.relaxation_length == pytest.approx(float(mf.relaxation_lengths(t, 1100.0)[1]))
    car = full_car_from_vehicle(v, 15.0)
    fz0 = car.p["fz0"][0]
    # C0 of the linear part: the MF's own cornering stiffness at the static loads
    np.testing.assert_allclose(car.p["C0"][0], -mf.cornering_stiffness(t, fz0), rtol=1e-12)
    # left wheels on the file's side (Left), right wheels mirrored
    np.testing.assert_array_equal(car.tyres.mf[0, :, 1], [1.0, -1.0, 1.0, -1.0])


def test_compiled_loop_applies_the_magic_formula_and_the_bicycle_gain(car_doc):
    v = load_vehicle(car_doc)
    t = read_tir(TIR)
    u = 16.1
    spec = parse_handling_scenario({"kind": "step_steer", "speed": u, "steering_wheel_angle": 2.0,
                                    "duration": 4.0})
    m = step_steer(v, spec)[0]
    # every corner's lateral force is the file's MF at its slip angle and load (vehicle axes):
    # a 1.5 s run with a steering ramp to 40 deg at the wheel (slip angles past the peak)
    car = full_car_from_vehicle(v, u)
    h, steps = 1e-3, 1500
    rate = np.where(np.arange(steps) < 500, np.radians(40.0) / 0.5 / v.steering_ratio, 0.0)
    keep = [f"{q}_{w}" for q in ("slip_angle", "fz", "fy") for w in ("FL", "FR", "RL", "RR")]
    run = simulate_full_car(car, h, steer_rate=rate, steps=steps, keep=keep)
    for w, side in (("FL", 1.0), ("FR", -1.0), ("RL", 1.0), ("RR", -1.0)):
        a, fz, fy = (run.outputs[f"{q}_{w}"][:, 0] for q in ("slip_angle", "fz", "fy"))
        expected = side * mf.fy0(t, fz, -side * a)
        np.testing.assert_allclose(fy, expected, rtol=1e-9, atol=1e-6)
    assert np.max(np.abs(run.outputs["slip_angle_FL"])) > 0.05
    # small-steer yaw gain against the linear bicycle model with the MF's own stiffness
    r_ss = m["iso7401"]["yaw_rate"]["steady_state"]
    delta = np.radians(2.0) / v.steering_ratio
    ms, wdf, L = v.sprung_mass, v.weight_distribution_front, v.wheelbase
    m_f = ms * wdf + 2 * v.front.unsprung_mass
    m_r = ms * (1 - wdf) + 2 * v.rear.unsprung_mass
    fzf = ms * wdf * G / 2 + v.front.unsprung_mass * G
    fzr = ms * (1 - wdf) * G / 2 + v.rear.unsprung_mass * G
    Cf, Cr = (2 * abs(float(mf.cornering_stiffness(t, fz))) for fz in (fzf, fzr))
    K = m_f / Cf - m_r / Cr
    assert r_ss / delta == pytest.approx(u / (L + K * u**2), rel=0.02)


def test_quasi_static_cornering_with_the_magic_formula(car_doc):
    """Small lateral acceleration: axle slip angle = axle force / (2 |Kya(Fz_static)|) (2 %);
    past the tyres' friction the steady state is refused."""
    from damperopt.models.handling import steady_state_cornering

    v = load_vehicle(car_doc)
    t = read_tir(TIR)
    car = full_car_from_vehicle(v, 10.0)
    r = steady_state_cornering(car, 2.0, 1 / 8.0)
    fz0 = car.p["fz0"][0]
    for k, (i, j) in enumerate(((0, 1), (2, 3))):
        c = abs(float(mf.cornering_stiffness(t, fz0[i]))) + abs(float(mf.cornering_stiffness(t, fz0[j])))
        assert r["slip_angle"][k] == pytest.approx(r["axle_force"][k] / c, rel=0.02)
    assert r["holds"]
    assert not steady_state_cornering(car, 25.0, 1 / 8.0)["holds"]  # 2.5 g: beyond peak mu ~1.6
