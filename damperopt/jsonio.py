"""Strict JSON, canonical hashing and atomic writes: the one implementation of each.

Every document damperopt writes (``result.json``, revalving specifications, the job
store's payloads, nightly indexes) goes through these functions, so a NaN or an
infinity never reaches a file (it becomes ``null``), two equal documents always hash
the same, and a reader never sees half a file.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from pathlib import Path
from typing import Any

__all__ = ["finite", "dumps", "canonical_json", "sha256_of", "write_text_atomic",
           "write_bytes_atomic", "write_json_atomic", "fsync_dir", "fsync_tree"]


def finite(obj: Any) -> Any:
    """``obj`` as plain JSON types, every NaN or infinite float replaced by ``None``.

    Handles dicts, lists, tuples, NumPy arrays and scalars and pydantic models
    (through ``model_dump(mode="json")``).
    """
    if isinstance(obj, bool) or obj is None or isinstance(obj, (int, str)):
        return obj
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {str(k): finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite(v) for v in obj]
    dump = getattr(obj, "model_dump", None)
    if callable(dump):
        return finite(dump(mode="json"))
    try:  # NumPy arrays and scalars, without importing NumPy for plain documents
        import numpy as np
    except ImportError:  # pragma: no cover
        return obj
    if isinstance(obj, np.ndarray):
        return finite(obj.tolist())
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.floating):
        return finite(float(obj))
    return obj


def dumps(obj: Any, indent: int | None = 2) -> str:
    """Strict JSON text of ``obj`` (see :func:`finite`); never emits NaN or Infinity."""
    return json.dumps(finite(obj), indent=indent, allow_nan=False)


def canonical_json(obj: Any) -> str:
    """Sorted-key, compact strict JSON: equal documents give equal text."""
    return json.dumps(finite(obj), sort_keys=True, separators=(",", ":"), allow_nan=False)


def sha256_of(obj: Any) -> str:
    """SHA-256 hex digest of the canonical JSON of ``obj``."""
    return hashlib.sha256(canonical_json(obj).encode()).hexdigest()


def fsync_dir(path: Path) -> None:
    """fsync a folder so a rename inside it is durable (no-op where unsupported)."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:  # pragma: no cover - platforms without directory fds
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(fd)


def write_bytes_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder, fsynced, renamed."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    fsync_dir(path.parent)


def write_text_atomic(path: Path, text: str) -> None:
    """UTF-8 text to ``path`` atomically (see :func:`write_bytes_atomic`)."""
    write_bytes_atomic(path, text.encode("utf-8"))


def write_json_atomic(path: Path, obj: Any) -> None:
    """Strict, indented JSON of ``obj`` to ``path`` atomically, with a final newline."""
    write_text_atomic(path, dumps(obj) + "\n")


def fsync_tree(root: Path) -> None:
    """fsync every file and folder under ``root`` (before it is renamed into place)."""
    for dirpath, _dirs, files in os.walk(root):
        for f in files:
            fd = os.open(os.path.join(dirpath, f), os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)
        fsync_dir(Path(dirpath))
