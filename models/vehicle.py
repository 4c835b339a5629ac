"""The vehicle file format (docs/vehicle-file.md): schema, validation, overrides.

A vehicle is one YAML or JSON document in SI units. Unknown keys are rejected with
an error naming the key and the allowed ones; physical ranges are enforced; every
error names the field by its dotted path (``front.damper.e_d``).

Use :func:`parse_vehicle` / :func:`load_vehicle` as the entry points: they validate
the dampers with :func:`models.dampers.parse_damper` first so that damper errors
carry the plain path ``front.damper.<key>`` (pydantic's union machinery would
otherwise insert the model name into the path).

Whole-car keys are optional so that single-corner models (eighth and quarter car)
can run from ``front`` and/or ``rear`` plus ``corner_sprung_mass`` or the whole-car
keys it is derived from; models state what they need with :func:`require_fields`.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Annotated, Any, Literal, Sequence, get_args, get_origin

import pydantic
import yaml
from pydantic import Field

from damperopt.models.clicks import ClickMap
from damperopt.models.dampers import DAMPER_MODELS, DamperSpec, parse_damper
from damperopt.errors import InputError
from damperopt.spec import Spec, load_document, parse
from damperopt.units import quantity
from damperopt.models.plausibility import check_vehicle

__all__ = [
    "Inertia", "Aero", "BumpStop", "LateralTyre", "Tyre", "Axle", "Vehicle",
    "parse_vehicle", "load_vehicle", "apply_overrides", "corner_sprung_mass",
    "require_fields", "AXLES",
]

AXLES = ("front", "rear")

Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNeg = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Finite = Annotated[float, Field(allow_inf_nan=False)]

# Quantities a user may write with a unit ("61 N/mm", "270 kg", "25 mm"); SI numbers as before.
Mass = Annotated[float, quantity("mass"), Field(gt=0, allow_inf_nan=False)]
Length = Annotated[float, quantity("length"), Field(gt=0, allow_inf_nan=False)]
LengthNonNeg = Annotated[float, quantity("length"), Field(ge=0, allow_inf_nan=False)]
LengthSigned = Annotated[float, quantity("length"), Field(allow_inf_nan=False)]
Stiffness = Annotated[float, quantity("stiffness"), Field(gt=0, allow_inf_nan=False)]
Damping = Annotated[float, quantity("damping"), Field(ge=0, allow_inf_nan=False)]
Fraction = Annotated[float, Field(gt=0, lt=1, allow_inf_nan=False)]
ClosedFraction = Annotated[float, Field(ge=0, le=1, allow_inf_nan=False)]
Sensitivity = Annotated[float, Field(gt=-1, lt=1, allow_inf_nan=False)]


class Inertia(Spec):
    """Sprung-mass moments of inertia about its CG [kg m^2]."""

    roll: Positive
    pitch: Positive
    yaw: Positive


class Aero(Spec):
    """Aerodynamic coefficients; omitted means no aero load."""

    cl_a: Finite
    """Downforce coefficient x area [m^2], positive = downforce."""
    cd_a: NonNeg = 0.0
    """Drag coefficient x area [m^2]."""
    balance_front: ClosedFraction = 0.5
    """Share of downforce on the front axle [-]."""
    air_density: Positive = 1.225
    """[kg/m^3]"""


class BumpStop(Spec):
    """Bump stop at the damper."""

    gap: LengthNonNeg
    """Free travel in compression before contact [m]."""
    rate: Stiffness
    """Stiffness once in contact [N/m]."""


class LateralTyre(Spec):
    """Lateral tyre model (handling scenarios only).

    ``tir`` is written by the reader of a ``tyre.model: tir`` tyre without ``lateral``:
    the property file's pure lateral Magic Formula (zero camber and slip ratio, INFLPRES)
    as ``packed`` coefficients; its other keys are then the MF's own values at FNOMIN,
    for information (the relaxation length is used).
    """

    model: Literal["magic_formula_simple", "linear", "tir"]
    packed: list[float] | None = None
    """Model ``tir``: :func:`models.magic_formula.pack_lateral` of the file (16 numbers)."""
    measured_side: Literal["left", "right"] | None = None
    """Model ``tir``: the side the file was measured on (TYRESIDE); the other side is mirrored."""
    nominal_load: Positive
    """Fz0 [N]"""
    peak_friction: Positive | None = None
    """mu at Fz0 [-]; required by ``magic_formula_simple``."""
    friction_load_sensitivity: Sensitivity = 0.0
    """Relative change of mu per unit (Fz - Fz0)/Fz0 [-]."""
    cornering_stiffness: Positive
    """Cornering stiffness / Fz0 at Fz0 [1/rad]."""
    cornering_stiffness_load_sensitivity: Sensitivity = 0.0
    """Relative change per unit (Fz - Fz0)/Fz0 [-]."""
    shape_factor: Annotated[float, Field(gt=0, le=2, allow_inf_nan=False)] = 1.4
    """Magic Formula C [-], 0 < C <= 2."""
    relaxation_length: NonNeg = 0.0
    """[m] (0 = no relaxation lag)."""

    @pydantic.model_validator(mode="after")
    def _mf_needs_peak(self) -> "LateralTyre":
        if self.model == "magic_formula_simple" and self.peak_friction is None:
            raise ValueError("peak_friction is required by model 'magic_formula_simple' (a value > 0)")
        if self.model == "tir" and (self.packed is None or len(self.packed) != 16 or self.measured_side is None):
            raise ValueError("model 'tir' is written by the reader of a tyre.model: tir tyre (packed: 16 numbers, "
                             "measured_side); give tyre.model: tir and the file instead")
        if self.model != "tir" and (self.packed is not None or self.measured_side is not None):
            raise ValueError("'packed' and 'measured_side' are allowed only with model 'tir'")
        return self


class Tyre(Spec):
    """Vertical (and optional lateral) tyre properties.

    ``model: tir``: a TNO/MF-Tyre property file, given as ``file:`` (relative to the vehicle
    file; read only when the vehicle itself is read from a file) or as its content ``tir:``
    (inline vehicles, e.g. over HTTP: no server file is ever read for them). Reading puts
    the content into ``tir`` (so a job's hash covers the file's content) and ``file``
    becomes its absolute path (provenance). ``vertical_rate``, ``vertical_damping`` and
    ``radius`` the vehicle omits are taken from the file (VERTICAL_STIFFNESS,
    VERTICAL_DAMPING, and the loaded radius at the nominal load UNLOADED_RADIUS - FNOMIN /
    VERTICAL_STIFFNESS); values the vehicle states win. Without ``lateral`` the file's
    Magic Formula is the lateral law. See docs/tyres.md.
    """

    model: Literal["simple", "tir"] = "simple"
    """``simple`` (the values here) or ``tir`` (a property file fills what is omitted)."""
    file: str | None = None
    """Property file of ``model: tir`` (absolute once read; provenance)."""
    tir: str | None = None
    """Content of the property file of ``model: tir``."""
    radius: Length | None = None
    """Loaded radius, also the unsprung-mass CG height [m]."""
    vertical_rate: Stiffness
    """[N/m]"""
    vertical_damping: Damping = 0.0
    """[N s/m]"""
    lateral: LateralTyre | None = None

    @pydantic.model_validator(mode="after")
    def _tir_needs_file(self) -> "Tyre":
        if self.model == "tir" and self.tir is None:
            raise ValueError("model 'tir' needs the property file: 'file' (a vehicle read from a file) or its "
                             "content 'tir'")
        if self.model != "tir" and (self.file is not None or self.tir is not None):
            raise ValueError("'file' and 'tir' are allowed only with model 'tir'")
        return self


def _resolve_tir_tyres(data: dict, base_dir: Path | None, prefix: str) -> dict:
    """Read the property files of ``model: tir`` tyres and fill what the vehicle omits.

    A ``file`` is read (relative to ``base_dir``) only when ``base_dir`` is given, i.e.
    for a vehicle read from a file; an inline vehicle must carry the content as ``tir``.
    """
    from damperopt.models.tir import parse_tir

    for axle in AXLES:
        raw = data.get(axle)
        tyre = raw.get("tyre") if isinstance(raw, dict) else None
        if not (isinstance(tyre, dict) and tyre.get("model") == "tir"):
            continue
        tyre = dict(tyre)
        field = f"{prefix}{axle}.tyre"
        given = tyre.get("file")
        if not isinstance(tyre.get("tir"), str):
            if not isinstance(tyre.get("file"), str):
                continue  # the schema names what is missing
            if base_dir is None:
                raise InputError(f"{field}.file = '{tyre['file']}': a property file is read only for a vehicle "
                                 f"read from a file; give its content as {field}.tir", field=f"{field}.file")
            path = Path(tyre["file"])
            path = path if path.is_absolute() else base_dir / path
            try:
                tyre["tir"] = path.read_text(encoding="utf-8", errors="replace")
            except OSError as exc:
                raise InputError(f"{field}.file = '{tyre['file']}': cannot read the tyre property file: "
                                 f"{exc.strerror or exc}", field=f"{field}.file") from None
            tyre["file"] = str(path.resolve())
        source = tyre["file"] if isinstance(tyre.get("file"), str) else f"{field}.tir"
        try:
            props = parse_tir(tyre["tir"], source)
        except InputError as exc:
            where = f"{field}.file = '{given}'" if isinstance(given, str) else f"{field}.tir"
            raise InputError(f"{where}: {exc}", field=f"{field}.file" if isinstance(given, str) else f"{field}.tir") \
                from None
        if props.vertical_stiffness:
            tyre.setdefault("vertical_rate", props.vertical_stiffness)
            tyre.setdefault("radius", props.unloaded_radius - props.nominal_load / props.vertical_stiffness)
        if props.vertical_damping is not None:
            tyre.setdefault("vertical_damping", props.vertical_damping)
        if "lateral" not in tyre:
            from damperopt.models import magic_formula as mf

            fz0 = props.nominal_load
            tyre["lateral"] = {
                "model": "tir", "nominal_load": fz0,
                "cornering_stiffness": float(abs(mf.cornering_stiffness(props, fz0))) / fz0,
                "peak_friction": float(mf.peak_mu(props, fz0)[0]),
                "relaxation_length": float(mf.relaxation_lengths(props, fz0)[1]),
                "measured_side": "right" if props.tyre_side.strip().lower() == "right" else "left",
                "packed": [float(x) for x in mf.pack_lateral(props)]}
        data[axle] = dict(raw, tyre=tyre)
    return data


class Axle(Spec):
    """One axle (``front`` or ``rear``); per-wheel quantities."""

    track: Length | None = None
    """[m]"""
    corner_sprung_mass: Mass | None = None
    """Explicit corner sprung mass [kg]; otherwise derived from the whole-car keys."""
    unsprung_mass: Mass | None = None
    """Per wheel [kg]; required by models with a wheel."""
    spring_rate: Stiffness
    """At the spring/damper [N/m]."""
    motion_ratio: Positive
    """Wheel travel / damper travel [-]."""
    anti_roll_stiffness: NonNeg = 0.0
    """Roll stiffness the anti-roll bar adds at this axle [N m/rad]."""
    roll_centre_height: LengthSigned | None = None
    """[m]"""
    damper_stroke: Length | None = None
    """Usable damper travel [m]."""
    bump_stop: BumpStop | None = None
    inertance: NonNeg = 0.0
    """Inerter between body and wheel, at the wheel [kg]."""
    anti_dive: ClosedFraction = 0.0
    """Share of this axle's longitudinal load transfer under braking taken by the links
    instead of the springs [-] (front: anti-dive, rear: anti-lift; models.events)."""
    anti_squat: ClosedFraction = 0.0
    """Share of this axle's longitudinal load transfer under acceleration taken by the links
    instead of the springs [-] (rear: anti-squat, front: anti-lift; models.events)."""
    roll_steer: Annotated[float, Field(ge=-0.5, le=0.5, allow_inf_nan=False)] = 0.0
    """Road-wheel steer of this axle per body roll [rad/rad], |.| <= 0.5; positive steers the
    axle towards the outside of the turn when the body rolls outwards (roll understeer at
    the front, roll oversteer at the rear); models.full_car."""
    bump_steer: Annotated[float, Field(ge=-2.0, le=2.0, allow_inf_nan=False)] = 0.0
    """Toe change of each wheel of this axle per wheel travel [rad/m], |.| <= 2; travel is
    compression positive and toe-out positive on both sides (symmetric left/right);
    models.full_car."""
    tyre: Tyre | None = None
    damper: Annotated[DamperSpec, Field(discriminator="model")]
    click_maps: list[ClickMap] | None = None
    """The damper's adjuster click maps (models.clicks), one per adjuster; windows and the
    revalving sheet are also given in clicks."""

    @pydantic.field_validator("click_maps")
    @classmethod
    def _one_map_per_adjuster(cls, maps):
        names = [m.adjuster for m in maps or ()]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"adjuster {', '.join(dup)} has more than one click map: one map per adjuster")
        return maps


class Vehicle(Spec):
    """A whole vehicle document; whole-car keys optional for single-corner use."""

    name: str = "vehicle"
    sprung_mass: Mass | None = None
    """Whole-car sprung mass, driver included [kg]."""
    wheelbase: Length | None = None
    """[m]"""
    weight_distribution_front: Fraction | None = None
    """Share of the static sprung weight on the front axle [-], 0 < . < 1."""
    cg_height: Length | None = None
    """Sprung-mass CG above ground, static [m]."""
    inertia: Inertia | None = None
    steering_ratio: Positive | None = None
    """Steering-wheel angle / mean front road-wheel angle [-]."""
    aero: Aero | None = None
    front: Axle | None = None
    rear: Axle | None = None
    allow_implausible: list[str] = []
    """Dotted paths exempt from the plausibility check (an unusual car), e.g. ``[front.spring_rate]``."""

    @pydantic.model_validator(mode="after")
    def _one_axle(self) -> "Vehicle":
        if self.front is None and self.rear is None:
            raise ValueError("a vehicle needs at least one of 'front' and 'rear'")
        return self


def parse_vehicle(data: Any, where: str = "", base_dir: str | Path | None = None) -> Vehicle:
    """Validate a vehicle mapping.

    Parameters
    ----------
    data : mapping or Vehicle
    where : str, optional
        Prefix for field paths (``"vehicle"`` when the vehicle is embedded in a job).
    base_dir : path, optional
        Folder that relative ``tyre.file`` paths start from. Without it (inline vehicles)
        no file is read: a ``tyre.model: tir`` tyre must carry its content as ``tir``.

    Returns
    -------
    Vehicle

    Raises
    ------
    InputError
        Naming the field by its dotted path, the value and the allowed range.
    """
    if isinstance(data, Vehicle):
        return data
    if not isinstance(data, dict):
        raise InputError(f"{where or 'vehicle'}: expected a mapping, got {type(data).__name__}", field=where or None)
    prefix = f"{where}." if where else ""
    data = dict(data)
    for axle in AXLES:
        raw = data.get(axle)
        if isinstance(raw, dict) and "damper" in raw:
            raw = dict(raw)
            raw["damper"] = parse_damper(raw["damper"], f"{prefix}{axle}.damper")
            data[axle] = raw
    data = _resolve_tir_tyres(data, Path(base_dir) if base_dir is not None else None, prefix)
    vehicle = parse(Vehicle, data, where)
    try:
        check_vehicle(vehicle, set(vehicle.allow_implausible))
    except InputError as exc:
        raise InputError(f"{prefix}{exc}" if prefix else str(exc), field=f"{prefix}{exc.field}") from None
    return vehicle


def load_vehicle(path_or_dict: str | Path | dict | Vehicle, overrides: Sequence[str] = ()) -> Vehicle:
    """Read and validate a vehicle from a YAML/JSON file or a mapping.

    Parameters
    ----------
    path_or_dict : path, mapping or Vehicle
    overrides : sequence of str, optional
        ``"dotted.path=value"`` items applied first (see :func:`apply_overrides`).

    Raises
    ------
    InputError
        The message starts with the file name when read from a file.
    """
    if isinstance(path_or_dict, Vehicle) and not overrides:
        return path_or_dict
    if isinstance(path_or_dict, Vehicle):
        path_or_dict = path_or_dict.model_dump(exclude_none=True)
    if isinstance(path_or_dict, dict):
        return parse_vehicle(apply_overrides(path_or_dict, overrides) if overrides else path_or_dict)
    data = load_document(path_or_dict)
    try:
        if overrides:
            data = apply_overrides(data, overrides)
        return parse_vehicle(data, base_dir=Path(path_or_dict).parent)
    except InputError as exc:
        raise InputError(f"{path_or_dict}: {exc}", field=exc.field) from None


def _model_at(model: Any, key: str, node: Any) -> Any:
    """The pydantic model class of field ``key`` of ``model`` (or None)."""
    fields = getattr(model, "model_fields", None)
    if not fields or key not in fields:
        return None
    ann = fields[key].annotation
    if key == "damper" and model is Axle:
        name = node.get("model") if isinstance(node, dict) else None
        return DAMPER_MODELS.get(name)
    for _ in range(3):
        if isinstance(ann, type) and issubclass(ann, pydantic.BaseModel):
            return ann
        args = [a for a in get_args(ann) if a is not type(None)]
        if get_origin(ann) is Annotated:
            args = args[:1]
        if not args:
            return None
        ann = args[0]
    return ann if isinstance(ann, type) and issubclass(ann, pydantic.BaseModel) else None


def apply_overrides(data: dict, overrides: Sequence[str]) -> dict:
    """Apply ``--set`` style overrides to a vehicle document.

    Parameters
    ----------
    data : dict
        The vehicle document (not modified; a deep copy is returned).
    overrides : sequence of str
        Items ``"front.damper.c=3000"``: a dotted path into the document, ``=``, and
        a value parsed as a YAML scalar (``3000``, ``0.2``, ``true``, ``[1, 2]``).
        Integer path parts index lists. A key that is absent may be set when the
        schema allows it at that place (``front.damper.friction=20``).

    Returns
    -------
    dict
        The updated document (validate it with :func:`parse_vehicle`).

    Raises
    ------
    InputError
        For a malformed item or a path that does not exist in the document or the
        schema; the message lists the keys allowed at that level.
    """
    out = copy.deepcopy(data)
    for item in overrides:
        if not isinstance(item, str) or "=" not in item:
            raise InputError(f"--set {item!r}: expected PATH=VALUE (for example front.damper.c=3000)", field="--set")
        path, _, text = item.partition("=")
        path = path.strip()
        parts = path.split(".")
        if not path or any(not p for p in parts):
            raise InputError(f"--set {item!r}: empty path component in {path!r}", field="--set")
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise InputError(f"--set {path}: value {text!r} is not a valid YAML scalar: {exc}", field=path) from None
        node: Any = out
        model: Any = Vehicle
        for i, part in enumerate(parts):
            last = i == len(parts) - 1
            here = ".".join(parts[: i + 1])
            if isinstance(node, list):
                if not part.isdigit() or int(part) >= len(node):
                    raise InputError(f"--set {path}: unknown path {here!r} (index 0..{len(node) - 1})", field=path)
                if last:
                    node[int(part)] = value
                else:
                    node = node[int(part)]
                continue
            if not isinstance(node, dict):
                raise InputError(f"--set {path}: unknown path {here!r} ({'.'.join(parts[:i])} is a value)", field=path)
            allowed = sorted(getattr(model, "model_fields", {}) or node.keys())
            if part not in node and part not in allowed:
                raise InputError(
                    f"--set {path}: unknown path {here!r} (allowed keys: {', '.join(allowed)})", field=path)
            if last:
                node[part] = value
            else:
                if part not in node:
                    node[part] = {}
                model = _model_at(model, part, node[part]) if model is not None else None
                node = node[part]
    return out


def corner_sprung_mass(vehicle: Vehicle, axle: str) -> float:
    """Sprung mass carried by one corner of an axle [kg].

    Parameters
    ----------
    vehicle : Vehicle
    axle : {"front", "rear"}

    Returns
    -------
    float
        ``axle.corner_sprung_mass`` when given, else ``sprung_mass * wdf / 2``
        (front) or ``sprung_mass * (1 - wdf) / 2`` (rear) with ``wdf =
        weight_distribution_front``.

    Raises
    ------
    InputError
        If the axle is missing or neither form is available.
    """
    if axle not in AXLES:
        raise InputError(f"axle = {axle!r}: must be one of {', '.join(AXLES)}", field="axle")
    a = getattr(vehicle, axle)
    if a is None:
        raise InputError(f"{axle}: required field is missing (the {axle} axle is needed here)", field=axle)
    if a.corner_sprung_mass is not None:
        return float(a.corner_sprung_mass)
    if vehicle.sprung_mass is None or vehicle.weight_distribution_front is None:
        raise InputError(
            f"{axle}.corner_sprung_mass: required field is missing (give it, or both sprung_mass and "
            "weight_distribution_front)", field=f"{axle}.corner_sprung_mass")
    share = vehicle.weight_distribution_front if axle == "front" else 1.0 - vehicle.weight_distribution_front
    return float(vehicle.sprung_mass * share / 2.0)


def require_fields(vehicle: Vehicle, paths: Sequence[str], purpose: str) -> None:
    """Check that optional keys a model needs are present.

    Parameters
    ----------
    vehicle : Vehicle
    paths : sequence of str
        Dotted paths (``"front.tyre.vertical_rate"``, ``"inertia.pitch"``).
        ``"<axle>.corner_sprung_mass"`` is satisfied by the whole-car keys too.
    purpose : str
        What needs them (``"the quarter-car model"``), quoted in the message.

    Raises
    ------
    InputError
        For the first missing path: ``front.unsprung_mass: required by the
        quarter-car model but missing``.
    """
    for path in paths:
        parts = path.split(".")
        if len(parts) == 2 and parts[1] == "corner_sprung_mass" and parts[0] in AXLES:
            if getattr(vehicle, parts[0]) is not None:
                try:
                    corner_sprung_mass(vehicle, parts[0])
                    continue
                except InputError:
                    pass
        node: Any = vehicle
        for i, part in enumerate(parts):
            node = getattr(node, part, None)
            if node is None:
                missing = ".".join(parts[: i + 1])
                raise InputError(f"{missing}: required by {purpose} but missing", field=missing)
