"""The Magic Formula against MFeval's force equations at tables of (Fz, alpha, kappa, gamma, p).

Reference values: tests/data/tyres/mfeval/*.csv, computed by MFeval 4.0's own force routines
(``Solver.calculateBasic``, ``calculateFx0``, ``calculateFy0``, ``calculateFx``, ``calculateFy``
of M. Furlan's MFeval, BSD licence; its turn-slip, low-speed and limit-check branches,
which mode 211 does not execute, left out) run in GNU Octave 7.3 on the coefficients of each
property file (procedure: tests/data/tyres/README.md). 360 points per file (720 for the
MF 6.1 files, at two pressures): loads 0.25-1.7 Fz0, slip angles -0.15..0.25 rad, slip
ratios -0.25..0.08, camber -0.05..0.03 rad.

Tolerance: 0.5 % of the force, or of 0.2 Fz where the force is smaller (issue 12's figure);
the measured agreement is about 1e-12 relative (docs/tyres.md), i.e. the same equations.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from damperopt.models import magic_formula as mf
from damperopt.models.tir import read_tir

DATA = Path(__file__).resolve().parents[1] / "data" / "tyres"
CASES = [
    ("public/mfeval_MagicFormula61_excerpt.tir", "mfeval_MagicFormula61_excerpt.csv", "6.1"),
    ("public/chrono_vw_microbus_mf_185_80R14.tir", "mfeval_chrono_vw_microbus_mf_185_80R14.csv", "5.2"),
    ("damperopt_fsae_10in_mf61.tir", "mfeval_damperopt_fsae_10in_mf61.csv", "6.1"),
    ("damperopt_fsae_13in_mf52.tir", "mfeval_damperopt_fsae_13in_mf52.csv", "5.2"),
]


@pytest.mark.parametrize("tir,csv,version", CASES)
def test_forces_match_mfeval(tir, csv, version):
    t = read_tir(DATA / tir)
    assert t.version == version
    d = np.genfromtxt(DATA / "mfeval" / csv, delimiter=",", names=True)
    assert d.size >= 360
    p = d["pressure_Pa"] if version == "6.1" else None
    fz, a, k, g = d["fz_N"], d["alpha_rad"], d["kappa"], d["gamma_rad"]
    got = {
        "fx0_N": mf.fx0(t, fz, k, g, p),
        "fy0_N": mf.fy0(t, fz, a, g, p),
        "kya_N_per_rad": mf.cornering_stiffness(t, fz, g, p),
        "kxk_N": mf.slip_stiffness(t, fz, p),
    }
    got["fx_N"], got["fy_N"] = mf.forces(t, fz, a, k, g, p)
    for name, value in got.items():
        ref = d[name]
        # forces: relative to the force, or to 0.2 Fz where the force is smaller (near its zero crossing)
        scale = np.abs(ref) if name in ("kya_N_per_rad", "kxk_N") else np.maximum(np.abs(ref), 0.2 * fz)
        err = np.abs(value - ref) / scale
        assert err.max() < 5e-3, (name, float(err.max()))
        assert err.max() < 1e-9, (name, float(err.max()))  # in fact: the same equations, round-off only
