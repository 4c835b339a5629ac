"""FastAPI dependencies: settings, the job store, the job runner, authentication, bounded JSON bodies."""

from __future__ import annotations

import json
import math
import re
import secrets
from typing import Annotated, Any

from fastapi import Depends, HTTPException, Request, status

from damperopt.api.service.runner import JobRunner
from damperopt.api.service.settings import Settings
from damperopt.api.service.store import JobStore


def get_settings(request: Request) -> Settings:
    return request.app.state.settings


def get_store(request: Request) -> JobStore:
    return request.app.state.store


def get_runner(request: Request) -> JobRunner:
    return request.app.state.runner


SettingsDep = Annotated[Settings, Depends(get_settings)]
StoreDep = Annotated[JobStore, Depends(get_store)]
RunnerDep = Annotated[JobRunner, Depends(get_runner)]


def require_token(request: Request, settings: SettingsDep) -> None:
    """With ``DAMPEROPT_API_TOKEN`` set, demand ``Authorization: Bearer <token>``; else 401."""
    token = settings.token()
    if token is None:
        return
    header = request.headers.get("authorization", "")
    scheme, _, given = header.partition(" ")
    if scheme.lower() != "bearer" or not secrets.compare_digest(given.strip().encode(), token.encode()):
        raise HTTPException(
            status.HTTP_401_UNAUTHORIZED,
            detail="missing or wrong bearer token: send 'Authorization: Bearer <token>' "
                   "(the server's DAMPEROPT_API_TOKEN)",
            headers={"WWW-Authenticate": "Bearer"},
        )


#: Deepest nesting of arrays and objects a request body may have (deeper: 422, before parsing).
MAX_JSON_DEPTH = 64
_TOKENS = re.compile(rb'"(?:[^"\\]|\\.)*"|[\[\]{}]')


def json_depth(raw: bytes) -> int:
    """The deepest nesting of arrays and objects in JSON text (strings skipped), without parsing it."""
    if raw.count(b"[") + raw.count(b"{") <= MAX_JSON_DEPTH:
        return raw.count(b"[") + raw.count(b"{")
    depth = deepest = 0
    for m in _TOKENS.finditer(raw):
        t = m.group()
        if t in (b"[", b"{"):
            depth += 1
            deepest = max(deepest, depth)
        elif t in (b"]", b"}"):
            depth -= 1
    return deepest


def require_json(request: Request) -> None:
    """``Content-Type: application/json`` on a request with a body (else 415): a form or a text
    body, which a web page can send without a CORS preflight, is never taken for a job."""
    ctype = request.headers.get("content-type", "")
    if ctype.split(";", 1)[0].strip().lower() != "application/json":
        raise HTTPException(status.HTTP_415_UNSUPPORTED_MEDIA_TYPE,
                            detail=f"Content-Type = {ctype[:80]!r}: must be application/json")


async def read_json_body(request: Request, settings: SettingsDep) -> Any:
    """The request body parsed as JSON: ``Content-Type: application/json`` (else 415), at most
    ``max_body_bytes`` (else 413), nested at most :data:`MAX_JSON_DEPTH` deep, else 422."""
    require_json(request)
    limit = settings.max_body_bytes
    declared = request.headers.get("content-length")
    if declared is not None:
        try:
            if int(declared) > limit:
                raise HTTPException(status.HTTP_413_CONTENT_TOO_LARGE,
                                    detail=f"request body of {int(declared)} bytes: must be at most {limit} bytes (1 MiB)")
        except ValueError:
            raise HTTPException(status.HTTP_400_BAD_REQUEST, detail="Content-Length is not a number") from None
    chunks, size = [], 0
    async for chunk in request.stream():
        size += len(chunk)
        if size > limit:
            raise HTTPException(status.HTTP_413_CONTENT_TOO_LARGE,
                                detail=f"request body over {limit} bytes: must be at most {limit} bytes (1 MiB)")
        chunks.append(chunk)
    raw = b"".join(chunks)
    if not raw.strip():
        raise HTTPException(status.HTTP_422_UNPROCESSABLE_CONTENT, detail="body: required; send a JSON job document")
    if json_depth(raw) > MAX_JSON_DEPTH:
        raise HTTPException(status.HTTP_422_UNPROCESSABLE_CONTENT,
                            detail=f"body: nested deeper than {MAX_JSON_DEPTH} levels")
    try:
        return json.loads(raw, parse_constant=_reject_constant, parse_float=_finite_float)
    except RecursionError:
        raise HTTPException(status.HTTP_422_UNPROCESSABLE_CONTENT, detail="body: nested too deep") from None
    except (ValueError, UnicodeDecodeError) as exc:
        raise HTTPException(status.HTTP_422_UNPROCESSABLE_CONTENT, detail=f"body: not valid JSON: {exc}") from None


def _reject_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a JSON number; use a finite number")


def _finite_float(text: str) -> float:
    x = float(text)
    if not math.isfinite(x):
        raise ValueError(f"{text[:40]} overflows to infinity; use a finite number (at most about 1.8e308)")
    return x


JsonBody = Annotated[Any, Depends(read_json_body)]
