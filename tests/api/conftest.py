"""Fixtures of the service tests: small real jobs, a PostgreSQL URL, servers in subprocesses.

PostgreSQL: ``DAMPEROPT_TEST_POSTGRES_URL`` (``.ci/run`` starts a server and sets it).
Without it the PostgreSQL tests skip locally, and fail in CI (``CI=true``), where
they must run. All traffic goes to 127.0.0.1.
"""

from __future__ import annotations

import copy
import os
import signal
import socket
import subprocess
import sys
import time
import uuid
from pathlib import Path

import httpx
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
HERE = Path(__file__).resolve().parent


def small_job(name: str = "qc-small", grid: int = 5, duration: float = 6.0, length: float = 200.0,
              points: int = 5, seed: int = 1) -> dict:
    """The example quarter-car job (examples/quarter_car_job.yaml), inline vehicle, shrunk to run in ~2 s."""
    doc = yaml.safe_load((EXAMPLES / "quarter_car_job.yaml").read_text())
    vehicle = yaml.safe_load((EXAMPLES / doc.pop("vehicle_file")).read_text())
    doc["vehicle"] = vehicle
    doc["name"] = name
    sc = doc["scenarios"][0]
    sc.update(duration=duration, settle=1.0)
    sc["road"].update(length=length, seed=seed)
    doc["search"]["grid"] = {"c": grid}
    doc["window"]["points"] = points
    return copy.deepcopy(doc)


@pytest.fixture
def job_doc():
    return small_job


def _in_ci() -> bool:
    return os.environ.get("CI", "").lower() in ("1", "true", "yes")


@pytest.fixture(scope="session")
def postgres_url():
    url = os.environ.get("DAMPEROPT_TEST_POSTGRES_URL")
    if not url:
        if _in_ci():
            pytest.fail("CI=true but DAMPEROPT_TEST_POSTGRES_URL is not set: .ci/run must start PostgreSQL")
        pytest.skip("no PostgreSQL server (set DAMPEROPT_TEST_POSTGRES_URL; .ci/run does)")
    import sqlalchemy as sa

    try:
        eng = sa.create_engine(url)
        with eng.connect() as c:
            c.execute(sa.text("SELECT 1"))
        eng.dispose()
    except Exception as exc:  # noqa: BLE001
        if _in_ci():
            pytest.fail(f"PostgreSQL at {url} is not reachable: {exc}")
        pytest.skip(f"PostgreSQL at {url} is not reachable: {exc}")
    return url


def reset_postgres(url: str) -> None:
    import sqlalchemy as sa

    eng = sa.create_engine(url)
    with eng.begin() as c:
        c.execute(sa.text("DROP TABLE IF EXISTS jobs, job_transitions, workers, alembic_version CASCADE"))
        c.execute(sa.text("DROP TYPE IF EXISTS job_status CASCADE"))
    eng.dispose()


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def job_children(job_id: str | None = None) -> list[int]:
    """PIDs of live ``damperopt.api.service.job_child`` processes (of one job, or all)."""
    pids = []
    for p in Path("/proc").iterdir():
        if not p.name.isdigit():
            continue
        try:
            cmd = (p / "cmdline").read_bytes().split(b"\0")
            state = (p / "stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if state == "Z" or b"damperopt.api.service.job_child" not in cmd:
            continue
        if job_id is None or job_id.encode() in cmd:
            pids.append(int(p.name))
    return pids


def wait_for(cond, timeout: float, interval: float = 0.1, what: str = "condition"):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        v = cond()
        if v:
            return v
        time.sleep(interval)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


class Proc:
    """A ``damperopt serve`` or ``damperopt worker`` in a subprocess."""

    def __init__(self, args: list[str], env: dict, log: Path, port: int | None = None):
        self.args, self.env, self.log, self.port = args, env, log, port
        self.p: subprocess.Popen | None = None

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def start(self, wait: bool = True) -> "Proc":
        fh = open(self.log, "ab")
        self.p = subprocess.Popen([sys.executable, "-m", "damperopt.api.cli", *self.args], env=self.env, stdout=fh,
                                  stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, cwd=str(ROOT))
        fh.close()
        if wait and self.port:
            def up():
                if self.p.poll() is not None:
                    raise AssertionError(f"server exited: {self.log.read_text()[-3000:]}")
                try:
                    return httpx.get(self.url + "/v1/health", timeout=1).status_code == 200
                except httpx.HTTPError:
                    return False
            wait_for(up, 30, 0.1, "the server to answer /v1/health")
        return self

    def kill9(self) -> None:
        if self.p and self.p.poll() is None:
            self.p.send_signal(signal.SIGKILL)
            self.p.wait(10)

    def stop(self) -> None:
        if self.p and self.p.poll() is None:
            self.p.send_signal(signal.SIGTERM)
            try:
                self.p.wait(20)
            except subprocess.TimeoutExpired:
                self.kill9()

    def client(self, token: str | None = None) -> httpx.Client:
        headers = {"Authorization": f"Bearer {token}"} if token else {}
        return httpx.Client(base_url=self.url, timeout=20, headers=headers)


@pytest.fixture
def service(tmp_path):
    """Factory: ``service(kind="serve"|"worker", workers=1, database=None, **env)`` -> started :class:`Proc`."""
    procs: list[Proc] = []
    results = tmp_path / "results"
    base_env = {k: v for k, v in os.environ.items() if not k.startswith("DAMPEROPT_")}
    base_env.update({
        "DAMPEROPT_RESULTS_DIR": str(results), "DAMPEROPT_LEASE_S": "2", "DAMPEROPT_HEARTBEAT_S": "0.25",
        "DAMPEROPT_POLL_S": "0.1", "PYTHONPATH": os.pathsep.join([str(ROOT), str(HERE)]),
    })

    def make(kind: str = "serve", workers: int = 1, database: str | None = None, port: int | None = None,
             start: bool = True, **env) -> Proc:
        e = dict(base_env)
        e["DAMPEROPT_DATABASE_URL"] = database or f"sqlite:///{results / 'jobs.sqlite3'}"
        e.update({f"DAMPEROPT_{k.upper()}": str(v) for k, v in env.items()})
        args = [kind, "--workers", str(workers)]
        if kind == "serve":
            port = port or free_port()
            args += ["--port", str(port), "--log-level", "warning"]
        proc = Proc(args, e, tmp_path / f"{kind}-{uuid.uuid4().hex[:6]}.log", port)
        procs.append(proc)
        return proc.start() if start else proc

    make.results = results
    yield make
    for p in procs:
        p.stop()
    # nothing a test started may outlive it
    for pid in job_children():
        try:
            cmd = Path(f"/proc/{pid}/cmdline").read_bytes()
        except OSError:
            continue
        if str(results).encode() in cmd:
            os.kill(pid, signal.SIGKILL)


def wait_status(client: httpx.Client, job_id: str, statuses, timeout: float = 60.0) -> dict:
    statuses = {statuses} if isinstance(statuses, str) else set(statuses)
    last = {}

    def ok():
        nonlocal last
        last = client.get(f"/v1/jobs/{job_id}").json()
        return last if last.get("status") in statuses else None

    try:
        return wait_for(ok, timeout, 0.1, f"job {job_id} to reach {sorted(statuses)}")
    except AssertionError as exc:
        raise AssertionError(f"{exc}; last seen {last}") from None


@pytest.fixture
def helpers():
    class H:
        pass

    h = H()
    h.wait_status, h.wait_for, h.job_children, h.small_job = wait_status, wait_for, job_children, small_job
    h.reset_postgres = reset_postgres
    return h
