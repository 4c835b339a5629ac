"""Vehicle file format: the URE05e example, derived corner masses, overrides, required keys."""

from pathlib import Path

import pytest
import yaml

from damperopt.models.dampers import DualRateDamper
from damperopt.models.vehicle import apply_overrides, corner_sprung_mass, load_vehicle, parse_vehicle, require_fields
from damperopt.errors import InputError

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "ure05e_vehicle.yaml"


@pytest.fixture
def doc():
    return yaml.safe_load(EXAMPLE.read_text())


def test_example_loads():
    v = load_vehicle(EXAMPLE)
    assert v.name == "URE05e"
    assert isinstance(v.front.damper, DualRateDamper) and v.front.damper.e_d == 0.3
    assert v.rear.tyre.vertical_rate == 124496 and v.front.motion_ratio == 2.0


def test_corner_sprung_mass_explicit_and_derived(doc):
    """Explicit corner mass wins; otherwise sprung_mass * wdf / 2 (front), * (1 - wdf) / 2 (rear).
    URE05e: 278.2 kg and 0.503 give 69.97 / 69.13 kg against table 3.1's 69.95 / 69.15 kg
    (wdf is printed to 3 digits, hence 0.03 kg)."""
    v = load_vehicle(doc)
    assert corner_sprung_mass(v, "front") == 69.95
    for axle in ("front", "rear"):
        del doc[axle]["corner_sprung_mass"]
    v = load_vehicle(doc)
    assert corner_sprung_mass(v, "front") == pytest.approx(278.2 * 0.503 / 2)
    assert corner_sprung_mass(v, "rear") == pytest.approx(69.15, abs=0.03)


def test_single_corner_vehicle():
    v = parse_vehicle({"front": {"spring_rate": 61000, "motion_ratio": 2, "corner_sprung_mass": 69.95,
                                 "damper": {"model": "linear", "c": 3000}}})
    assert v.rear is None and v.sprung_mass is None
    require_fields(v, ["front.corner_sprung_mass", "front.spring_rate"], "the eighth-car model")
    with pytest.raises(InputError, match=r"front\.unsprung_mass: required by the quarter-car model but missing"):
        require_fields(v, ["front.unsprung_mass"], "the quarter-car model")
    with pytest.raises(InputError, match=r"rear: required field is missing"):
        corner_sprung_mass(v, "rear")
    v2 = parse_vehicle({"front": {"spring_rate": 61000, "motion_ratio": 1, "damper": {"model": "linear", "c": 3000}}})
    with pytest.raises(InputError, match="front.corner_sprung_mass: required field is missing .give it, or both sprung_mass"):
        corner_sprung_mass(v2, "front")


def test_overrides(doc):
    out = apply_overrides(doc, ["front.damper.c=3500", "rear.damper.e_d=0.25", "front.damper.friction=20",
                                "aero={cl_a: 3.0}"])
    assert doc["front"]["damper"]["c"] == 3000  # input untouched
    v = parse_vehicle(out)
    assert v.front.damper.c == 3500 and v.rear.damper.e_d == 0.25 and v.front.damper.friction == 20
    assert v.aero.cl_a == 3.0 and v.aero.air_density == 1.225
    assert load_vehicle(EXAMPLE, ["front.motion_ratio=1.5"]).front.motion_ratio == 1.5


def test_file_errors_name_the_file(tmp_path, doc):
    doc["front"]["damper"]["e_d"] = 1.0
    p = tmp_path / "car.yaml"
    p.write_text(yaml.safe_dump(doc))
    with pytest.raises(InputError, match=r"car\.yaml: front\.damper\.e_d = 1\.0: Input should be less than 1"):
        load_vehicle(p)
