"""damperopt.units: text quantities to SI, checked against exact unit definitions."""

from __future__ import annotations

import pytest

from damperopt.errors import InputError
from damperopt.units import split_header, to_si

# Exact definitions: 1 in = 0.0254 m (1959), 1 lbf = 0.45359237 kg * 9.80665 m/s^2, 1 g = 1e-3 kg.
LBF = 0.45359237 * 9.80665


@pytest.mark.parametrize("text,kind,si", [
    ("61 N/mm", "stiffness", 61000.0),
    ("350 lbf/in", "stiffness", 350 * LBF / 0.0254),
    ("17 lbf s/in", "damping", 17 * LBF / 0.0254),
    ("17 lbf*s/in", "damping", 17 * LBF / 0.0254),
    ("50 mm/s", "velocity", 0.05),
    ("2 in/s", "velocity", 2 * 0.0254),
    ("58 km/h", "velocity", 58 / 3.6),
    ("270 kg", "mass", 270.0),
    ("500 g", "mass", 0.5),
    ("25 mm", "length", 0.025),
    ("90 deg", "angle", 1.5707963267948966),
    ("1.2e3 N", "force", 1200.0),
    (3000, "damping", 3000.0),
    (0.05, "velocity", 0.05),
])
def test_quantities_convert_to_si(text, kind, si):
    assert to_si(text, kind, "x") == pytest.approx(si, rel=1e-12)


@pytest.mark.parametrize("value,match", [
    ("61 N", r"front.spring_rate: unit 'N' is not a unit of stiffness"),
    ("61 blorps/mm", r"unknown unit"),
    ("N/mm", r"must be a number or a number with a unit"),
    (True, r"must be a number"),
    (float("inf"), r"must be finite"),
    ([1], r"must be a number"),
])
def test_bad_quantities_name_the_field(value, match):
    with pytest.raises(InputError, match=match):
        to_si(value, "stiffness", "front.spring_rate")


def test_header_split():
    assert split_header("Velocity (in/s)") == ("velocity", "in/s")
    assert split_header("Force [lbf]") == ("force", "lbf")
    assert split_header("velocity_m_s") == ("velocity_m_s", None)
