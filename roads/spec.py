"""Base class for specification documents and their parsing.

Every spec (road, vehicle, scenario, job) is a frozen pydantic model that rejects
unknown keys. :func:`parse` turns pydantic's validation errors into one
:class:`~roads.errors.InputError` whose message names each field by its dotted
path, the value given and the allowed range.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, TypeVar

import pydantic
import yaml

from roads.errors import InputError

__all__ = ["Spec", "parse", "load_document", "format_validation_error"]


class Spec(pydantic.BaseModel):
    """Frozen pydantic model that rejects unknown keys."""

    model_config = pydantic.ConfigDict(extra="forbid", frozen=True)


S = TypeVar("S", bound=pydantic.BaseModel)


def _allowed_keys(model: type[pydantic.BaseModel], loc: tuple) -> list[str] | None:
    """The keys a model accepts at ``loc`` (best effort; None if unknown)."""
    current: Any = model
    for part in loc[:-1]:
        if isinstance(part, int):
            continue
        fields = getattr(current, "model_fields", None)
        if not fields or part not in fields:
            return None
        ann = fields[part].annotation
        # unwrap Optional[X], list[X], tuple[X, ...]
        for _ in range(3):
            args = getattr(ann, "__args__", None)
            if isinstance(ann, type) and issubclass(ann, pydantic.BaseModel):
                break
            if not args:
                break
            models = [a for a in args if isinstance(a, type) and issubclass(a, pydantic.BaseModel)]
            ann = models[0] if len(models) == 1 else args[0]
        if not (isinstance(ann, type) and issubclass(ann, pydantic.BaseModel)):
            return None
        current = ann
    fields = getattr(current, "model_fields", None)
    return sorted(fields) if fields else None


def format_validation_error(
    exc: pydantic.ValidationError, model: type[pydantic.BaseModel], prefix: str = ""
) -> str:
    """One line per problem: ``path = value: message``."""
    lines = []
    for err in exc.errors():
        loc = tuple(err["loc"])
        path = ".".join(str(p) for p in loc)
        if prefix:
            path = f"{prefix}.{path}" if path else prefix
        msg = err["msg"]
        if msg.startswith("Value error, "):
            msg = msg[len("Value error, "):]
        if err["type"] == "extra_forbidden":
            keys = _allowed_keys(model, loc)
            allowed = f" (allowed keys: {', '.join(keys)})" if keys else ""
            lines.append(f"{path}: unknown key{allowed}")
        elif err["type"] == "missing":
            lines.append(f"{path}: required field is missing")
        else:
            value = err.get("input")
            shown = "" if isinstance(value, dict) else f" = {value!r}"
            lines.append(f"{path}{shown}: {msg}")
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
        first = exc.errors()[0]["loc"] if exc.errors() else ()
        field = ".".join(str(p) for p in ((where,) if where else ()) + tuple(first))
        raise InputError(format_validation_error(exc, model, where), field=field) from None


def load_document(path: str | Path) -> dict:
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
