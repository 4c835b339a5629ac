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

from typing import Annotated

import numpy as np
import pydantic
from pydantic import Field

from damperopt.errors import InputError
from damperopt.spec import Spec, parse

__all__ = ["ClickMap", "RT12E_OHLINS_TTX25_LOW_SPEED", "parse_click_map", "coefficient_at", "click_for",
           "nearest_click"]


class ClickMap(Spec):
    """Coefficient per click of one adjuster.

    Attributes
    ----------
    adjuster : str
        Which adjuster (``low_speed_compression``, ...).
    clicks : list of float
        Click positions [-], strictly increasing.
    coefficient : list of float
        Coefficient at each click [N s/m], > 0 and strictly monotone.
    """

    adjuster: str = "low_speed"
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
