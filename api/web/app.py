"""The FastAPI application: ``create_app(settings)``.

Routes are plain ``def`` functions (FastAPI runs them in its thread pool) that only
touch the job store and result files; simulations run in worker child processes
(:mod:`damperopt.api.service.worker`), never in the server's event loop.
"""

from __future__ import annotations

from contextlib import asynccontextmanager

from fastapi import Depends, FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.openapi.utils import get_openapi
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.routing import Match

from damperopt.api.service.runner import JobRunner, default_runner
from damperopt.api.service.settings import Settings, load_settings
from damperopt.api.service.store import JobStore, QueueFull, StoreUnavailable, TransitionError
from damperopt.api.web.deps import require_token
from damperopt.api.web.routes import analyse, health, jobs, logs
from damperopt.api.web.schemas import AnalyseRequest, ErrorOut, job_create_schema
from damperopt.errors import InputError


def shorten(text: str, n: int = 64) -> str:
    """``text`` cut to ``n`` characters (an id or a value echoed in a message)."""
    return text if len(text) <= n else text[:n] + "..."


def _readable(exc: RequestValidationError) -> str:
    parts = []
    for err in exc.errors():
        loc = ".".join(str(p) for p in err.get("loc", ()))
        value = err.get("input")
        shown = "" if isinstance(value, (dict, list)) or value is None else f" = {shorten(repr(value), 80)}"
        parts.append(f"{loc}{shown}: {err.get('msg', 'invalid')}")
    return "; ".join(parts) or "invalid request"


class HostCheck:
    """ASGI middleware: a request whose ``Host`` is not an allowed name is answered 400 (a page
    on another site that rebinds its DNS name to this machine cannot reach the API)."""

    def __init__(self, app, names: frozenset[str] | None):
        self.app, self.names = app, names

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http" or self.names is None:
            return await self.app(scope, receive, send)
        host = ""
        for k, v in scope.get("headers", ()):
            if k == b"host":
                host = v.decode("latin-1")
                break
        name = host.lower()
        name = name[1:].split("]", 1)[0] if name.startswith("[") else name.rsplit(":", 1)[0] if name.count(":") == 1 \
            else name
        if name in self.names:
            return await self.app(scope, receive, send)
        resp = JSONResponse(status_code=400, content={
            "detail": f"Host = {shorten(host)!r}: not a name this server answers to; allowed: "
                      f"{', '.join(sorted(self.names))} (DAMPEROPT_ALLOWED_HOSTS)"})
        await resp(scope, receive, send)


class CloseAfterServerError:
    """ASGI middleware: every 5xx answer carries ``Connection: close`` (the server closes it)."""

    def __init__(self, app):
        self.app = app

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)

        async def wrapped(message):
            if message["type"] == "http.response.start" and message["status"] >= 500:
                headers = [(k, v) for k, v in message.get("headers", []) if k.lower() != b"connection"]
                message = {**message, "headers": headers + [(b"connection", b"close")]}
            await send(message)

        await self.app(scope, receive, wrapped)


