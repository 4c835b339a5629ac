"""The result of an optimisation job: the schema of ``result.json``.

:class:`JobResult` IS the document :func:`damperopt.optimizer.run.run_job` writes
to ``result.json`` and returns (as plain JSON types), the body the service's
result route answers with, and the JSON Schema published as
``docs/result.schema.json``::

    python -m damperopt.optimizer.result --schema > docs/result.schema.json

Numbers that are measured (objectives, metrics, constraint figures) may be
``null``: a NaN or an infinity (a settling time never reached, a zero baseline)
is written as ``null``, never as a non-JSON token. Set-points (optimum values,
intervals, window ends, revalving forces) are always finite numbers.

Units: damper coefficients [N s/m] at the damper shaft, ``e_d`` [-], knees
[m/s], damper forces [N], velocities [m/s], times [s], lengths [m].
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Annotated, Any, Literal

import pydantic
from pydantic import BeforeValidator, ConfigDict, Field

from damperopt.jsonio import finite, write_json_atomic

__all__ = ["JobResult", "SearchInfo", "Baseline", "ScenarioResult", "ConstraintResult", "AxleWindowResult",
           "LimitResult", "LimitAt", "AtBound", "SEARCH_BOUND",
           "Revalving", "RevalvingAxle", "RevalvingRow", "Measured", "write_result", "result_schema",
           "WINDOW_QUANTITIES", "SCHEMA_ID"]

SCHEMA_ID = "https://damperopt.invalid/result.schema.json"


def _nonfinite_to_none(v: Any) -> Any:
    try:
        return None if isinstance(v, (int, float)) and not isinstance(v, bool) and not math.isfinite(v) else v
    except TypeError:  # pragma: no cover - not a number: let pydantic report it
        return v


#: A measured number [its quantity's unit]; ``null`` where it is not finite.
Measured = Annotated[float | None, BeforeValidator(_nonfinite_to_none)]
#: A finite number (a set-point).
Finite = Annotated[float, Field(allow_inf_nan=False)]
#: ``[low, high]`` of a quantity, low <= high.
Range = tuple[Finite, Finite]
Axle = Literal["front", "rear"]

#: Quantities a window may give as ``[low, high]``: the searched parameters of every damper
#: model (optimizer.jobs.SEARCH_PARAMETERS) and the dual-rate coefficients derived from them.
WINDOW_QUANTITIES = ("c", "e_d", "knee", "c_high", "progressivity", "low_speed_compression", "low_speed_rebound",
                     "high_speed_compression", "high_speed_rebound", "knee_compression", "knee_rebound")


class _Doc(pydantic.BaseModel):
    """A frozen part of the result document that rejects unknown keys."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class SearchInfo(_Doc):
    """How the search of one problem (``front``, ``rear`` or ``front+rear``) went."""

    method: str = Field(description="search method (grid, scipy, surrogate, casadi)")
    message: str = Field(description="the method's own account of how it ended")
    evaluations: int = Field(ge=0, description="parameter sets simulated for this problem")
    gradient_evaluations: int | None = Field(None, ge=0, description="gradient evaluations (casadi), else null")


class Baseline(_Doc):
    """The vehicle file's own dampers on the objective scenarios."""

    objective: Measured = Field(description="weighted objective [-]")
    per_scenario: dict[str, Measured] = Field(description="objective per objective scenario, by name")


class ScenarioResult(_Doc):
    """One objective scenario: its own optimum, objective, metrics and intervals."""

    name: str
    weight: float = Field(ge=0, description="its share of the weighted objective (weights need not sum to 1)")
    metric: str = Field("fz_dlc", description="its objective: this metric's mean over the searched wheels")
    normaliser: Measured = Field(None, exclude_if=lambda v: v is None,
                                 description="what its term is divided by in the weighted objective: its objective "
                                             "with the file's dampers (when the job normalises)")
    optimum: dict[Axle, dict[str, Finite]] = Field(description="this scenario's optimum: axle -> parameter -> value")
    objective: Measured = Field(description="the scenario's objective at its optimum")
    baseline_objective: Measured = Field(description="the scenario's objective with the file's dampers")
    metrics: dict[str, dict[str, Measured]] = Field(
        description="ride metrics at the scenario's optimum: metric -> wheel (front/rear or FL, FR, RL, RR) -> value")
    intervals: dict[Axle, dict[str, Range]] = Field(
        description="axle -> parameter -> [low, high] within (1 + window.tolerance) of the scenario's optimum, "
                    "the other parameters at that optimum")


