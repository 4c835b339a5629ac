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
from damperopt.api.service.store import JobStore, TransitionError
from damperopt.api.web.deps import require_token
from damperopt.api.web.routes import analyse, health, jobs, logs
from damperopt.api.web.schemas import AnalyseRequest, ErrorOut, job_create_schema
from damperopt.errors import InputError


def _readable(exc: RequestValidationError) -> str:
    parts = []
    for err in exc.errors():
        loc = ".".join(str(p) for p in err.get("loc", ()))
        value = err.get("input")
        shown = "" if isinstance(value, (dict, list)) or value is None else f" = {value!r}"
        parts.append(f"{loc}{shown}: {err.get('msg', 'invalid')}")
    return "; ".join(parts) or "invalid request"


def create_app(settings: Settings | None = None, store: JobStore | None = None,
               runner: JobRunner | None = None) -> FastAPI:
    """The service app; ``store`` defaults to one on ``settings.database``, ``runner``
    (the job contract submissions are validated with) to the optimiser's."""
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

    @app.exception_handler(TransitionError)
    async def _transition_error(_request: Request, exc: TransitionError):
        return JSONResponse(status_code=409, content={"detail": str(exc)})

    @app.exception_handler(StarletteHTTPException)
    async def _http_error(request: Request, exc: StarletteHTTPException):
        headers = dict(exc.headers or {})
        if exc.status_code == 405:  # name the allowed methods (RFC 9110)
            scope = {"type": "http", "path": request.url.path, "method": "", "root_path": ""}
            allowed: set[str] = set()
            for route in app.router.routes:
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
    return app
