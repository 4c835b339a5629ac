"""The .tir reader: sections, comments, units, unknown keys, and the errors of a bad file."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from damperopt.errors import InputError
from damperopt.models.tir import FITTYP_VERSIONS, TyreProperties, parse_tir, read_tir

DATA = Path(__file__).resolve().parents[1] / "data" / "tyres"
MF61 = DATA / "damperopt_fsae_10in_mf61.tir"
MF52 = DATA / "damperopt_fsae_13in_mf52.tir"


def _line_of(text: str, pattern: str) -> int:
    for i, line in enumerate(text.splitlines(), start=1):
        if re.search(pattern, line):
            return i
    raise AssertionError(pattern)


def test_mf61_file_is_read_in_si():
    t = read_tir(MF61)
    assert isinstance(t, TyreProperties)
    assert (t.fittyp, t.version) == (61, "6.1")
    assert t.nominal_load == 1100.0 and t.unloaded_radius == 0.2286
    assert t.vertical_stiffness == 110000.0 and t.vertical_damping == 50.0
    assert t.tyre_side == "Left"
    assert t.get("lateral_coefficients", "pky1") == -28.0  # case-insensitive look-up
    assert t.tables["SHAPE"][0] == "{radial width}" and len(t.tables["SHAPE"]) == 5
    assert t.unknown == ()
    assert t.lines[("VERTICAL", "FNOMIN")] == _line_of(MF61.read_text(), r"^FNOMIN")


def test_mf52_file_in_mm_and_kn_is_converted_and_its_unknown_key_reported():
    t = read_tir(MF52)
    assert (t.fittyp, t.version) == (6, "5.2")
    # [UNITS] LENGTH='mm', FORCE='kN': dimensional keys to SI, coefficients untouched.
    assert t.unloaded_radius == pytest.approx(0.260, rel=1e-12)
    assert t.nominal_load == pytest.approx(1500.0, rel=1e-12)           # lower-case 'fnomin' read
    assert t.vertical_stiffness == pytest.approx(125000.0, rel=1e-12)   # kN/mm -> N/m
    assert t.vertical_damping == pytest.approx(50.0, rel=1e-12)         # kN s/mm -> N s/m
    assert t.number("MODEL", "LONGVL") == pytest.approx(11.2, rel=1e-12)  # mm/s -> m/s
    assert t.number("VERTICAL_FORCE_RANGE", "FZMAX") == pytest.approx(4500.0, rel=1e-12)
    assert t.get("LATERAL_COEFFICIENTS", "PKY1") == -22.0
    assert t.unit_factors["LENGTH"] == pytest.approx(1e-3) and t.unit_factors["FORCE"] == pytest.approx(1e3)
    line = _line_of(MF52.read_text(), r"^USER_FLAG")
    assert t.unknown == (f"line {line}: [MODEL] USER_FLAG",)
    assert t.get("MODEL", "USER_FLAG") == 1.0  # kept


def test_degrees_and_inches_are_converted():
    text = MF61.read_text().replace("ANGLE                    = 'radians'", "ANGLE = 'degree'")
    text = text.replace("LENGTH                   = 'meter'", "LENGTH = 'inch'")
    text = text.replace("UNLOADED_RADIUS          = 0.2286", "UNLOADED_RADIUS = 9.0")
    text = text.replace("ALPMAX                   = 0.26", "ALPMAX = 15")
    t = parse_tir(text)
    assert t.unloaded_radius == pytest.approx(0.2286, rel=1e-12)
    assert t.number("SLIP_ANGLE_RANGE", "ALPMAX") == pytest.approx(0.2617993877991494, rel=1e-12)
    # pressure is force / length^2: 83000 N/in^2 -> Pa
    assert t.number("OPERATING_CONDITIONS", "NOMPRES") == pytest.approx(83000 / 0.0254 ** 2, rel=1e-12)
    assert t.get("LATERAL_COEFFICIENTS", "PHY1") == 0.002  # a coefficient: never converted


def test_comments_quotes_fortran_exponents():
    text = """! header comment line
