"""``damperopt serve``: the app under uvicorn with its own worker supervisor, one process."""

from __future__ import annotations

from damperopt.api.service.runner import JobRunner, default_runner
from damperopt.api.service.settings import Settings
from damperopt.api.service.store import JobStore
from damperopt.api.service.worker import Supervisor
from damperopt.api.web.app import create_app


def serve(settings: Settings, host: str = "127.0.0.1", port: int = 8000, log_level: str = "info",
          runner: JobRunner | None = None) -> None:
    """Serve the HTTP API on ``host:port`` and run ``settings.workers`` job slots until stopped.

    One store and one runner are shared by the app (validation) and the supervisor (runs).
    """
    import uvicorn

    runner = runner or default_runner()
    store = JobStore(settings.database)
    app = create_app(settings, store, runner)
    supervisor = Supervisor(store, settings, runner=runner).start() if settings.workers > 0 else None
    server = uvicorn.Server(uvicorn.Config(app, host=host, port=port, log_level=log_level,
                                           access_log=log_level == "debug", timeout_graceful_shutdown=10))
    try:
        server.run()
    finally:
        if supervisor is not None:
            supervisor.stop()
        store.dispose()
