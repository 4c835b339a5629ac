"""Units in the vehicle file and the plausibility check that catches unit slips.

References: exact unit definitions (1 in = 0.0254 m, 1 lbf = 4.4482216152605 N) for the
conversions; the URE05e example (a Formula Student car) as the plausible baseline, whose
every field must pass unchanged, and whose analysis must be identical whether its
numbers are written in SI or with units.
"""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

from damperopt.errors import InputError
from damperopt.models.analysis import analyse_vehicle
from damperopt.models.vehicle import parse_vehicle

ROOT = Path(__file__).resolve().parents[2]
BASE = yaml.safe_load((ROOT / "examples" / "ure05e_vehicle.yaml").read_text())


def _with(**changes):
    doc = copy.deepcopy(BASE)
    for path, value in changes.items():
        node = doc
        parts = path.split("__")
        for p in parts[:-1]:
            node = node[p]
        node[parts[-1]] = value
    return doc


SLIPS = [
    # (label, changes, message regex)
    ("spring rate in N/mm", {"front__spring_rate": 61},
     r"front\.spring_rate = 61 N/m: implausible .*did you mean 61 N/mm = 61000 N/m\?"),
    ("tyre rate in N/mm", {"rear__tyre__vertical_rate": 150},
     r"rear\.tyre\.vertical_rate = 150 N/m: implausible .*did you mean 150 N/mm = 150000 N/m\?"),
    ("mass in g", {"sprung_mass": 278200},
     r"sprung_mass = 278200 kg: implausible .*did you mean 278200 g = 278.2 kg\?"),
    ("unsprung mass in g", {"front__unsprung_mass": 12000},
     r"front\.unsprung_mass = 12000 kg: implausible .*did you mean 12000 g = 12 kg\?"),
    ("track in mm", {"front__track": 1200},
     r"front\.track = 1200 m: implausible .*did you mean 1200 mm = 1.2 m\?"),
    ("knee in mm/s", {"front__damper__knee": 50},
     r"front\.damper\.knee = 50 m/s: implausible .*did you mean 50 mm/s = 0.05 m/s\?"),
    ("damping in lbf s/in", {"rear__damper__c": 17},
     r"rear\.damper\.c = 17 N s/m: implausible .*did you mean 17 lbf s/in = 2977.16 N s/m\?"),
    ("motion ratio as damper/wheel", {"front__motion_ratio": 0.5},
     r"front\.motion_ratio = 0\.5: the corner ride frequency .* outside .*did you give damper / wheel\? "
     r"With front\.motion_ratio = 2 the frequency"),
]


def test_the_example_is_plausible():
    parse_vehicle(BASE)


@pytest.mark.parametrize("label,changes,message", SLIPS, ids=[s[0] for s in SLIPS])
def test_unit_slips_are_caught_with_the_fix(label, changes, message):
    with pytest.raises(InputError, match=message):
        parse_vehicle(_with(**changes))


@pytest.mark.parametrize("label,changes,message", SLIPS, ids=[s[0] for s in SLIPS])
def test_allow_implausible_overrides_for_the_unusual_car(label, changes, message):
    field = next(iter(changes)).replace("__", ".")
    parse_vehicle({**_with(**changes), "allow_implausible": [field]})


def test_explicit_units_give_the_same_car_as_si():
    si = parse_vehicle(BASE)
    f, r = BASE["front"], BASE["rear"]
    with_units = _with(
        sprung_mass=f"{BASE['sprung_mass'] * 1000} g",
        wheelbase=f"{BASE['wheelbase'] * 1000} mm",
        front__spring_rate=f"{f['spring_rate'] / 1000} N/mm",
        front__unsprung_mass=f"{f['unsprung_mass'] / 0.45359237} lb",
        front__damper__c=f"{f['damper']['c'] * 0.0254 / 4.4482216152605} lbf s/in",
        front__damper__knee=f"{f['damper']['knee'] * 1000} mm/s",
        rear__damper__knee=f"{r['damper']['knee'] / 0.0254} in/s",
        rear__tyre__vertical_rate=f"{r['tyre']['vertical_rate'] / 1000} kN/m",
    )
    u = parse_vehicle(with_units)
    a, b = si.model_dump(), u.model_dump()
    assert a.keys() == b.keys()
    assert u.front.spring_rate == pytest.approx(si.front.spring_rate, rel=1e-12)
    assert u.front.damper.c == pytest.approx(si.front.damper.c, rel=1e-12)
    assert u.rear.damper.knee == pytest.approx(si.rear.damper.knee, rel=1e-12)
    assert u.sprung_mass == pytest.approx(si.sprung_mass, rel=1e-12)
    ra, rb = analyse_vehicle(si, "quarter", "front"), analyse_vehicle(u, "quarter", "front")
    assert ra.keys() == rb.keys()
    for k in ra:
        if isinstance(ra[k], float):
            assert rb[k] == pytest.approx(ra[k], rel=1e-9), k


@pytest.mark.parametrize("changes,message", [
    ({"front__spring_rate": "61 N"}, r"front\.spring_rate = '61 N': unit 'N' is not a unit of stiffness"),
    ({"front__spring_rate": "278.2"}, r"front\.spring_rate = '278.2': a number in quotes"),
    ({"sprung_mass": True}, r"sprung_mass = True: must be a number"),
    ({"front__damper__knee": "50 mm"}, r"front\.damper\.knee = '50 mm': unit 'mm' is not a unit of velocity"),
])
def test_wrong_units_name_the_field(changes, message):
    with pytest.raises(InputError, match=message):
        parse_vehicle(_with(**changes))