[MODEL]
FITTYP = 62   $ MF 6.2
tyreside = 'Ri$ght'  $ a $ inside quotes is not a comment
[DIMENSION]
UNLOADED_RADIUS = 2.286D-1
[VERTICAL]
FNOMIN = +1.1e3
[LONGITUDINAL_COEFFICIENTS]
PCX1 = 1.6
PDX1 = 1.6
PKX1 = 40
[LATERAL_COEFFICIENTS]
PCY1 = 1.45
PDY1 = "1.6"
PKY1 = -28
PKY2 = 1.8
"""
    with pytest.raises(InputError, match=r"<text>:15: \[LATERAL_COEFFICIENTS\] PDY1 = '1.6': must be a number"):
        parse_tir(text)
    t = parse_tir(text.replace('"1.6"', "1.6"))
    assert t.version == "6.2" and t.tyre_side == "Ri$ght"
    assert t.unloaded_radius == 0.2286 and t.nominal_load == 1100.0
    assert FITTYP_VERSIONS[62] == "6.2"


# --- the hand-written bad property file: each fault a clear error naming line and key -------

BAD = """[MODEL]
FITTYP                   = 61
[DIMENSION]
UNLOADED_RADIUS          = 0.2286
[VERTICAL]
FNOMIN                   = 1100
[LONGITUDINAL_COEFFICIENTS]
PCX1                     = 1.6
PDX1                     = 1.6
PKX1                     = 40
[LATERAL_COEFFICIENTS]
PCY1                     = 1.45
PDY1                     = 1.6
PKY1                     = -28
PKY2                     = 1.8
"""


def test_the_clean_hand_written_file_reads():
    t = parse_tir(BAD, "hand.tir")
    assert t.version == "6.1" and t.unknown == ()


def test_typo_in_a_required_key_names_line_key_and_intended_key():
    text = BAD.replace("PKY1                     = -28", "PKYI                     = -28")
    with pytest.raises(InputError) as e:
        parse_tir(text, "hand.tir")
    assert str(e.value) == ("hand.tir:14: [LATERAL_COEFFICIENTS] PKYI is not a key of [LATERAL_COEFFICIENTS]; "
                            "did you mean PKY1 (required, missing)?")


def test_typo_in_an_optional_key_is_reported_not_fatal():
    t = parse_tir(BAD + "PEY11                    = 0.3\n", "hand.tir")
    assert t.unknown == ("line 16: [LATERAL_COEFFICIENTS] PEY11 (did you mean PEY1?)",)


def test_missing_section_names_the_section_and_where_its_keys_went():
    text = BAD.replace("[LATERAL_COEFFICIENTS]\n", "")
    with pytest.raises(InputError) as e:
        parse_tir(text, "hand.tir")
    assert str(e.value) == ("hand.tir: section [LATERAL_COEFFICIENTS] missing (required for keys PCY1, PDY1, "
                            "PKY1, PKY2); its key PCY1 was found at line 11 under [LONGITUDINAL_COEFFICIENTS] "
                            "(a missing or misspelt section header?)")


def test_wrong_fittyp_names_line_and_the_allowed_values():
    with pytest.raises(InputError) as e:
        parse_tir(BAD.replace("= 61", "= 52"), "hand.tir")
    assert str(e.value) == ("hand.tir:2: [MODEL] FITTYP = 52: not a supported Magic Formula version; allowed "
                            "5, 6, 21 (MF 5.2 / PAC2002) and 61, 62 (MF 6.1 / 6.2)")
    assert e.value.field == "MODEL.FITTYP"


def test_non_numeric_value_names_line_and_key():
    with pytest.raises(InputError) as e:
        parse_tir(BAD.replace("= 1.45", "= 1,45"), "hand.tir")
    assert str(e.value).startswith("hand.tir:12: [LATERAL_COEFFICIENTS] PCY1 = 1,45: not a number")
    assert e.value.field == "LATERAL_COEFFICIENTS.PCY1"


def test_missing_required_coefficient_names_section_key_and_line():
    with pytest.raises(InputError) as e:
        parse_tir(BAD.replace("PKX1                     = 40\n", ""), "hand.tir")
    assert str(e.value) == ("hand.tir:7: [LONGITUDINAL_COEFFICIENTS] PKX1 missing (required by the Magic "
                            "Formula; the section starts at line 7)")


def test_other_errors():
    with pytest.raises(InputError, match=r"hand.tir:16: \[LATERAL_COEFFICIENTS\] PKY2 defined twice \(also at line 15\)"):
        parse_tir(BAD + "PKY2 = 1.9\n", "hand.tir")
    with pytest.raises(InputError, match=r"section \[MODEL\] missing"):
        parse_tir(BAD.replace("[MODEL]\nFITTYP                   = 61\n", ""), "hand.tir")
    with pytest.raises(InputError, match=r"hand.tir:6: \[VERTICAL\] FNOMIN = 0.0: must be > 0"):
        parse_tir(BAD.replace("= 1100", "= 0"), "hand.tir")
    with pytest.raises(InputError, match=r"hand.tir:2: \[UNITS\] LENGTH = 'furlongs per bushel': unknown unit"):
        parse_tir("[UNITS]\nLENGTH = 'furlongs per bushel'\n" + BAD, "hand.tir")
    with pytest.raises(InputError, match=r"cannot read the tyre property file"):
        read_tir(DATA / "no_such_file.tir")
    with pytest.raises(InputError, match=r"hand.tir:1: 'FITTYP = 61' before any \[SECTION\] header"):
        parse_tir("FITTYP = 61\n" + BAD, "hand.tir")