class ConstraintResult(_Doc):
    """A constraint scenario at the recommended setting."""

    feasible: bool
    violated: str | None = Field(description="the worst violated limit, null when feasible")
    yaw_overshoot: Measured = Field(None, exclude_if=lambda v: v is None,
                                    description="step steer: yaw-rate overshoot [-]")
    yaw_response_time: Measured = Field(None, exclude_if=lambda v: v is None,
                                        description="step steer: yaw-rate response time [s]")
    ay_overshoot: Measured = Field(None, exclude_if=lambda v: v is None,
                                   description="step steer: lateral-acceleration overshoot [-]")
    travel_peak: dict[str, Measured] | None = Field(None, exclude_if=lambda v: v is None,
                                                    description="peak damper travel per wheel [m]")


#: What ``bound_by`` names for a window edge that sits on its search bound.
SEARCH_BOUND = "search_bound"


class LimitAt(_Doc):
    """A limit at one setting."""

    value: Measured = Field(description="the limited quantity (the wheel nearest its limit) in its unit")
    bound: Measured = Field(description="the limit there (a stroke differs per axle) in the same unit")
    margin: Measured = Field(description="normalised distance inside the limit (-excess): > 0 satisfied, "
                                         "< 0 violated [-]")
    axle: Axle | None = Field(None, exclude_if=lambda v: v is None,
                              description="the axle whose window corner this is (the others at the recommendation)")
    setting: dict[str, Finite] | None = Field(None, exclude_if=lambda v: v is None,
                                              description="the corner: parameter -> value")


class LimitResult(_Doc):
    """One limit of the job (a metric constraint, a step-steer limit, travel, lift-off, sliding)."""

    label: str = Field(description="how violated and bound_by name it")
    scenario: str
    metric: str
    sense: Literal["max", "min"] = Field(description="the side of the worst term at the recommendation")
    recommendation: LimitAt
    corners: list[LimitAt] = Field(description="at each corner of each searched axle's window")
    worst_margin: Measured = Field(description="the smallest margin over the recommendation and the corners [-]")
    active: bool = Field(description="it cuts a window edge, or the recommendation is within 1 % of it")
    binding: bool = Field(description="violated at some point the search evaluated; false: it never binds "
                                      "anywhere in the search box (of the points evaluated)")
    bounds: list[str] = Field(description="window edges it sets, as 'axle.parameter low|high'")
    note: str | None = Field(None, exclude_if=lambda v: v is None)


class AtBound(_Doc):
    """A searched parameter whose optimum or window edge sits on a search bound."""

    axle: Axle
    parameter: str
    side: Literal["low", "high"]
    search_bound: Finite = Field(description="the bound's value")
    what: list[str] = Field(description="what sits there: 'optimum', 'window low', 'window high', "
                                        "'scenario <name>' (a scenario's own optimum)")


class AxleWindowResult(pydantic.BaseModel):
    """The adjustment window of one axle.

    Besides the fields below, each key of :data:`WINDOW_QUANTITIES` the window gives
    is ``[low, high]``: the searched parameters, and for a dual-rate damper the
    low- and high-speed compression and rebound coefficients of its corners.
    """

    model_config = ConfigDict(extra="allow", frozen=True,
                              json_schema_extra={"propertyNames": {"enum": [
                                  *WINDOW_QUANTITIES, "damping_ratio", "critical_damping", "bound_by"]}})
    __pydantic_extra__: dict[str, Range]

    damping_ratio: dict[str, Range] | None = Field(None, exclude_if=lambda v: v is None,
                                                   description="physical (wheel) damping ratios: coefficient "
                                                               "ranges over the physical C_crit [-]")
    critical_damping: Finite = Field(gt=0, description="physical critical damping of the corner as a coefficient "
                                                       "at the damper, 2 MR sqrt(k m_s) [N s/m]")
    bound_by: dict[str, tuple[str, str]] = Field(
        description="parameter -> [what sets the low end, what sets the high end]: the objective scenario whose "
                    "optimum it is, the limit that cuts it (a LimitResult label), or 'search_bound'")

    @pydantic.model_validator(mode="after")
    def _known_quantities(self):
        unknown = sorted(set(self.__pydantic_extra__ or {}) - set(WINDOW_QUANTITIES))
        if unknown:
            raise ValueError(f"windows: unknown quantities {unknown}; allowed: {', '.join(WINDOW_QUANTITIES)}")
        return self

    @property
    def ranges(self) -> dict[str, tuple[float, float]]:
        """The window's quantities as name -> (low, high)."""
        return dict(self.__pydantic_extra__ or {})


class RevalvingHeader(_Doc):
    job: str
    spec_hash: str = Field(pattern=r"^[0-9a-f]{64}$")
    vehicle: str
    version: str


