"""Click maps against the RT12e Öhlins TTX25 low-speed table (Kostrzewski 2021, sec. 4.2)."""

import numpy as np
import pytest

from damperopt.models.clicks import RT12E_OHLINS_TTX25_LOW_SPEED as RT12E, click_for, coefficient_at, nearest_click
from damperopt.models.damping import damping_ratio
from damperopt.errors import InputError


def test_listed_clicks_reproduce_table():
    np.testing.assert_allclose(coefficient_at(RT12E, RT12E["clicks"]), RT12E["coefficient"])


def test_interpolation_and_inverse():
    assert coefficient_at(RT12E, 12.5) == pytest.approx((1550 + 1050) / 2)
    assert click_for(RT12E, 1300.0) == pytest.approx(12.5)
    assert click_for(RT12E, coefficient_at(RT12E, 20.0)) == pytest.approx(20.0)


def test_nearest_click():
    assert nearest_click(RT12E, 2100.0) == (7, 2100.0)
    click, coef = nearest_click(RT12E, 1500.0)
    assert click == 10 and coef == 1550.0
    assert nearest_click(RT12E, 100.0)[0] == 25  # below the softest: the end click


def test_rt12e_zeta_columns_are_c_over_ccrit():
    """The thesis's zeta columns are c / C_crit with C_crit front 2160 and rear 2790 N s/m
    (its sprung-mass critical damping, Kostrzewski 2021). Its zetas are rounded and were read
    from linearised curves, so 12 % relative is the agreement the printed figures allow
    (click 25 front: 500 / 2160 = 0.23 against 0.25 printed)."""
    zeta_front = [2.8, 1.9, 1.1, 1.0, 0.7, 0.5, 0.28, 0.25]
    zeta_rear = [2.05, 1.4, 0.8, 0.73, 0.55, 0.35, 0.20, 0.18]
    c = np.array(RT12E["coefficient"])
    np.testing.assert_allclose(c / 2160, zeta_front, rtol=0.12)
    np.testing.assert_allclose(c / 2790, zeta_rear, rtol=0.12)
    # the same with the project's C_crit = 2 sqrt(k m): only C_crit matters
    assert damping_ratio(2100, 1.0, (2160 / 2) ** 2) == pytest.approx(2100 / 2160)


def test_out_of_range_click():
    with pytest.raises(InputError, match="click = 30.0: must be within 4..25"):
        coefficient_at(RT12E, 30.0)


# ---- windows in clicks --------------------------------------------------------------

from damperopt.models.clicks import window_in_clicks  # noqa: E402


@pytest.mark.parametrize("low, high", [(2615.4, 4433.0), (1000.0, 2200.0), (520.0, 1600.0), (2100.0, 2100.0)])
def test_window_in_clicks_against_the_maps_own_interpolation(low, high):
    """Every whole click of the map is listed exactly when its interpolated coefficient lies in
    the window; the continuous ends are the inverse interpolation and map back onto the window."""
    w = window_in_clicks(RT12E, low, high, recommended=float(np.sqrt(low * high)))
    for click in range(4, 26):
        inside = low - 1e-6 <= float(coefficient_at(RT12E, click)) <= high + 1e-6
        assert (click in w["clicks"]) == inside, click
    assert w["coefficients"] == [float(coefficient_at(RT12E, c)) for c in w["clicks"]]
    np.testing.assert_allclose(coefficient_at(RT12E, w["click_range"]), [high, low], rtol=1e-12)
    assert w["reachable"] == bool(w["clicks"])
    if w["reachable"]:
        assert w["recommended_click"] in w["clicks"]


def test_window_between_clicks_and_outside_the_map_is_unreachable():
    """3420 N s/m (the quarter-car optimum as a point) lies between click 5 (4000) and 6 (2350):
    no click reaches it, the nearest in log coefficient is 5; 7000-8000 is beyond click 4 (6000)."""
    w = window_in_clicks(RT12E, 3420.0, 3420.0)
    assert not w["reachable"] and w["clicks"] == [] and w["nearest_click"] == 5
    assert w["click_range"][0] == pytest.approx(float(click_for(RT12E, 3420.0)))
    assert "not reachable" in w["note"] and "between clicks" in w["note"]
    out = window_in_clicks(RT12E, 7000.0, 8000.0)
    assert not out["reachable"] and out["click_range"] is None and "outside the adjuster's range" in out["note"]
    with pytest.raises(InputError, match=r"window = \[3000.0, 2000.0\]"):
        window_in_clicks(RT12E, 3000.0, 2000.0)


def test_vehicle_click_maps_validated_by_name():
    from damperopt.models.vehicle import parse_vehicle
    import yaml
    from pathlib import Path

    doc = yaml.safe_load((Path(__file__).resolve().parents[2] / "examples" / "ure05e_vehicle.yaml").read_text())
    doc["front"]["click_maps"] = [RT12E]
    v = parse_vehicle(doc)
    assert v.front.click_maps[0].adjuster == "low_speed"
    doc["front"]["click_maps"] = [RT12E, RT12E]
    with pytest.raises(InputError, match="front.click_maps.*one map per adjuster"):
        parse_vehicle(doc)
    doc["front"]["click_maps"] = [{**RT12E, "adjuster": "bump"}]
    with pytest.raises(InputError, match=r"front.click_maps.0.adjuster"):
        parse_vehicle(doc)
