"""Road specifications, their generation into two-track profiles, and CSV I/O.

A road is a pair of profiles in space, ``z_left(x)`` and ``z_right(x)`` [m], sampled
every ``dx`` [m]. Kinds: ``iso8608`` (a class A-H or an explicit ``gd_n0``), ``psd``
(S(n) = c n^-w, the URE05e form), ``flat`` and ``csv`` (measured profiles). Discrete
events are superposed on any kind.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Literal, Self

import numpy as np
import pandas as pd
from pydantic import Field, model_validator

from damperopt.roads.coherence import isotropic_coherency
from damperopt.errors import InputError
from damperopt.roads.events import Event, apply_events
from damperopt.roads.iso8608 import CLASSES, c_to_gd_n0, class_gd_n0
from damperopt.spec import Spec, parse
from damperopt.roads.synthesis import synthesize_two_tracks

__all__ = [
    "IsoRoad", "PsdRoad", "FlatRoad", "CsvRoad", "RoadSpec", "Road",
    "parse_road", "generate", "read_csv", "read_csv_text", "write_csv", "ROAD_KINDS",
]

ISO_BAND = (0.011, 2.83)
"""Default synthesised band [cycles/m]: the ISO 8608 range (wavelengths 0.35-90 m)."""


class _Base(Spec):
    length: float = Field(1000.0, gt=0, description="[m] road length")
    dx: float = Field(0.05, gt=0, description="[m] sample spacing")
    events: tuple[Event, ...] = ()


class _Random(_Base):
    band: tuple[float, float] = ISO_BAND
    seed: int = Field(1, ge=0)
    tracks: Literal["identical", "independent", "correlated"] = "correlated"
    track_width: float = Field(1.2, gt=0, description="[m] distance between the wheel tracks")

    @model_validator(mode="after")
    def _check_band(self) -> Self:
        lo, hi = self.band
        if not lo > 0:
            raise ValueError(f"band = [{lo}, {hi}]: the lower bound must be > 0 cycles/m")
        if not lo < hi:
            raise ValueError(f"band = [{lo}, {hi}]: the lower bound must be below the upper bound")
        if self.dx > 1.0 / (2.0 * hi) * (1 + 1e-12):
            raise ValueError(
                f"dx = {self.dx}: too coarse for the band's upper bound {hi} cycles/m; "
                f"must be at most 1/(2*{hi}) = {1.0 / (2.0 * hi):.6g} m"
            )
        if self.length < 2 * self.dx:
            raise ValueError(f"length = {self.length}: must be at least 2*dx = {2 * self.dx} m")
        return self


class IsoRoad(_Random):
    """ISO 8608 road: ``class`` (A-H, its geometric-mean Gd(n0)) or an explicit ``gd_n0`` [m^3]."""

    model_config = {"populate_by_name": True}
    kind: Literal["iso8608"]
    road_class: str | None = Field(None, alias="class")
    gd_n0: float | None = Field(None, gt=0, description="[m^3] Gd at n0 = 0.1 cycles/m")
    waviness: float = Field(2.0, gt=0, le=5)

    @model_validator(mode="after")
    def _class_or_gd(self) -> Self:
        if (self.road_class is None) == (self.gd_n0 is None):
            raise ValueError("class / gd_n0: give exactly one of class (A-H) and gd_n0 [m^3]")
        if self.road_class is not None:
            if str(self.road_class).upper() not in CLASSES:
                raise ValueError(
                    f"class = {self.road_class!r}: unknown ISO 8608 class; allowed: {', '.join(CLASSES)}"
                )
        return self

    def target(self) -> tuple[float, float]:
        """(Gd(n0) [m^3], w [-]) of the target PSD."""
        if self.gd_n0 is not None:
            return float(self.gd_n0), float(self.waviness)
        assert self.road_class is not None  # the validator asks for exactly one of class and gd_n0
        return float(class_gd_n0(self.road_class)), float(self.waviness)


class PsdRoad(_Random):
    """Road with S(n) = c n^-w [m^3], n in cycles/m (the URE05e study: c = 2e-6 m, w = 2)."""

    kind: Literal["psd"]
    c: float = Field(gt=0, description="[m^(3-w)] PSD coefficient")
    w: float = Field(2.0, gt=0, le=5)

    def target(self) -> tuple[float, float]:
        return c_to_gd_n0(self.c, self.w), float(self.w)


class FlatRoad(_Base):
    """A perfectly even road (z = 0), plus any events."""

    kind: Literal["flat"]


class CsvRoad(Spec):
    """Measured profiles, CSV with columns ``x_m, z_left_m, z_right_m``: a file ``path``
    (read by the command line, relative to the document naming it) or its ``content``
    (the CSV text: what a request to the service carries; no server file is ever read for it)."""

    kind: Literal["csv"]
    path: str | None = None
    content: str | None = Field(None, min_length=1, description="the CSV text (x_m, z_left_m, z_right_m)")
    events: tuple[Event, ...] = ()

    @model_validator(mode="after")
    def _path_or_content(self) -> Self:
        if (self.path is None) == (self.content is None):
            raise ValueError("path / content: give exactly one of path (a CSV file, command line only) and "
                             "content (the CSV text)")
        return self


RoadSpec = IsoRoad | PsdRoad | FlatRoad | CsvRoad
ROAD_KINDS: dict[str, type[IsoRoad] | type[PsdRoad] | type[FlatRoad] | type[CsvRoad]] = {
    "iso8608": IsoRoad, "psd": PsdRoad, "flat": FlatRoad, "csv": CsvRoad,
}


@dataclass(frozen=True)
class Road:
    """Two-track road profile.

    Attributes
    ----------
    x : numpy.ndarray
        Distance along the road [m], uniform spacing ``dx``.
    z_left, z_right : numpy.ndarray
        Profile heights of the left and right wheel tracks [m].
    dx : float
        Sample spacing [m].
    band : (float, float) or None
        Synthesised band [cycles/m] for random roads.
    target : (float, float) or None
        (Gd(n0) [m^3], w [-]) of the target PSD for random roads.
    coherency : str or None
        Track model of a random road (``identical``, ``independent``, ``correlated``).
    track_width : float or None
        Track separation used for the coherence [m].
    """

    x: np.ndarray
    z_left: np.ndarray
    z_right: np.ndarray
    dx: float
    band: tuple[float, float] | None = None
    target: tuple[float, float] | None = None
    coherency: str | None = None
    track_width: float | None = None
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def length(self) -> float:
        """Length covered by the samples [m]."""
        return float(self.x[-1] - self.x[0])


def parse_road(data: Any, where: str = "road") -> RoadSpec:
    """Validate a road mapping into its spec class, dispatching on ``kind``.

    Raises
    ------
    InputError
        Unknown kind (the message lists the known ones), unknown keys, values out of range.
    """
    if isinstance(data, (IsoRoad, PsdRoad, FlatRoad, CsvRoad)):
        return data
    if not isinstance(data, dict):
        raise InputError(f"{where}: expected a mapping, got {type(data).__name__}", field=where)
    kind = data.get("kind")
    if kind not in ROAD_KINDS:
        raise InputError(
            f"{where}.kind = {kind!r}: unknown road kind; allowed: {', '.join(ROAD_KINDS)}",
            field=f"{where}.kind",
        )
    return parse(ROAD_KINDS[kind], data, where)


def _coherency_fn(spec: IsoRoad | PsdRoad, waviness: float) -> Callable[[np.ndarray], np.ndarray]:
    if spec.tracks == "identical":
        return lambda n: np.ones_like(n)
    if spec.tracks == "independent":
        return lambda n: np.zeros_like(n)
    return lambda n: isotropic_coherency(n, spec.track_width, waviness)


def generate(spec: RoadSpec | dict[str, Any], base_dir: str | Path | None = None) -> Road:
    """Generate the two-track profile a road spec describes.

    Parameters
    ----------
    spec : RoadSpec or dict
        The road; a dict is parsed with :func:`parse_road`.
    base_dir : path, optional
        Folder that a ``csv`` road's relative ``path`` is resolved against.

    Returns
    -------
    Road
        Deterministic for a given spec (the seed fixes the phases).
    """
    spec = parse_road(spec)
    if isinstance(spec, CsvRoad):
        if spec.content is not None:
            road = read_csv_text(spec.content)
            meta = {"kind": "csv"}
        else:
            assert spec.path is not None  # the validator asks for exactly one of path and content
            p = Path(spec.path)
            if base_dir is not None and not p.is_absolute():
                p = Path(base_dir) / p
            road = read_csv(p)
            meta = {"kind": "csv", "path": str(p)}
        zl, zr = apply_events(road.x, road.z_left, road.z_right, spec.events)
        return Road(road.x, zl, zr, road.dx, meta=meta)
    n = int(np.floor(spec.length / spec.dx + 1e-9))
    x = np.arange(n + 1) * spec.dx
    if isinstance(spec, FlatRoad):
        zl, zr = apply_events(x, np.zeros_like(x), np.zeros_like(x), spec.events)
        return Road(x, zl, zr, spec.dx, meta={"kind": "flat"})
    gd_n0, w = spec.target()
    left, right = synthesize_two_tracks(n, spec.dx, spec.band, gd_n0, w, _coherency_fn(spec, w), spec.seed)
    # n periodic samples; close the period so x runs 0..n*dx inclusive.
    left = np.append(left, left[0])
    right = np.append(right, right[0])
    zl, zr = apply_events(x, left, right, spec.events)
    return Road(
        x, zl, zr, spec.dx, band=(spec.band[0], spec.band[1]), target=(gd_n0, w), coherency=spec.tracks,
        track_width=spec.track_width, meta={"kind": spec.kind, "seed": spec.seed},
    )


CSV_COLUMNS = ("x_m", "z_left_m", "z_right_m")


def read_csv(path: str | Path) -> Road:
    """Read a measured two-track profile (columns ``x_m, z_left_m, z_right_m``, uniform x).

    Raises
    ------
    InputError
        Missing file or columns, non-numeric or non-finite values, x not strictly
        increasing with uniform spacing, fewer than 2 rows.
    """
    p = Path(path)
    if not p.is_file():
        raise InputError(f"road.path = {str(p)!r}: file not found", field="road.path")
    road = _read_frame(p, str(p))
    return Road(road.x, road.z_left, road.z_right, road.dx, meta={"kind": "csv", "path": str(p)})


def read_csv_text(text: str, where: str = "road.content") -> Road:
    """A measured two-track profile from its CSV text (as :func:`read_csv`; errors name ``where``)."""
    import io

    return _read_frame(io.StringIO(text), where)


def _read_frame(source: Any, label: str) -> Road:
    try:
        df = pd.read_csv(source)
    except Exception as exc:  # noqa: BLE001 - pandas raises many types for bad files
        raise InputError(f"{label}: cannot be read as CSV: {exc}") from None
    missing = [c for c in CSV_COLUMNS if c not in df.columns]
    if missing:
        raise InputError(f"{label}: missing column(s) {', '.join(missing)}; a road CSV needs {', '.join(CSV_COLUMNS)}")
    try:
        arr = df[list(CSV_COLUMNS)].to_numpy(dtype=float)
    except ValueError:
        raise InputError(f"{label}: columns {', '.join(CSV_COLUMNS)} must be numeric") from None
    if len(arr) < 2:
        raise InputError(f"{label}: needs at least 2 rows, has {len(arr)}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{label}: contains non-finite values (NaN or inf)")
    x = arr[:, 0]
    d = np.diff(x)
    dx = float(np.mean(d))
    if not np.all(d > 0) or np.max(np.abs(d - dx)) > 1e-6 * max(dx, 1e-12) + 1e-9:
        raise InputError(f"{label}: x_m must increase with uniform spacing (found steps {d.min():.6g} to "
                         f"{d.max():.6g} m)")
    return Road(x - x[0], arr[:, 1], arr[:, 2], dx, meta={"kind": "csv"})


def write_csv(road: Road, path: str | Path) -> None:
    """Write a road as CSV with columns ``x_m, z_left_m, z_right_m`` (readable by :func:`read_csv`)."""
    df = pd.DataFrame({"x_m": road.x, "z_left_m": road.z_left, "z_right_m": road.z_right})
    df.to_csv(path, index=False, float_format="%.9e")
