"""A full-car member's result must not depend on the other members of its batch.

The optimiser memoises evaluations by parameter set, so the shared linear reference of
the full car is fixed by the corner alone (models.full_car.REFERENCE_DAMPING_RATIO); this
test runs one damper setting alone and inside a batch spanning 1000-8000 N s/m and
requires identical metrics. It also bounds the first-order error of the shared
reference against per-member references (exact for the linear part): 1.5 % of fz_dlc
at 2600 N s/m from the reference, 0.6 % near it (the module's stated orders at 1 ms).
"""

from pathlib import Path

import numpy as np
import pytest

import damperopt.models.handling as H
from damperopt.models.vehicle import load_vehicle

ROOT = Path(__file__).resolve().parents[2]
SPEC = {"kind": "straight_line", "speed": 20, "settle": 1.0, "duration": 6.0,
        "road": {"kind": "psd", "c": 2e-6, "w": 2, "length": 150, "seed": 3}}


def _vehicles(cs):
    base = load_vehicle(ROOT / "examples" / "ure05e_vehicle.yaml")
    out = []
    for c in cs:
        upd = {a: getattr(base, a).model_copy(update={"damper": getattr(base, a).damper.model_copy(update={"c": c})})
               for a in ("front", "rear")}
        out.append(base.model_copy(update=upd))
    return out


def test_member_alone_equals_member_in_batch():
    cs = np.linspace(1000, 8000, 8)
    spec = H.parse_handling_scenario(SPEC)
    batch = H.straight_line(_vehicles(cs), spec)
    alone = H.straight_line(_vehicles(cs[3:4]), spec)[0]
    for w in ("FL", "FR", "RL", "RR"):
        assert batch[3][w]["fz_dlc"] == pytest.approx(alone[w]["fz_dlc"], rel=1e-12)
        assert batch[3][w]["travel_peak"] == pytest.approx(alone[w]["travel_peak"], rel=1e-12)


def test_shared_reference_error_is_as_stated(monkeypatch):
    cs = np.array([1000.0, 3500.0])
    spec = H.parse_handling_scenario(SPEC)
    shared = H.straight_line(_vehicles(cs), spec)
    orig = H.full_car_from_vehicle
    monkeypatch.setattr(H, "full_car_from_vehicle", lambda v, s, *a, **k: orig(v, s, *a, **{**k, "common_reference": False}))
    own = H.straight_line(_vehicles(cs), spec)
    err = [abs(shared[i]["FL"]["fz_dlc"] / own[i]["FL"]["fz_dlc"] - 1) for i in range(2)]
    assert err[0] < 0.015 and err[1] < 0.006, err
