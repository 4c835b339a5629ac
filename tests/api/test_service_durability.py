"""Durability promises of docs/service.md, through real servers and workers in subprocesses.

Each test runs ``damperopt serve`` / ``damperopt worker`` on 127.0.0.1 with a free port,
a SQLite store in a temporary folder, a 2 s lease, and real quarter-car jobs through
the optimiser's ``run_job``.
"""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import httpx
import pytest

from damperopt.api.service.store import JobStatus, JobStore
from damperopt.optimizer.result import JobResult

pytestmark = pytest.mark.slow


def _store(service) -> JobStore:
    return JobStore(f"sqlite:///{service.results / 'jobs.sqlite3'}")


def _medium(job_doc, name="qc-medium"):
    # long enough (a few seconds) to be caught mid-run
    return job_doc(name=name, grid=11, duration=9.0, length=300.0, points=7)


def _group_alive(pgid: int) -> bool:
    for p in Path("/proc").iterdir():
        if p.name.isdigit():
            try:
                fields = (p / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if fields[0] != "Z" and int(fields[2]) == pgid:
                return True
    return False


def _running_child(c, helpers, jid) -> int:
    helpers.wait_for(lambda: c.get(f"/v1/jobs/{jid}").json()["progress"]["done"] > 0, 60, 0.05,
                     "the job to report progress")
    (pid,) = helpers.wait_for(lambda: helpers.job_children(jid), 10, 0.05, "the job's process")
    return pid


def test_accepted_job_survives_kill9_of_the_server(service, helpers, job_doc):
    s = service(workers=0, api_token="tok")
    with s.client("tok") as c:
        r = c.post("/v1/jobs", json=job_doc(), headers={"Idempotency-Key": "k-1"})
        assert r.status_code == 202
        jid = r.json()["id"]
        # the HTTP errors, through the real server
        assert httpx.get(s.url + "/v1/jobs").status_code == 401
        assert httpx.get(s.url + "/v1/health").status_code == 200
        big = c.post("/v1/jobs", content=b"{" + b" " * (1024 * 1024 + 10) + b"}",
                     headers={"content-type": "application/json"})
        assert big.status_code == 413
        bad = job_doc()
        bad["search"]["parameters"]["c"] = [8000, 1000]
        r = c.post("/v1/jobs", json=bad)
        assert r.status_code == 422 and "search.parameters" in r.json()["detail"]
    s.kill9()  # answered 202, then the server dies without any shutdown
    s2 = service(workers=1, api_token="tok")
    with s2.client("tok") as c:
        again = c.post("/v1/jobs", json=job_doc(), headers={"Idempotency-Key": "k-1"})
        assert again.status_code == 202 and again.json()["id"] == jid
        done = helpers.wait_status(c, jid, "succeeded", 90)
        assert done["attempt"] == 1 and done["progress"]["done"] == done["progress"]["total"]
        result = c.get(f"/v1/jobs/{jid}/result").json()
        assert result["spec_hash"] == done["spec_hash"] and result["name"] == "qc-small"
        JobResult.model_validate(result)  # the route's documented response model
        assert set(c.get(f"/v1/jobs/{jid}/windows").json()) == {"front", "rear"}
        art = result["artifacts"][0]
        assert c.get(f"/v1/jobs/{jid}/artifacts/{art}").content[:4] == b"\x89PNG"
        assert c.get(f"/v1/jobs/{jid}/revalving?format=csv").text.startswith("axle,velocity_m_s")
        assert c.get("/v1/health").json()["workers"] == 1


def test_running_job_survives_kill9_of_the_server(service, helpers, job_doc):
    s = service(workers=1)
    with s.client() as c:
        jid = c.post("/v1/jobs", json=_medium(job_doc)).json()["id"]
        child = _running_child(c, helpers, jid)
    s.kill9()
    # the orphaned attempt stops itself, with its whole process group
    helpers.wait_for(lambda: not _group_alive(child), 10, 0.05, "the orphaned job process to stop")
    s2 = service(workers=1)
    with s2.client() as c:
        done = helpers.wait_status(c, jid, "succeeded", 120)
        assert done["attempt"] == 2
    store = _store(service)
    hist = [(t.from_status, t.to_status, t.reason) for t in store.history(jid)]
    store.dispose()
    assert [h[1] for h in hist] == [JobStatus.QUEUED, JobStatus.RUNNING, JobStatus.QUEUED, JobStatus.RUNNING,
                                    JobStatus.SUCCEEDED]
    assert "lease" in hist[2][2] and "expired" in hist[2][2]
    assert sorted(p.name for p in (service.results / "jobs" / jid).iterdir() if p.is_dir()) == ["attempt-2"]


def test_kill9_of_the_job_process_requeues_then_completes(service, helpers, job_doc):
    s = service(workers=1)
    with s.client() as c:
        jid = c.post("/v1/jobs", json=_medium(job_doc)).json()["id"]
        child = _running_child(c, helpers, jid)
        os.kill(child, signal.SIGKILL)
        done = helpers.wait_status(c, jid, "succeeded", 120)
        assert done["attempt"] == 2 and done["error"] is None
    store = _store(service)
    hist = store.history(jid)
    store.dispose()
    assert [t.to_status for t in hist] == [JobStatus.QUEUED, JobStatus.RUNNING, JobStatus.QUEUED,
                                           JobStatus.RUNNING, JobStatus.SUCCEEDED]
    assert "exited with signal 9" in hist[2].reason


def test_stale_worker_cannot_overwrite_the_newer_attempt(service, helpers, job_doc):
    api = service(workers=0)
    a = service(kind="worker", workers=1)
    with api.client() as c:
        jid = c.post("/v1/jobs", json=_medium(job_doc)).json()["id"]
        _running_child(c, helpers, jid)
        a.p.send_signal(signal.SIGSTOP)  # worker A stalls (its job process runs on)
        try:
            service(kind="worker", workers=1)  # worker B reaps A's expired lease and runs attempt 2
            done = helpers.wait_status(c, jid, "succeeded", 120)
            assert done["attempt"] == 2
            first = c.get(f"/v1/jobs/{jid}/result").json()
        finally:
            a.p.send_signal(signal.SIGCONT)
        # A wakes up with a finished attempt 1 and tries to complete it
        helpers.wait_for(lambda: "completion not accepted (stale)" in a.log.read_text(), 30, 0.1,
                         "worker A to attempt its stale completion")
        assert c.get(f"/v1/jobs/{jid}").json()["status"] == "succeeded"
        assert c.get(f"/v1/jobs/{jid}/result").json() == first
    store = _store(service)
    job, hist = store.get(jid), store.history(jid)
    store.dispose()
    assert job.result_path == f"jobs/{jid}/attempt-2" and job.attempt == 2
    assert [t.to_status for t in hist].count(JobStatus.SUCCEEDED) == 1
    assert not (service.results / "jobs" / jid / "attempt-1").exists()


def test_cancel_queued_running_finished_leaves_no_process(service, helpers, job_doc):
    s = service(workers=1)
    with s.client() as c:
        running = c.post("/v1/jobs", json=_medium(job_doc, "qc-run")).json()["id"]
        queued = c.post("/v1/jobs", json=job_doc(name="qc-queued")).json()["id"]
        r = c.post(f"/v1/jobs/{queued}/cancel")
        assert r.status_code == 200 and r.json()["status"] == "cancelled"
        child = _running_child(c, helpers, running)
        r = c.post(f"/v1/jobs/{running}/cancel")
        assert r.status_code == 202 and r.json()["status"] == "cancelling"
        t0 = time.monotonic()
        helpers.wait_status(c, running, "cancelled", 20)
        assert time.monotonic() - t0 < 5
        assert not _group_alive(child) and helpers.job_children(running) == []
        assert c.post(f"/v1/jobs/{running}/cancel").status_code == 200  # already cancelled
        assert c.get(f"/v1/jobs/{running}/result").json()["status"] == "cancelled"
        small = c.post("/v1/jobs", json=job_doc(name="qc-done")).json()["id"]
        helpers.wait_status(c, small, "succeeded", 60)
        r = c.post(f"/v1/jobs/{small}/cancel")
        assert r.status_code == 409 and r.json()["status"] == "succeeded"
        assert c.delete(f"/v1/jobs/{small}").status_code == 204
        assert not (service.results / "jobs" / small).exists()
        assert helpers.job_children() == [] or all(str(service.results) not in
                                                   Path(f"/proc/{p}/cmdline").read_text()
                                                   for p in helpers.job_children())


def test_job_deadline_kills_the_attempt(service, helpers, job_doc):
    s = service(workers=1, job_timeout_s=1.0)
    with s.client() as c:
        jid = c.post("/v1/jobs", json=_medium(job_doc)).json()["id"]
        done = helpers.wait_status(c, jid, "failed", 30)
        assert done["error"]["code"] == "timeout" and "DAMPEROPT_JOB_TIMEOUT_S" in done["error"]["message"]
        assert helpers.job_children(jid) == []
