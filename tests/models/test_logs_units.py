"""Unit conversion of logged channels: every supported spelling, table-driven.

The expected factors are written out from their definitions (1 in = 25.4 mm exactly,
1 mile = 1609.344 m, standard gravity 9.80665 m/s^2, 1 deg = pi/180 rad), independently
of the conversion code (pint through damperopt.units).
"""

import math

import numpy as np
import pytest

from damperopt.errors import InputError
from damperopt.models.logs.units import normalise_unit, to_si

CASES = [
    # (unit as written in a log, kind, SI value of 1 unit)
    ("s", "time", 1.0), ("sec", "time", 1.0), ("ms", "time", 1e-3),
    ("m", "length", 1.0), ("mm", "length", 1e-3), ("[mm]", "length", 1e-3), ("cm", "length", 1e-2),
    ("in", "length", 0.0254), ("um", "length", 1e-6),
    ("m/s", "velocity", 1.0), ("mm/s", "velocity", 1e-3), ("mm/sec", "velocity", 1e-3),
    ("in/s", "velocity", 0.0254), ("ips", "velocity", 0.0254), ("km/h", "velocity", 1 / 3.6),
    ("kph", "velocity", 1 / 3.6), ("kmh", "velocity", 1 / 3.6), ("mph", "velocity", 1609.344 / 3600),
    ("ft/s", "velocity", 0.3048),
    ("g", "acceleration", 9.80665), ("G", "acceleration", 9.80665), ("m/s^2", "acceleration", 1.0),
    ("m/s²", "acceleration", 1.0), ("m/s2", "acceleration", 1.0),
    ("deg", "angle", math.pi / 180), ("°", "angle", math.pi / 180), ("rad", "angle", 1.0),
    ("deg/s", "angular_velocity", math.pi / 180), ("°/s", "angular_velocity", math.pi / 180),
    ("dps", "angular_velocity", math.pi / 180), ("rad/s", "angular_velocity", 1.0),
]


@pytest.mark.parametrize("unit,kind,si", CASES)
def test_unit_to_si(unit, kind, si):
    values = np.array([0.0, 1.0, -2.5])
    assert to_si(values, unit, "ch", kind) == pytest.approx(values * si, rel=1e-12, abs=0)


@pytest.mark.parametrize("unit,kind", [("mm/s", "length"), ("mm", "velocity"), ("g", "velocity"),
                                       ("deg", "angular_velocity"), ("km/h", "acceleration")])
def test_unit_of_the_wrong_kind_names_the_channel(unit, kind):
    with pytest.raises(InputError) as e:
        to_si([1.0], unit, "damper_FL (column 'Damper Pos FL')", kind)
    assert "damper_FL" in str(e.value) and unit in str(e.value)


@pytest.mark.parametrize("unit", ["bananas", "mm/qq", "zz"])
def test_unknown_unit_names_the_channel(unit):
    with pytest.raises(InputError) as e:
        to_si([1.0], unit, "speed (column 'Ground Speed')", "velocity")
    assert "speed" in str(e.value) and "unknown unit" in str(e.value)


def test_normalise_spellings():
    assert normalise_unit(" [°/s] ") == "deg/s"
    assert normalise_unit("G") == "standard_gravity"
    assert normalise_unit("") == "" and normalise_unit("-") == ""