class RevalvingAxleHeader(_Doc):
    damper_model: str
    current_damper_model: str
    force_unit: str
    velocity_unit: str
    motion_ratio: Finite = Field(gt=0, description="wheel travel / damper travel [-]")
    critical_damping_N_s_m: Finite = Field(description="physical critical damping at the damper, 2 MR sqrt(k m_s)")
    critical_damping_ure05e_at_damper_N_s_m: Finite | None = Field(
        None, description="the URE05e study's at-the-damper C_crit, 2 sqrt(k m_s)")
    damping_ratio_convention: str | None = None
    damping_ratio: dict[str, Range] | None = Field(None, description="physical (wheel) damping ratios of the window")
    knee_m_s: Finite | None = Field(None, description="knee of the recommended damper (the one the table evaluates)")
    high_speed_coefficient_N_s_m: Finite | None = None
    spring_rate_N_m: Finite | None = None
    corner_sprung_mass_kg: Finite | None = None
    recommended_damper: dict[str, Any] | None = Field(None, description="the recommended damper law in full")
    current_damper: dict[str, Any] | None = Field(None, description="the vehicle file's damper law in full")
    click_maps: dict[str, Any] | None = Field(None, exclude_if=lambda v: v is None,
                                              description="the damper's click maps from the vehicle file")


class RevalvingRow(_Doc):
    """Target force magnitudes [N] at one dyno velocity [m/s]."""

    axle: Axle
    velocity_m_s: Finite = Field(gt=0)
    compression_min_N: Finite
    compression_max_N: Finite
    rebound_min_N: Finite
    rebound_max_N: Finite
    current_compression_N: Finite
    current_rebound_N: Finite


class RevalvingAxle(_Doc):
    header: RevalvingAxleHeader
    rows: list[RevalvingRow]


class Revalving(_Doc):
    """The revalving specification (also written as ``revalving.{csv,json,md}``)."""

    header: RevalvingHeader
    axles: dict[Axle, RevalvingAxle]


class JobResult(_Doc):
    """The result of an optimisation job: the document ``result.json``."""

    model_config = ConfigDict(extra="forbid", frozen=True, title="damperopt job result",
                              json_schema_extra={"$id": SCHEMA_ID})

    name: str = Field(description="the job's name")
    spec_hash: str = Field(pattern=r"^[0-9a-f]{64}$", description="SHA-256 of the job's canonical JSON")
    version: str = Field(description="damperopt version that computed the result")
    model: Literal["quarter", "half", "full"]
    method: str = Field(description="search method")
    evaluations: int = Field(ge=0, description="parameter sets simulated (each on every scenario)")
    search: dict[str, SearchInfo] = Field(description="per search problem (front, rear or front+rear)")
    elapsed_s: float = Field(ge=0, description="wall time of the run [s]")
    baseline: Baseline
    optimum: dict[Axle, dict[str, Finite]] = Field(
        description="the recommended setting (weighted optimum, refined): axle -> parameter -> value")
    objective: Measured = Field(description="weighted objective at the recommended setting [-]")
    scenarios: list[ScenarioResult] = Field(description="the objective scenarios, in job order")
    constraints: dict[str, ConstraintResult] = Field(description="constraint scenarios, by name")
    limits: list[LimitResult] = Field([], description="every limit of the job at the recommendation and the "
                                                     "window corners")
    at_bound: list[AtBound] = Field([], description="parameters whose optimum or window edge sits on a search bound")
    warnings: list[str] = Field([], description="what the result cannot decide: at_bound parameters and limits "
                                               "that never bind (as the CLI prints them)")
    windows: dict[Axle, AxleWindowResult] = Field(description="adjustment window of each searched axle")
    objective_change: Measured = Field(description="(recommended - baseline) / baseline [-]")
    revalving: Revalving
    artifacts: list[str] = Field(description="files written beside result.json (plots)")

    def to_document(self) -> dict:
        """The document as plain JSON types (what ``result.json`` holds)."""
        return finite(self.model_dump(mode="json"))


def write_result(path: str | Path, result: JobResult) -> None:
    """Write ``result`` to ``path`` atomically as strict JSON."""
    write_json_atomic(Path(path), result.to_document())


def result_schema() -> dict:
    """The JSON Schema of ``result.json`` (draft 2020-12), as published in ``docs/result.schema.json``."""
    schema = JobResult.model_json_schema(mode="serialization")
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", **schema}


def _main(argv: list[str]) -> int:
    if argv != ["--schema"]:
        print("usage: python -m damperopt.optimizer.result --schema", file=sys.stderr)
        return 2
    sys.stdout.write(json.dumps(result_schema(), indent=2) + "\n")
    return 0


if __name__ == "__main__":  # pragma: no cover - exercised by tests/optimizer/test_result_schema.py
    raise SystemExit(_main(sys.argv[1:]))
