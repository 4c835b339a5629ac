"""Public property files (Project Chrono, BSD-3-Clause; tests/data/tyres/README.md) and a table
of (Fz, alpha, kappa) points at the nominal load where the equations reduce to few terms.

At Fz = Fz0 (dfz = 0), gamma = 0 and the nominal pressure, the MF 5.2 and MF 6.1 equations of
Pacejka (3rd ed. 4.E9-4.E67) reduce to the first coefficient of each factor, written out
below by hand (plain ``math``). The forces must match to 1e-9 relative or 1e-6 N (the 1e-6
regularisation of B = K / (C D + eps) in the implementation, omitted here); this is a
check of the implementation against the published equations in their reduced form
(MFeval's values for the same files: test_magic_formula_mfeval.py).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from damperopt.models import magic_formula as mf
from damperopt.models.tir import read_tir

DATA = Path(__file__).resolve().parents[1] / "data" / "tyres"
VW = DATA / "public" / "chrono_vw_microbus_mf_185_80R14.tir"
FED = DATA / "public" / "chrono_fed_335_65R22_5_G275MSA_60psi.tir"
FSAE61 = DATA / "damperopt_fsae_10in_mf61.tir"

POINTS = [(a, k) for a in (-0.2, -0.05, 0.0, 0.02, 0.1) for k in (-0.3, -0.04, 0.0, 0.01, 0.15)]


def _mf(B, C, D, E, x):
    return D * math.sin(C * math.atan(B * x - E * (B * x - math.atan(B * x))))


def _g(B, C, E, x, sh):
    w = lambda z: math.cos(C * math.atan(B * z - E * (B * z - math.atan(B * z))))  # noqa: E731
    return w(x + sh) / w(sh)


def _sgn(x):
    return (x > 0) - (x < 0)


def _reduced(c, alpha, kappa, version):
    """Fx, Fy at Fz = Fz0, gamma = 0, nominal pressure, unit scaling factors."""
    fz = c["FNOMIN"]
    kx = kappa + c["PHX1"]
    dx = c["PDX1"] * fz
    ex = min(c["PEX1"] * (1 - c["PEX4"] * _sgn(kx)), 1.0)
    bx = fz * c["PKX1"] / (c["PCX1"] * dx)
    fx0 = _mf(bx, c["PCX1"], dx, ex, kx) + fz * c["PVX1"]
    if version == "5.2":
        kya = c["PKY1"] * fz * math.sin(2 * math.atan(1 / c["PKY2"]))
    else:
        kya = c["PKY1"] * fz * math.sin(c["PKY4"] * math.atan(1 / c["PKY2"]))
    ay = alpha + c["PHY1"]
    dy = c["PDY1"] * fz
    ey = min(c["PEY1"] * (1 - c["PEY3"] * _sgn(ay)), 1.0)
    fy0 = _mf(kya / (c["PCY1"] * dy), c["PCY1"], dy, ey, ay) + fz * c["PVY1"]
    bxa = c["RBX1"] * math.cos(math.atan(c["RBX2"] * kappa))
    fx = fx0 * _g(bxa, c["RCX1"], min(c["REX1"], 1.0), alpha, c["RHX1"])
    byk = c["RBY1"] * math.cos(math.atan(c["RBY2"] * (alpha - c["RBY3"])))
    svyk = (c["PDY1"] * fz * c["RVY1"] * math.cos(math.atan(c["RVY4"] * alpha))
            * math.sin(c["RVY5"] * math.atan(c["RVY6"] * kappa)))
    fy = fy0 * _g(byk, c["RCY1"], min(c["REY1"], 1.0), kappa, c["RHY1"]) + svyk
    return fx, fy


@pytest.mark.parametrize("path", [VW, FSAE61])
def test_table_at_nominal_load_matches_the_reduced_equations(path):
    t = read_tir(path)
    c = t.coefficients()
    fz = c["FNOMIN"]
    a = np.array([p[0] for p in POINTS])
    k = np.array([p[1] for p in POINTS])
    fx, fy = mf.forces(t, fz, a, k)
    for i, (ai, ki) in enumerate(POINTS):
        ex, ey = _reduced(c, ai, ki, t.version)
        assert fx[i] == pytest.approx(ex, rel=1e-9, abs=1e-6), (ai, ki)
        assert fy[i] == pytest.approx(ey, rel=1e-9, abs=1e-6), (ai, ki)


def test_public_pac2002_file_without_fittyp():
    t = read_tir(VW)
    assert (t.version, t.fittyp) == ("5.2", 6)
    assert t.notes == ("line 41: FITTYP absent; PROPERTY_FILE_FORMAT = 'PAC2002' read as FITTYP 6 (MF 5.2)",)
    assert t.unknown == () and t.tyre_side == "LEFT"
    # Cornering stiffness closed form (MF 5.2) at loads around the rated 3800 N
    for fz in (1900.0, 3800.0, 7600.0):
        expected = -12.536 * 3800 * math.sin(2 * math.atan(fz / (1.3856 * 3800)))
        assert float(mf.cornering_stiffness(t, fz)) == pytest.approx(expected, rel=1e-12)
    # |Kya| peaks at Fz = PKY2 Fz0
    fz = np.linspace(1000, 9000, 8001)
    assert fz[np.argmax(np.abs(mf.cornering_stiffness(t, fz)))] == pytest.approx(1.3856 * 3800, abs=1.0)
    # relaxation lengths (PTX, PTY) at Fz0: sigma_k = PTX1 R0, sigma_a = PTY1 sin(2 atan(1/PTY2)) R0
    sk, sa = mf.relaxation_lengths(t, 3800.0)
    assert float(sk) == pytest.approx(1.9021 * 0.376, rel=1e-12)
    assert float(sa) == pytest.approx(1.8473 * math.sin(2 * math.atan(1 / 1.9465)) * 0.376, rel=1e-12)


def test_public_fittyp5_file_with_tables_and_a_vendor_section():
    t = read_tir(FED)
    assert (t.version, t.fittyp) == ("5.2", 5)
    assert t.unknown == ("line 22: section [GOODYEAR]", "line 54: [MODEL] FE_METHOD")
    assert t.get("GOODYEAR", "TEST_DEVICE") == "CALSPAN" and t.get("GOODYEAR", "TEST_NUMBER") == ""
    assert t.tables["DEFLECTION_LOAD_CURVE"][0] == "{pen        fz}" and len(t.tables["DEFLECTION_LOAD_CURVE"]) == 22
    assert len(t.tables["SHAPE"]) == 10 and len(t.tables["BOTTOMING_CURVE"]) == 4
    # PDY1 < 0 and PKY1 < 0 in this fit: the force still opposes the slip the ISO-W way
    fz = 21674.0
    assert float(mf.fy0(t, fz, 0.05)) < 0 and float(mf.fy0(t, fz, -0.05)) > 0
    # peak-to-peak of Fy0 = 2 |D| = 2 |PDY1| Fz at Fz0 (PEY1 < 1, PCY1 > 1: the peak is reached)
    a = np.linspace(-1.2, 1.2, 240001)
    fy = mf.fy0(t, fz, a)
    assert fy.max() - fy.min() == pytest.approx(2 * 0.73151 * fz, rel=1e-7)
    # RBY1 = RCY1 = 0: no combined-slip reduction of Fy in this file; Fx is reduced by side slip
    fx, fyc = mf.forces(t, fz, 0.08, -0.1)
    assert float(fyc) == pytest.approx(float(mf.fy0(t, fz, 0.08)), rel=1e-12)
    assert abs(float(fx)) < abs(float(mf.fx0(t, fz, -0.1)))


@pytest.mark.parametrize("path", [VW, FSAE61, DATA / "public" / "mfeval_MagicFormula61_excerpt.tir",
                                  DATA / "damperopt_fsae_13in_mf52.tir"])
def test_packed_lateral_force_is_fy0_in_vehicle_axes(path):
    """The 16-number form for compiled loops equals fy0 at gamma = kappa = 0, mirrored by side."""
    from numba import njit

    t = read_tir(path)
    a = np.linspace(-0.3, 0.3, 61)
    fz = np.linspace(0.0, 2.5 * t.nominal_load, 7)[:, None]
    compiled = njit(mf.lateral_packed)
    for side in (1.0, -1.0):
        c = mf.pack_lateral(t, side)
        expected = side * mf.fy0(t, fz, -side * a)  # vehicle alpha = -ISO-W alpha; other side mirrored
        np.testing.assert_allclose(mf.lateral_packed(c, a, fz), expected, rtol=1e-12, atol=1e-8)
        assert compiled(c, 0.05, float(t.nominal_load)) == pytest.approx(
            float(side * mf.fy0(t, t.nominal_load, -side * 0.05)), rel=1e-12)
        np.testing.assert_allclose(mf.lateral_packed_stiffness(c, fz[:, 0]),
                                   -mf.cornering_stiffness(t, fz[:, 0]), rtol=1e-12)
    # usual fits: a positive vehicle slip angle gives a positive (leftward) force on both sides
    for side in (1.0, -1.0):
        assert float(mf.lateral_packed(mf.pack_lateral(t, side), 0.1, t.nominal_load)) > 0
