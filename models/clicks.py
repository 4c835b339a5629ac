"""Adjuster click maps: click -> damping coefficient, interpolation and nearest click.

A click map lists, for one adjuster (say low-speed compression), the coefficient
[N s/m] measured or linearised at some click positions. Öhlins counts clicks open
from fully closed, so the coefficient falls as the click number rises; either
direction is accepted as long as it is strictly monotone (so every coefficient in
range has one click).

References
----------
.. [1] Ł. Kostrzewski, MSc thesis, Wrocław 2021, sec. 4.2: Öhlins TTX25 MkII low-speed
   settings linearised between 20 and 100 mm/s (RT12e).
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
import pydantic
from pydantic import Field

from damperopt.errors import InputError
from damperopt.spec import Spec, parse

__all__ = ["ClickMap", "RT12E_OHLINS_TTX25_LOW_SPEED", "parse_click_map", "coefficient_at", "click_for",
           "nearest_click", "ADJUSTERS", "ADJUSTER_QUANTITY", "window_in_clicks"]

#: What each adjuster sets, as the window quantity it is read against: ``low_speed`` the
#: low-speed coefficient ``c`` of a linear or dual-rate damper, ``high_speed`` its ``c_high``,
#: the four-way names the dual-rate window's derived coefficients of the same name.
ADJUSTER_QUANTITY = {
    "low_speed": "c", "high_speed": "c_high",
    "low_speed_compression": "low_speed_compression", "low_speed_rebound": "low_speed_rebound",
    "high_speed_compression": "high_speed_compression", "high_speed_rebound": "high_speed_rebound",
}
ADJUSTERS = tuple(ADJUSTER_QUANTITY)


class ClickMap(Spec):
    """Coefficient per click of one adjuster.

    Attributes
    ----------
    adjuster : str
        Which adjuster: one of :data:`ADJUSTERS` (what it sets: :data:`ADJUSTER_QUANTITY`).
    clicks : list of float
        Click positions [-], strictly increasing.
    coefficient : list of float
        Coefficient at each click [N s/m], > 0 and strictly monotone.
    """

    adjuster: Literal["low_speed", "high_speed", "low_speed_compression", "low_speed_rebound",
                      "high_speed_compression", "high_speed_rebound"] = "low_speed"
    clicks: list[Annotated[float, Field(allow_inf_nan=False)]]
    coefficient: list[Annotated[float, Field(gt=0, allow_inf_nan=False)]]

    @pydantic.field_validator("clicks")
    @classmethod
    def _increasing(cls, c: list[float]) -> list[float]:
        if len(c) < 2:
            raise ValueError(f"needs at least 2 clicks, got {len(c)}")
        if np.any(np.diff(c) <= 0):
            raise ValueError("must be strictly increasing")
        return c

    @pydantic.model_validator(mode="after")
    def _monotone(self) -> "ClickMap":
        if len(self.coefficient) != len(self.clicks):
            raise ValueError(f"coefficient has {len(self.coefficient)} values but clicks has {len(self.clicks)}: "
                             "must be equal")
        d = np.diff(self.coefficient)
        if not (np.all(d > 0) or np.all(d < 0)):
            raise ValueError("coefficient values must be strictly monotone in the click number (one click per coefficient)")
        return self


#: RT12e, Öhlins TTX25 MkII, low-speed settings (Kostrzewski 2021, sec. 4.2), clicks open
#: from closed; coefficients converted from N/(mm/s) to N s/m.
RT12E_OHLINS_TTX25_LOW_SPEED = {
    "adjuster": "low_speed",
    "clicks": [4, 5, 6, 7, 10, 15, 24, 25],
    "coefficient": [6000.0, 4000.0, 2350.0, 2100.0, 1550.0, 1050.0, 580.0, 500.0],
}


def parse_click_map(data, where: str = "click_map") -> ClickMap:
    """Validate a click map mapping (InputError with dotted paths)."""
    return parse(ClickMap, data, where)


def _arrays(cmap: ClickMap):
    cmap = parse_click_map(cmap)
    return cmap, np.asarray(cmap.clicks, float), np.asarray(cmap.coefficient, float)


def coefficient_at(cmap: ClickMap | dict, click) -> np.ndarray:
    """Coefficient [N s/m] at click positions (linear between the listed clicks).

    Raises
    ------
    InputError
        For a click outside the map (no extrapolation of adjuster behaviour).
    """
    cmap, c, k = _arrays(cmap)
    click = np.asarray(click, float)
    if np.any(click < c[0]) or np.any(click > c[-1]):
        raise InputError(f"click = {click.tolist()}: must be within {c[0]:g}..{c[-1]:g} for adjuster "
                         f"{cmap.adjuster}", field="click")
    return np.interp(click, c, k)


def click_for(cmap: ClickMap | dict, coefficient) -> np.ndarray:
    """Continuous click position [-] giving ``coefficient`` [N s/m] (inverse interpolation)."""
    cmap, c, k = _arrays(cmap)
    target = np.asarray(coefficient, float)
    lo, hi = k.min(), k.max()
    if np.any(target < lo) or np.any(target > hi):
        raise InputError(f"coefficient = {target.tolist()}: must be within {lo:g}..{hi:g} N s/m for adjuster "
                         f"{cmap.adjuster}", field="coefficient")
    order = np.argsort(k)
    return np.interp(target, k[order], c[order])


def nearest_click(cmap: ClickMap | dict, coefficient: float) -> tuple[int, float]:
    """Integer click whose (interpolated) coefficient is nearest to a target.

    Parameters
    ----------
    cmap : ClickMap or mapping
    coefficient : float
        Target coefficient [N s/m]; outside the map the end click is returned.

    Returns
    -------
    click : int
    coefficient : float
        Its coefficient [N s/m].

    Notes
    -----
    Nearness is measured in log(coefficient): a click step changes damping by
    roughly a constant ratio, and a damping ratio 10 % off is as bad at 500 as at
    5000 N s/m.
    """
    cmap, c, k = _arrays(cmap)
    if not coefficient > 0:
        raise InputError(f"coefficient = {coefficient!r}: must be > 0 [N s/m]", field="coefficient")
    whole = np.arange(np.ceil(c[0]), np.floor(c[-1]) + 1)
    values = np.interp(whole, c, k)
    i = int(np.argmin(np.abs(np.log(values) - np.log(coefficient))))
    return int(whole[i]), float(values[i])


def window_in_clicks(cmap: ClickMap | dict, low: float, high: float, recommended: float | None = None) -> dict:
    """A coefficient window [N s/m] in clicks of one adjuster.

    Parameters
    ----------
    cmap : ClickMap or mapping
    low, high : float
        The window of the coefficient the adjuster sets [N s/m], ``low <= high``.
    recommended : float, optional
        The recommended coefficient [N s/m].

    Returns
    -------
    dict
        ``adjuster``; ``window`` [low, high] [N s/m]; ``map_range`` the coefficients the
        adjuster spans [N s/m]; ``click_range`` the continuous click positions of the
        window's ends, clipped to the map, in increasing click order (None when the
        window misses the map); ``clicks`` the whole clicks whose coefficient (the map's
        own linear interpolation) lies inside the window, with their ``coefficients``;
        ``reachable`` whether any click lies inside; ``recommended_click`` the click
        inside the window nearest to the recommendation (in log coefficient; None when
        unreachable) and ``nearest_click`` the nearest click overall with its
        coefficient; ``note`` a sentence for the sheet.
    """
    cmap, c, k = _arrays(cmap)
    if not (np.isfinite(low) and np.isfinite(high) and 0 < low <= high):
        raise InputError(f"window = [{low!r}, {high!r}]: must be 0 < low <= high [N s/m]", field="window")
    whole = np.arange(np.ceil(c[0]), np.floor(c[-1]) + 1)
    values = np.interp(whole, c, k)
    tol = 1e-9 * high
    inside = (values >= low - tol) & (values <= high + tol)
    kmin, kmax = float(k.min()), float(k.max())
    lo_c, hi_c = max(low, kmin), min(high, kmax)
    click_range = None
    if lo_c <= hi_c:
        ends = sorted(float(x) for x in click_for(cmap, [lo_c, hi_c]))
        click_range = [ends[0], ends[1]]
    target = recommended if recommended is not None else float(np.sqrt(low * high))
    out = {"adjuster": cmap.adjuster, "window": [float(low), float(high)], "map_range": [kmin, kmax],
           "click_range": click_range, "clicks": [int(x) for x in whole[inside]],
           "coefficients": [float(x) for x in values[inside]], "reachable": bool(inside.any())}
    near, near_c = nearest_click(cmap, target)
    out["nearest_click"], out["nearest_coefficient"] = near, near_c
    if inside.any():
        j = int(np.argmin(np.abs(np.log(values[inside]) - np.log(target))))
        out["recommended_click"] = int(whole[inside][j])
        span = (f"click {out['clicks'][0]} is inside" if len(out["clicks"]) == 1
                else f"clicks {out['clicks'][0]}..{out['clicks'][-1]} are inside")
        out["note"] = f"{span}; set click {out['recommended_click']} ({values[inside][j]:.0f} N s/m)"
    else:
        out["recommended_click"] = None
        if click_range is None:
            out["note"] = (f"not reachable: the window {low:.0f}..{high:.0f} N s/m lies outside the adjuster's "
                           f"range {kmin:.0f}..{kmax:.0f} N s/m; the nearest end click is {near} ({near_c:.0f} N s/m)")
        else:
            out["note"] = (f"not reachable: the window {low:.0f}..{high:.0f} N s/m falls between clicks "
                           f"(positions {click_range[0]:.2f}..{click_range[1]:.2f}); the nearest click is {near} "
                           f"({near_c:.0f} N s/m)")
    return out
