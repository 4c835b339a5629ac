"""Base class for specification documents and their parsing.

Every spec (road, vehicle, scenario, job) is a frozen pydantic model that rejects
unknown keys. :func:`parse` turns pydantic's validation errors into one
:class:`~damperopt.errors.InputError` whose message names each field by its dotted
path, the value given and the allowed range.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any, TypeVar

import pydantic
import yaml

from damperopt.errors import InputError

__all__ = ["Spec", "parse", "load_document", "format_validation_error"]


class Spec(pydantic.BaseModel):
    """Frozen pydantic model that rejects unknown keys."""

    model_config = pydantic.ConfigDict(extra="forbid", frozen=True)


S = TypeVar("S", bound=pydantic.BaseModel)


def _models_in(annotation: Any) -> list[type[pydantic.BaseModel]]:
    """The pydantic models inside an annotation (Optional, Union, list, tuple, Annotated)."""
    if isinstance(annotation, type) and issubclass(annotation, pydantic.BaseModel):
        return [annotation]
    out: list[type[pydantic.BaseModel]] = []
    for arg in getattr(annotation, "__args__", ()) or ():
        out.extend(_models_in(arg))
    meta = getattr(annotation, "__origin__", None)
    if meta is not None and not out:
        out.extend(_models_in(meta))
    return out


def _walk(
    model: type[pydantic.BaseModel], loc: tuple[int | str, ...]
) -> tuple[tuple[int | str, ...], type[pydantic.BaseModel] | None]:
    """Clean a pydantic error location and find the model it ends in.

    Drops the tags pydantic inserts for discriminated unions (``events.0.bump.at``
    becomes ``events.0.at``) and maps field names to their aliases (``class``).
    """
    clean: list[int | str] = []
    current: list[type[pydantic.BaseModel]] = [model]
    for i, part in enumerate(loc):
        if isinstance(part, int):
            clean.append(part)
            continue
        owner = next((m for m in current if part in m.model_fields), None)
        if owner is None:
            alias_owner = next(
                (m for m in current for f in m.model_fields.values() if f.alias == part), None
            )
            if alias_owner is not None:
                owner = alias_owner
                part = next(k for k, f in alias_owner.model_fields.items() if f.alias == part)
        if owner is None:
            # a discriminator tag: keep walking in the member it names
            tagged = [m for m in current for tag in ("kind", "model")
                      if tag in m.model_fields and part in str(m.model_fields[tag].annotation)]
            if tagged:
                current = tagged[:1]
                continue
            clean.append(part)
            return tuple(clean), None
        info = owner.model_fields[part]
        clean.append(info.alias or part)
        current = _models_in(info.annotation) or []
    return tuple(clean), (current[0] if len(current) == 1 else None)


def _allowed_keys(model: type[pydantic.BaseModel], loc: tuple[int | str, ...]) -> list[str] | None:
    """The keys a model accepts where an unknown key was found (None if unknown)."""
    _, owner = _walk(model, loc[:-1])
    if owner is None:
        return None
    return sorted((f.alias or k) for k, f in owner.model_fields.items())


def format_validation_error(
    exc: pydantic.ValidationError, model: type[pydantic.BaseModel], prefix: str = ""
) -> str:
    """One line per problem: ``path = value: message``."""
    lines = []
    for err in exc.errors():
        raw = tuple(err["loc"])
        loc, _ = _walk(model, raw)
        path = ".".join(str(p) for p in ((prefix,) if prefix else ()) + loc)
        msg = err["msg"]
        if msg.startswith("Value error, "):
            msg = msg[len("Value error, "):]
        if err["type"] == "extra_forbidden":
            keys = _allowed_keys(model, raw)
            allowed = f" (allowed keys: {', '.join(keys)})" if keys else ""
            lines.append(f"{path}: unknown key{allowed}")
        elif err["type"] == "missing":
            lines.append(f"{path}: required field is missing")
        elif err["type"] == "value_error" and re.match(r"^[A-Za-z_][\w.]*( = |: )", msg):
            # a check whose message starts with its own field name: a field validator
            # (the location already ends in that name) or a model-level check
            if loc and msg.startswith(f"{loc[-1]} = "):
                path = path[: -len(str(loc[-1]))].rstrip(".")
            lines.append(f"{path}.{msg}" if path else msg)
        else:
            value = err.get("input")
            shown = "" if isinstance(value, dict) else f" = {value!r}"
            lines.append(f"{path}{shown}: {msg}" if path else msg)
    return "; ".join(lines)


def parse(model: type[S], data: Any, where: str = "") -> S:
    """Validate ``data`` against ``model``; raise :class:`InputError` on failure.

    Parameters
    ----------
    model : type
        The pydantic spec class.
    data : Any
        A mapping (from YAML/JSON) or an instance of ``model``.
    where : str, optional
        Dotted prefix for field paths (``"road"``, ``"scenarios.0"``).
    """
    if isinstance(data, model):
        return data
    if not isinstance(data, dict):
        raise InputError(
            f"{where or model.__name__}: expected a mapping of keys to values, got {type(data).__name__}",
            field=where or None,
        )
    try:
        return model.model_validate(data)
    except pydantic.ValidationError as exc:
        first = _walk(model, tuple(exc.errors()[0]["loc"]))[0] if exc.errors() else ()
        field = ".".join(str(p) for p in ((where,) if where else ()) + tuple(first))
        raise InputError(format_validation_error(exc, model, where), field=field) from None


def load_document(path: str | Path) -> dict[str, Any]:
    """Read a YAML or JSON document into a dict.

    Raises
    ------
    InputError
        If the file does not exist, cannot be parsed or is not a mapping.
    """
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{p}: file not found")
    text = p.read_text(encoding="utf-8")
    try:
        if p.suffix.lower() == ".json":
            data = json.loads(text)
        else:
            data = yaml.safe_load(text)
    except (yaml.YAMLError, json.JSONDecodeError) as exc:
        raise InputError(f"{p}: not valid YAML/JSON: {exc}") from None
    if not isinstance(data, dict):
        raise InputError(f"{p}: expected a mapping at the top level, got {type(data).__name__}")
    return data
