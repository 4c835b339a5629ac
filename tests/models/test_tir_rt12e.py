"""The RT12e property file (examples/rt12e_tyre.tir) and the RT12e example that uses it
(examples/rt12e_vehicle_tir.yaml); docs/tyres.md, "RT12e with a property file".

The file is MF 5.2 with its lateral coefficients set in closed form from the values it was
built from (the thesis, Kostrzewski 2021, gives the tyre's size, vertical rate and that it
ran MF 5.2, but no coefficient, so these values are the example's assumed simplified tyre):
at FNOMIN = 650 N, Kya = -25 Fz = -16 250 N/rad, (dKya/dFz)/(Kya/Fz) = 0.7, mu = 1.7,
dmu/ddfz = -0.17, sigma_alpha = 0.2 m. The coefficients are printed to 7 significant
digits, so the checks are to 1e-6 relative (1e-9 for mu, whose coefficients are exact).

The full car: the linear bicycle model ``r/delta = u / (L + K u^2)``, ``K = m_f/C_f -
m_r/C_r``, with the MF's own cornering stiffness at the static loads (at the run's speed,
with the aero load the full car puts in its static state), ``C = sum |Kya(Fz_static)|`` per
axle. Measured: 2 deg at the steering wheel, 30 km/h: 5.47732 against 5.47726 1/s (1e-5);
the thesis' 35 deg (0.9 g, loads from 430 to 990 N): 5.4997, +0.4 %. Tolerances: 1 % for the
small step (the full car's second-order load-transfer and lag terms stay well below it), 2 %
at 35 deg (the nonlinear range of the curve, as the URE05e test's 2 %).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from damperopt.models import magic_formula as mf
from damperopt.models.full_car import full_car_from_vehicle
from damperopt.models.handling import parse_handling_scenario, step_steer
from damperopt.models.tir import read_tir
from damperopt.models.vehicle import load_vehicle

ROOT = Path(__file__).resolve().parents[2]
TIR = ROOT / "examples" / "rt12e_tyre.tir"
VEHICLE = ROOT / "examples" / "rt12e_vehicle_tir.yaml"
FZ0 = 650.0
U = 30 / 3.6  # [m/s] the thesis' step steer speed


@pytest.fixture(scope="module")
def tyre():
    return read_tir(TIR)


def test_property_file_parses_as_mf52_without_unknown_keys(tyre):
    assert tyre.fittyp == 6 and tyre.version == "5.2"
    assert tyre.unknown == ()
    assert tyre.nominal_load == FZ0
    assert tyre.unloaded_radius == pytest.approx(0.2032)  # 16 in diameter
    assert tyre.vertical_stiffness == 104000.0            # thesis table 3


def test_cornering_stiffness_friction_and_relaxation_are_the_values_built_from(tyre):
    assert float(mf.cornering_stiffness(tyre, FZ0)) == pytest.approx(-25.0 * FZ0, rel=1e-6)
    h = 1e-3 * FZ0
    slope = (float(mf.cornering_stiffness(tyre, FZ0 + h)) - float(mf.cornering_stiffness(tyre, FZ0 - h))) / (2 * h)
    assert slope / (-25.0) == pytest.approx(0.7, rel=1e-5)
    for fz, mu in ((FZ0, 1.7), (1.5 * FZ0, 1.7 - 0.17 * 0.5), (0.5 * FZ0, 1.7 + 0.17 * 0.5)):
        assert float(np.squeeze(mf.peak_mu(tyre, fz))) == pytest.approx(mu, rel=1e-9)
    assert float(mf.relaxation_lengths(tyre, FZ0)[1]) == pytest.approx(0.2, rel=1e-6)
    # symmetric fit: no offsets
    assert float(mf.fy0(tyre, FZ0, 0.0)) == 0.0
    assert float(mf.fy0(tyre, FZ0, -0.05)) == pytest.approx(-float(mf.fy0(tyre, FZ0, 0.05)), rel=1e-12)


def test_example_takes_its_lateral_law_from_the_file(tyre):
    v = load_vehicle(VEHICLE)
    for axle in (v.front, v.rear):
        lt = axle.tyre.lateral
        assert lt.model == "tir"
        np.testing.assert_array_equal(lt.packed, mf.pack_lateral(tyre))
        assert lt.relaxation_length == pytest.approx(0.2, rel=1e-6)
        assert axle.tyre.radius == 0.203 and axle.tyre.vertical_rate == 104000  # the vehicle's values win


def _bicycle_gain(v, tyre):
    car = full_car_from_vehicle(v, U)
    fz = car.p["fz0"][0]
    cf = sum(abs(float(mf.cornering_stiffness(tyre, fz[i]))) for i in (0, 1))
    cr = sum(abs(float(mf.cornering_stiffness(tyre, fz[i]))) for i in (2, 3))
    m_f = v.sprung_mass * v.weight_distribution_front + 2 * v.front.unsprung_mass
    m_r = v.sprung_mass * (1 - v.weight_distribution_front) + 2 * v.rear.unsprung_mass
    k = m_f / cf - m_r / cr
    return U / (v.wheelbase + k * U**2)


@pytest.mark.parametrize("swa, rel", [(2.0, 0.01), (35.0, 0.02)])
def test_step_steer_is_steady_and_has_the_bicycle_gain(tyre, swa, rel):
    v = load_vehicle(VEHICLE)
    spec = parse_handling_scenario({"kind": "step_steer", "speed": U, "steering_wheel_angle": swa,
                                    "ramp_time": 0.15, "duration": 3.0})
    m = step_steer(v, spec)[0]
    iso = m["iso7401"]
    assert not iso["spun"] and iso["steady"]
    r = iso["yaw_rate"]["steady_state"]
    delta = np.radians(swa) / v.steering_ratio
    assert r / delta == pytest.approx(_bicycle_gain(v, tyre), rel=rel)
    if swa == 35.0:  # the thesis' step: "targets an 8 m radius" (radius within 5 %, as for the simplified tyre)
        assert U / r == pytest.approx(8.0, rel=0.05)
        assert 0.01 < iso["yaw_rate"]["overshoot"] < 0.06
        assert max(m["damper_velocity_peak"].values()) < 0.1
