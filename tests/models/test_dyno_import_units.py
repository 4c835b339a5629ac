"""Flexible dyno import: header spellings, units in headers, separators, decimal commas,
and the unit slip a team makes (mm/s under an m/s header) caught with its hint.

Reference: the same synthetic dual-rate peak points written in SI; every other
spelling of the file must read back to the same SI numbers (exact unit factors:
1 in = 0.0254 m, 1 lbf = 4.4482216152605 N, 1 kgf = 9.80665 N).
"""

from __future__ import annotations

import numpy as np
import pytest

from damperopt.errors import InputError
from damperopt.models.dyno import read_dyno

V = np.array([-0.3, -0.1, -0.05, -0.02, 0.02, 0.05, 0.1, 0.3])  # [m/s]
F = np.array([-520.0, -300.0, -170.0, -80.0, 90.0, 160.0, 230.0, 480.0])  # [N]
LBF = 4.4482216152605
KGF = 9.80665


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def _rows(v, f, sep=",", dec="."):
    return "\n".join(f"{a:.6f}{sep}{b:.6f}".replace(".", dec) if dec != "." else f"{a:.6f}{sep}{b:.6f}"
                     for a, b in zip(v, f))


CASES = [
    ("si suffix", "velocity_m_s,force_N", V, F, ",", "."),
    ("mm/s suffix", "velocity_mm_s,force_N", V * 1000, F, ",", "."),
    ("in/s and lbf in brackets", "Velocity (in/s),Force (lbf)", V / 0.0254, F / LBF, ",", "."),
    ("square brackets, kgf", "Velocity [m/s],Force [kgf]", V, F / KGF, ",", "."),
    ("semicolon, decimal comma", "Velocity (mm/s);Force (N)", V * 1000, F, ";", ","),
    ("tab separated", "velocity\tforce", V, F, "\t", "."),
    ("peak spellings", "Peak Velocity (m/s),Peak Force (kN)", V, F / 1000, ",", "."),
]


@pytest.mark.parametrize("label,header,v,f,sep,dec", CASES, ids=[c[0] for c in CASES])
def test_every_spelling_reads_the_same_si_points(tmp_path, label, header, v, f, sep, dec):
    p = _write(tmp_path, "d.csv", header + "\n" + _rows(v, f, sep, dec) + "\n")
    data = read_dyno(p)
    np.testing.assert_allclose(data.velocity, V, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(data.force, F, rtol=1e-6, atol=1e-6)


def test_raw_loops_in_mm_and_ms(tmp_path):
    t = np.linspace(0.0, 4.0, 4001)
    x = 0.02 * np.sin(2 * np.pi * 1.0 * t)  # [m]
    force = 3000.0 * np.gradient(x, t)
    si = _write(tmp_path, "si.csv", "time_s,displacement_m,force_N\n" +
                "\n".join(f"{a},{b},{c}" for a, b, c in zip(t, x, force)))
    mm = _write(tmp_path, "mm.csv", "Time (ms),Displacement (mm),Force (N)\n" +
                "\n".join(f"{a * 1000},{b * 1000},{c}" for a, b, c in zip(t, x, force)))
    a, b = read_dyno(si), read_dyno(mm)
    np.testing.assert_allclose(b.velocity, a.velocity, rtol=1e-9)
    np.testing.assert_allclose(b.force, a.force, rtol=1e-9)


def test_mm_per_s_under_an_si_header_is_caught_with_the_hint(tmp_path):
    p = _write(tmp_path, "slip.csv", "velocity_m_s,force_N\n" + _rows(V * 1000, F) + "\n")
    with pytest.raises(InputError, match=r"velocity_m_s.*300 m/s.*did you mean mm/s\? 300 mm/s = 0.3 m/s"):
        read_dyno(p)
    data = read_dyno(p, allow_implausible=True)  # the explicit override for an unusual rig
    assert data.velocity.max() == pytest.approx(300.0)


def test_mm_under_an_si_displacement_header_is_caught(tmp_path):
    t = np.linspace(0.0, 4.0, 801)
    x = 20.0 * np.sin(2 * np.pi * t)  # mm written as m
    p = _write(tmp_path, "x.csv", "time_s,displacement_m,force_N\n" +
               "\n".join(f"{a},{b},{1.0}" for a, b in zip(t, x)))
    with pytest.raises(InputError, match=r"displacement_m.*did you mean mm\?"):
        read_dyno(p)


@pytest.mark.parametrize("header,match", [
    ("Velocity (furlong/fortnight),Force (N)", None),
    ("Velocity (N),Force (N)", r"not a unit of velocity"),
    ("Velocity (m/s),Force (m)", r"not a unit of force"),
    ("Velocity (bogons),Force (N)", r"unknown unit 'bogons'"),
])
def test_wrong_units_are_named(tmp_path, header, match):
    p = _write(tmp_path, "u.csv", header + "\n" + _rows(V, F) + "\n")
    if match is None:  # a real (if silly) velocity unit converts; the magnitude check then decides
        data = read_dyno(p, allow_implausible=True)
        assert data.velocity.size == V.size
        return
    with pytest.raises(InputError, match=match):
        read_dyno(p)