def create_app(settings: Settings | None = None, store: JobStore | None = None,
               runner: JobRunner | None = None, bound_host: str | None = None) -> FastAPI:
    """The service app; ``store`` defaults to one on ``settings.database``, ``runner``
    (the job contract submissions are validated with) to the optimiser's. ``Host`` must be
    one of ``settings.host_names(bound_host)``."""
    settings = settings or load_settings()
    runner = runner or default_runner()
    owns_store = store is None
    store = store or JobStore(settings.database)

    @asynccontextmanager
    async def lifespan(app: FastAPI):
        yield
        if owns_store:
            store.dispose()

    app = FastAPI(
        title="damperopt", version="1",
        description="Damper-setting optimisation jobs: submit a job, poll it, fetch its adjustment "
                    "windows and revalving specification.",
        lifespan=lifespan,
    )
    app.state.settings = settings
    app.state.store = store
    app.state.runner = runner

    @app.exception_handler(InputError)
    async def _input_error(_request: Request, exc: InputError):
        return JSONResponse(status_code=422, content={"detail": str(exc)})

    @app.exception_handler(RequestValidationError)
    async def _validation_error(_request: Request, exc: RequestValidationError):
        return JSONResponse(status_code=422, content={"detail": _readable(exc)})

    retry = str(settings.retry_after_s)

    @app.exception_handler(StoreUnavailable)
    async def _unavailable(_request: Request, exc: StoreUnavailable):
        return JSONResponse(status_code=503, headers={"Retry-After": retry, "Connection": "close"},
                            content={"detail": f"{exc}: retry in {retry} s", "reason": exc.reason})

    @app.exception_handler(QueueFull)
    async def _queue_full(_request: Request, exc: QueueFull):
        return JSONResponse(status_code=429, headers={"Retry-After": retry}, content={"detail": str(exc)})

    @app.exception_handler(RecursionError)
    async def _too_deep(_request: Request, _exc: RecursionError):
        return JSONResponse(status_code=422, content={"detail": "body: nested too deep"})

    @app.exception_handler(Exception)
    async def _server_error(_request: Request, exc: Exception):
        import logging

        logging.getLogger("damperopt.api").error("unhandled %s", type(exc).__name__, exc_info=exc)
        return JSONResponse(status_code=500, headers={"Connection": "close"},
                            content={"detail": f"internal error ({type(exc).__name__}); the server log has it"})

    @app.exception_handler(TransitionError)
    async def _transition_error(_request: Request, exc: TransitionError):
        return JSONResponse(status_code=409, content={"detail": str(exc)})

    @app.exception_handler(StarletteHTTPException)
    async def _http_error(request: Request, exc: StarletteHTTPException):
        headers = dict(exc.headers or {})
        if exc.status_code == 405:  # name the allowed methods (RFC 9110)
            scope = {"type": "http", "path": request.url.path, "method": "", "root_path": ""}
            allowed: set[str] = set()
            stack = list(app.router.routes)
            while stack:  # included routers hold their routes (FastAPI's _IncludedRouter)
                route = stack.pop()
                inner = getattr(route, "original_router", None)
                if inner is not None:
                    stack.extend(inner.routes)
                    continue
                methods = getattr(route, "methods", None)
                if methods and route.matches(scope)[0] is not Match.NONE:
                    allowed |= methods
            headers["Allow"] = ", ".join(sorted(allowed))
        return JSONResponse(status_code=exc.status_code, content={"detail": exc.detail}, headers=headers)

    auth = [Depends(require_token)]
    errors = {422: {"model": ErrorOut, "description": "invalid input; the message names the field"}}
    if settings.token() is not None:
        errors[401] = {"model": ErrorOut, "description": "missing or wrong bearer token"}
    app.include_router(jobs.router, dependencies=auth, responses=errors)
    app.include_router(analyse.router, dependencies=auth, responses=errors)
    app.include_router(logs.router, dependencies=auth, responses=errors)
    app.include_router(health.router)

    def openapi():
        if app.openapi_schema:
            return app.openapi_schema
        schema = get_openapi(title=app.title, version=app.version, description=app.description, routes=app.routes)
        comps = schema.setdefault("components", {}).setdefault("schemas", {})
        job = job_create_schema()
        comps.update(job.pop("$defs", {}))
        comps["JobCreate"] = job
        analyse_schema = AnalyseRequest.model_json_schema(ref_template="#/components/schemas/{model}")
        comps.update(analyse_schema.pop("$defs", {}))
        comps["AnalyseRequest"] = analyse_schema
        if settings.token() is not None:
            schema["components"]["securitySchemes"] = {"bearer": {"type": "http", "scheme": "bearer"}}
            for path, ops in schema["paths"].items():
                if path != "/v1/health":
                    for op in ops.values():
                        op["security"] = [{"bearer": []}]
        app.openapi_schema = schema
        return schema

    app.openapi = openapi
    app.add_middleware(CloseAfterServerError)
    app.add_middleware(HostCheck, names=settings.host_names(bound_host))
    return app
