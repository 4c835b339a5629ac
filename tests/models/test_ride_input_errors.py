"""Bad input to the ride models, the simulator and the scenario parser: one table,
each row the call and the message it must raise (InputError only)."""

import numpy as np
import pytest

from damperopt.models.analysis import analyse_vehicle
from damperopt.models.eighth_car import eighth_car
from damperopt.models.equivalent import equivalent_linearisation
from damperopt.models.half_car import half_car
from damperopt.models.linear import spectral_rms
from damperopt.models.quarter_car import quarter_car, quarter_car_state_space
from damperopt.models.ride import simulate
from damperopt.models.scenarios import parse_scenario, run_scenario
from damperopt.models.vehicle import parse_vehicle
from damperopt.errors import InputError

URE = dict(sprung_mass=69.95, unsprung_mass=8.5, spring_rate=61000.0, motion_ratio=2.0, damping=3000.0,
           tyre_rate=124496.0)
CORNER = dict(unsprung_mass=8.5, spring_rate=61000.0, motion_ratio=2.0, damping=3000.0, tyre_rate=124496.0)
VEH = {"front": {"corner_sprung_mass": 69.95, "unsprung_mass": 8.5, "spring_rate": 61000, "motion_ratio": 2.0,
                 "tyre": {"vertical_rate": 124496}, "damper": {"model": "linear", "c": 3000}}}
ROAD = {"kind": "flat", "length": 50, "dx": 0.05}


def _qc(**kw):
    return quarter_car(**(URE | kw))


def _sim(step=1e-3, settle=0.0, n=100):
    return simulate(_qc(), np.zeros((n + 1, 1)), step, settle=settle)


def _diverge():
    # the integrator's own guard: a free 1-DOF mass with an explicit residual spring of
    # omega = 1000 rad/s at h = 1.5 ms grows by (1 + h^2 w^2 / 4) per step and blows up
    from damperopt.models.integrate import discretise, integrate
    A = np.array([[[0.0, 1.0], [0.0, 0.0]]])
    disc = discretise(A, np.zeros((1, 2, 1)), np.array([[[0.0], [1.0]]]), 1.5e-3)
    return integrate(disc, np.array([[1e-3, 0.0]]), np.zeros((20000, 1)),
                     lambda x, u: (-1e6 * x[:1], x[:1]), lambda *a: None, suggest_step=2e-4)


CASES = [
    ("negative sprung mass", lambda: _qc(sprung_mass=-1.0), r"corner\.corner_sprung_mass = -1\.0: must be > 0 \[kg\]"),
    ("zero unsprung mass", lambda: _qc(unsprung_mass=0.0), r"corner\.unsprung_mass = 0\.0: must be > 0 \[kg\]"),
    ("negative damping", lambda: _qc(damping=-5.0), r"corner\.damper\.c = -5\.0: must be >= 0"),
    ("zero motion ratio", lambda: _qc(motion_ratio=0.0), r"corner\.motion_ratio = 0\.0: must be > 0"),
    ("nan tyre rate", lambda: _qc(tyre_rate=np.nan), r"corner\.tyre\.vertical_rate = nan: must be > 0"),
    ("batch member named", lambda: _qc(spring_rate=[61000.0, -2.0]),
     r"corner\.spring_rate = -2\.0: must be > 0 \[N/m\] \(batch member 1\)"),
    ("half car inertia", lambda: half_car(140.0, 0.0, 0.8, 0.8, CORNER, CORNER), r"inertia\.pitch = 0\.0: must be > 0"),
    ("half car missing key", lambda: half_car(140.0, 48.0, 0.8, 0.8, CORNER, {"unsprung_mass": 8.5}),
     r"rear\.spring_rate: required field is missing"),
    ("eighth car mass", lambda: eighth_car(-3.0, 1000.0), r"mass = -3\.0: must be > 0 \[kg\]"),
    ("step too large", lambda: _sim(step=0.05),
     r"step = 0\.05: must be <= 0\.0165 s .*unstable.*use step <= 0\.00165 s"),
    ("zero step", lambda: _sim(step=0.0), r"step = 0\.0: must be > 0 \[s\]"),
    ("settle too long", lambda: _sim(settle=1.0), r"settle = 1\.0: must be >= 0 and shorter than the run"),
    ("diverging run", _diverge, r"simulation diverged .* step is too large for the stiffest mode; use step <= 0\.0002 s"),
    ("road shape", lambda: simulate(_qc(), np.zeros((10, 2)), 1e-3), r"road input shape \(10, 1, 2\): must be \(steps\+1, 1\)"),
    ("bad band", lambda: spectral_rms(quarter_car_state_space(_qc()), lambda f: f, (5.0, 1.0)),
     r"band = \(5\.0, 1\.0\): must be 0 < f1 < f2 \[Hz\]"),
    ("linearise a linear damper", lambda: equivalent_linearisation(_qc(), intensity=1.0),
     r"no damper law to linearise"),
    ("unknown scenario kind", lambda: parse_scenario({"kind": "drag_race"}),
     r"scenario\.kind = 'drag_race': must be one of straight_line, bump"),
    ("handling scenario", lambda: parse_scenario({"kind": "skidpad"}), r"needs the full-car handling models"),
    ("scenario negative speed", lambda: parse_scenario({"kind": "straight_line", "speed": -3, "road": ROAD}),
     r"scenario\.speed = -3"),
    ("scenario unknown key", lambda: parse_scenario({"kind": "bump", "speed": 3, "road": ROAD, "sped": 1}),
     r"scenario\.sped: unknown key"),
    ("simulate eighth", lambda: run_scenario(parse_vehicle(VEH), {"kind": "bump", "speed": 3, "road": ROAD},
                                             model="eighth"), r"model = 'eighth': must be one of quarter, half"),
    ("analyse unknown model", lambda: analyse_vehicle(parse_vehicle(VEH), "tenth"),
     r"model = 'tenth': must be one of eighth, quarter, half"),
    ("half car without rear axle", lambda: analyse_vehicle(parse_vehicle(VEH), "half"),
     r"rear: required field is missing"),
]


@pytest.mark.parametrize("name,call,message", CASES, ids=[c[0] for c in CASES])
def test_bad_input(name, call, message):
    with pytest.raises(InputError, match=message):
        call()
