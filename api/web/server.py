"""``damperopt serve``: the app under uvicorn with its own worker supervisor, one process."""

from __future__ import annotations

import ipaddress
import logging

from damperopt.api.service.runner import JobRunner, default_runner
from damperopt.api.service.settings import Settings
from damperopt.api.service.store import JobStore
from damperopt.api.service.worker import Supervisor
from damperopt.api.web.app import create_app
from damperopt.errors import InputError


log = logging.getLogger("damperopt.serve")


def is_loopback(host: str) -> bool:
    """Whether ``host`` is a loopback name or address (only this machine can connect)."""
    if host.lower() == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def check_exposure(settings: Settings, host: str, insecure: bool = False) -> None:
    """Refuse to listen beyond loopback without ``DAMPEROPT_API_TOKEN`` unless ``insecure``
    (then warn, at every start).

    Raises
    ------
    InputError
        ``host`` is not loopback, no token is set and ``insecure`` is false.
    """
    if is_loopback(host) or settings.token() is not None:
        return
    if not insecure:
        raise InputError(f"--host = {host!r}: listening beyond this machine without DAMPEROPT_API_TOKEN would let "
                         "anyone on the network submit jobs; set DAMPEROPT_API_TOKEN, or pass --insecure to "
                         "accept that", field="--host")
    log.warning("serving on %s WITHOUT a token (--insecure): anyone who can reach this address can submit, "
                "cancel and delete jobs; set DAMPEROPT_API_TOKEN", host)


def serve(settings: Settings, host: str = "127.0.0.1", port: int = 8000, log_level: str = "info",
          runner: JobRunner | None = None, insecure: bool = False) -> None:
    """Serve the HTTP API on ``host:port`` and run ``settings.workers`` job slots until stopped.

    One store and one runner are shared by the app (validation) and the supervisor (runs).
    A non-loopback ``host`` needs a token or ``insecure`` (:func:`check_exposure`).
    """
    import uvicorn

    check_exposure(settings, host, insecure)
    if host in ("0.0.0.0", "::") and settings.allowed_hosts is None:
        log.warning("serving on %s: only Host names %s are answered; set DAMPEROPT_ALLOWED_HOSTS to the names "
                    "clients use (e.g. this machine's name and address)", host,
                    ", ".join(sorted(settings.host_names(host) or ())))
    runner = runner or default_runner()
    store = JobStore(settings.database)
    app = create_app(settings, store, runner, bound_host=host)
    supervisor = Supervisor(store, settings, runner=runner).start() if settings.workers > 0 else None
    server = uvicorn.Server(uvicorn.Config(app, host=host, port=port, log_level=log_level,
                                           access_log=log_level == "debug", timeout_graceful_shutdown=10))
    try:
        server.run()
    finally:
        if supervisor is not None:
            supervisor.stop()
        store.dispose()
