"""Service configuration: environment variables ``DAMPEROPT_*`` (or CLI flags).

One :class:`Settings` object is built when the service starts and handed to the
app, the store and the worker supervisor; nothing reads the environment later.

| variable | meaning | default |
| --- | --- | --- |
| ``DAMPEROPT_DATABASE_URL`` | SQLAlchemy URL of the job store (``sqlite:///...``, ``postgresql+psycopg://...``) | ``sqlite:///<results_dir>/jobs.sqlite3`` |
| ``DAMPEROPT_RESULTS_DIR`` | where job files are written (shared by every worker) | ``results`` |
| ``DAMPEROPT_WORKERS`` | job slots of the supervisor (``serve`` and ``worker``) | 1 |
| ``DAMPEROPT_MAX_EVALUATIONS`` | a job needing more model evaluations is refused with 422 | 200000 |
| ``DAMPEROPT_JOB_TIMEOUT_S`` | an attempt running longer is killed and the job ``failed`` (``timeout``) [s] | 3600 |
| ``DAMPEROPT_API_TOKEN`` | when set, every ``/v1`` route but ``/v1/health`` needs ``Authorization: Bearer`` | unset |
| ``DAMPEROPT_BACKEND`` / ``DAMPEROPT_SCHEDULER`` | joblib backend of ``run_job`` (``loky`` or ``dask``) and the Dask scheduler address | ``loky`` / unset |
| ``DAMPEROPT_JOB_N_JOBS`` | joblib workers inside one job | 1 |
| ``DAMPEROPT_LEASE_S`` | a claimed job's lease; a worker renews it every ``DAMPEROPT_HEARTBEAT_S`` [s] | 30 / 1 |
| ``DAMPEROPT_MAX_ATTEMPTS`` | attempts before a job whose worker keeps dying is ``failed`` (``worker_lost``) | 3 |
| ``DAMPEROPT_MAX_SIMULATION_STEPS`` | time steps of one scenario run (duration / step) | 10000000 |
| ``DAMPEROPT_MAX_ROAD_SAMPLES`` | samples of one generated road (length / dx) | 2000000 |
| ``DAMPEROPT_MAX_TOTAL_STEPS`` | evaluations x the time steps of every scenario | 5e10 |
| ``DAMPEROPT_MAX_BATCH_BYTES`` | estimated memory of one batch's simulation [bytes] | 2 GiB |
| ``DAMPEROPT_MAX_QUEUED`` / ``DAMPEROPT_MAX_QUEUED_PER_CLIENT`` | queued jobs in total / per client address (429 over) | 1000 / 100 |
| ``DAMPEROPT_ALLOWED_HOSTS`` | ``Host`` names accepted, comma-separated (``*``: any) | loopback names, the bound host |
| ``DAMPEROPT_MIN_FREE_BYTES`` | a worker claims no job while the results disk has less free [bytes] | 64 MiB |
| ``DAMPEROPT_RETRY_AFTER_S`` | ``Retry-After`` of a 503 (store unavailable) and a 429 [s] | 5 |
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import Field, SecretStr, model_validator
from pydantic_settings import BaseSettings, SettingsConfigDict

#: ``Host`` names of this machine's loopback interface (plus the test client's).
LOOPBACK_NAMES = ("localhost", "127.0.0.1", "::1", "testserver")

#: Largest accepted request body [bytes]; larger answers 413.
MAX_BODY_BYTES = 1024 * 1024


class Settings(BaseSettings):
    """The service's configuration (see the module docstring for the variables)."""

    model_config = SettingsConfigDict(env_prefix="DAMPEROPT_", extra="ignore", frozen=True)

    database_url: str | None = None
    results_dir: Path = Path("results")
    workers: int = Field(1, ge=0, le=256)
    max_evaluations: int = Field(200_000, ge=1)
    job_timeout_s: float = Field(3600.0, gt=0)
    api_token: SecretStr | None = None
    backend: Literal["loky", "dask", "threading", "multiprocessing", "sequential"] = "loky"
    scheduler: str | None = None
    job_n_jobs: int = Field(1, ge=-1)
    lease_s: float = Field(30.0, gt=0)
    heartbeat_s: float = Field(1.0, gt=0)
    poll_s: float = Field(0.5, gt=0)
    max_attempts: int = Field(3, ge=1)
    max_body_bytes: int = Field(MAX_BODY_BYTES, ge=1024)
    max_simulation_steps: int = Field(10_000_000, ge=1)
    max_road_samples: int = Field(2_000_000, ge=2)
    max_total_steps: float = Field(5e10, gt=0, allow_inf_nan=False)
    max_batch_bytes: int = Field(2 * 1024 ** 3, ge=1024)
    max_queued: int = Field(1000, ge=1)
    max_queued_per_client: int = Field(100, ge=1)
    allowed_hosts: str | None = None
    min_free_bytes: int = Field(64 * 1024 ** 2, ge=0)
    retry_after_s: int = Field(5, ge=1, le=3600)

    @model_validator(mode="after")
    def _check(self) -> "Settings":
        if self.heartbeat_s >= self.lease_s:
            raise ValueError(f"heartbeat_s = {self.heartbeat_s}: must be below lease_s = {self.lease_s}")
        if self.backend == "dask" and not self.scheduler:
            raise ValueError("backend = 'dask': DAMPEROPT_SCHEDULER (the scheduler address) must be set")
        return self

    @property
    def database(self) -> str:
        """The job store URL, defaulting to a SQLite file under the results folder."""
        if self.database_url:
            return self.database_url
        return f"sqlite:///{(self.results_dir / 'jobs.sqlite3').resolve()}"

    def token(self) -> str | None:
        return self.api_token.get_secret_value() if self.api_token else None

    def limits(self) -> dict[str, float]:
        """What a job may cost (the job contract's ``check_cost`` limits, by name)."""
        return {k: getattr(self, k) for k in LIMIT_NAMES}

    def host_names(self, bound: str | None = None) -> frozenset[str] | None:
        """``Host`` names the API answers (lower case, no port); ``None``: any (``*``).

        Default: the loopback names, the bound host, and ``testserver`` (the in-process test
        client's name, which no DNS resolves)."""
        if self.allowed_hosts is not None:
            names = {h.strip().lower().strip("[]") for h in self.allowed_hosts.split(",") if h.strip()}
            return None if "*" in names else frozenset(names)
        names = set(LOOPBACK_NAMES)
        if bound and bound not in ("0.0.0.0", "::"):
            names.add(bound.lower().strip("[]"))
        return frozenset(names)


LIMIT_NAMES = ("max_evaluations", "max_simulation_steps", "max_road_samples", "max_total_steps", "max_batch_bytes")


def default_limits() -> dict[str, float]:
    """The default cost limits (:meth:`Settings.limits` without any variable set)."""
    return {k: Settings.model_fields[k].default for k in LIMIT_NAMES}


def load_settings(**overrides) -> Settings:
    """Settings from the environment, with CLI flags (not ``None``) taking precedence.

    Raises
    ------
    InputError
        If a variable or flag is invalid (the message names it).
    """
    import pydantic

    from damperopt.errors import InputError

    given = {k: v for k, v in overrides.items() if v is not None}
    try:
        return Settings(**given)
    except pydantic.ValidationError as exc:
        parts = []
        for err in exc.errors():
            name = ".".join(str(p) for p in err["loc"])
            env = f"DAMPEROPT_{name.upper()}" if name else "settings"
            msg = err["msg"].removeprefix("Value error, ")
            parts.append(f"{env} = {err.get('input')!r}: {msg}" if name else msg)
        raise InputError("; ".join(parts), field="settings") from None
