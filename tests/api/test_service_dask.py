"""Distributed execution: nightly and the service hand run_job a dask.distributed scheduler.

A local cluster on 127.0.0.1 (one worker process); the test checks that the jobs
succeed and that the scheduler ran their tasks.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow
ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=True, host="127.0.0.1",
                                  dashboard_address=None, worker_dashboard_address=None) as lc:
        with distributed.Client(lc) as client:
            yield lc.scheduler_address, client


def _tasks_seen(client) -> int:
    return client.run_on_scheduler(lambda dask_scheduler: len(dask_scheduler.task_prefixes))


def test_nightly_on_a_dask_cluster(tmp_path, job_doc, cluster):
    address, client = cluster
    before = _tasks_seen(client)
    jobs = tmp_path / "jobs"
    jobs.mkdir()
    (jobs / "d1.json").write_text(json.dumps(job_doc(name="d1", grid=4, duration=5.0, length=150.0)))
    r = subprocess.run([sys.executable, "-m", "damperopt.api.cli", "nightly", str(jobs), "--results", str(tmp_path / "res"),
                        "--date", "2026-02-01", "--backend", "dask", "--scheduler", address, "--quiet"],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert json.loads((tmp_path / "res" / "2026-02-01" / "d1" / "result.json").read_text())["name"] == "d1"
    assert _tasks_seen(client) > before


def test_service_on_a_dask_cluster(service, helpers, job_doc, cluster):
    address, client = cluster
    s = service(workers=1, backend="dask", scheduler=address)
    with s.client() as c:
        jid = c.post("/v1/jobs", json=job_doc(name="d2", grid=4, duration=5.0, length=150.0, seed=7)).json()["id"]
        done = helpers.wait_status(c, jid, ("succeeded", "failed"), 120)
        assert done["status"] == "succeeded", done["error"]


def test_dask_needs_a_scheduler(tmp_path, service):
    r = subprocess.run([sys.executable, "-m", "damperopt.api.cli", "nightly", str(tmp_path), "--backend", "dask"],
                       cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "DAMPEROPT_SCHEDULER" in r.stderr
    s = service(workers=1, backend="dask", start=False)
    p = subprocess.run([sys.executable, "-m", "damperopt.api.cli", *s.args], env=s.env, cwd=ROOT, capture_output=True,
                       text=True, timeout=60)
    assert p.returncode == 2 and "DAMPEROPT_SCHEDULER" in p.stderr and "Traceback" not in p.stderr
