"""Fault injection through real servers (``damperopt serve`` in a subprocess): a read-only
and a full disk under the job store and the results folder (a small tmpfs mounted by the
test, where the platform allows it: root in a container may; elsewhere the tests skip, and
the in-process shim of test_hardening_inputs covers the store's side), recovery without a
restart, storage faults reported as ``error.code = "storage"``, a finished result kept,
exposure refused, and a job child's environment without the token.
"""

from __future__ import annotations

import errno
import os
import subprocess
import sys
import uuid
from pathlib import Path

import httpx
import pytest

from damperopt.api.service.runner import load_runner
from damperopt.api.service.settings import Settings
from damperopt.api.service.store import JobStatus, JobStore
from damperopt.api.service.worker import Supervisor

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]


#: Free space a worker needs to claim a job, for these 16 MiB disks [bytes].
MIN_FREE = 1024 ** 2


def _mount(cmd: list[str]) -> None:
    subprocess.run(cmd, check=True, capture_output=True, timeout=20)


@pytest.fixture
def disk(tmp_path):
    """A 16 MiB tmpfs: ``.path``, ``.readonly()``, ``.writable()``, ``.fill()``, ``.unfill()``."""
    mnt = tmp_path / "disk"
    mnt.mkdir()
    try:
        _mount(["mount", "-t", "tmpfs", "-o", "size=16m", "tmpfs", str(mnt)])
    except (subprocess.CalledProcessError, FileNotFoundError, subprocess.TimeoutExpired) as exc:
        pytest.skip(f"cannot mount a tmpfs here ({exc}); the storage-layer shim tests cover the store")

    class Disk:
        path = mnt
        filler = mnt / "filler"

        def readonly(self):
            _mount(["mount", "-o", "remount,ro", str(mnt)])

        def writable(self):
            _mount(["mount", "-o", "remount,rw", str(mnt)])

        def fill(self):
            fd = os.open(self.filler, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
            try:
                while True:
                    os.write(fd, b"\0" * 65536)
            except OSError as exc:
                assert exc.errno == errno.ENOSPC
            finally:
                os.close(fd)

        def unfill(self):
            self.filler.unlink()

    d = Disk()
    yield d
    subprocess.run(["umount", "-l", str(mnt)], capture_output=True, timeout=20)


def _store_down(r: httpx.Response, reason: str) -> bool:
    return r.status_code == 503 and int(r.headers["retry-after"]) > 0 and reason in r.json()["reason"]


@pytest.mark.slow
def test_full_disk_is_503_and_heals_without_restart(service, disk, job_doc, helpers):
    results = disk.path / "results"
    s = service(workers=1, database=f"sqlite:///{results / 'jobs.sqlite3'}", results_dir=results,
                min_free_bytes=MIN_FREE)
    with s.client() as c:
        assert c.post("/v1/jobs", json=job_doc(name="before")).status_code == 202
        disk.fill()
        statuses = [c.post("/v1/jobs", json=job_doc(name=f"full-{i}")) for i in range(20)]
        refused = [r for r in statuses if r.status_code != 202]
        assert refused and all(_store_down(r, "disk is full") for r in refused), [r.text for r in refused]
        h = c.get("/v1/health").json()
        assert h["status"] == "degraded" and h["free_bytes"] < 1024 ** 2, h
        disk.unfill()
        r = c.post("/v1/jobs", json=job_doc(name="after"))
        assert r.status_code == 202, r.text
        done = helpers.wait_status(c, r.json()["id"], {"succeeded", "failed"}, timeout=60)
        assert done["status"] == "succeeded", done


@pytest.mark.slow
def test_unwritable_results_folder_holds_the_queue_until_it_heals(service, disk, job_doc, helpers, tmp_path):
    """The store is writable but the results disk is not: no job is claimed (its completion
    could not be recorded), health says why; when the disk is back the job runs."""
    results = disk.path / "results"
    results.mkdir()
    s = service(workers=1, database=f"sqlite:///{tmp_path / 'jobs.sqlite3'}", results_dir=results,
                min_free_bytes=MIN_FREE)
    with s.client() as c:
        disk.readonly()
        jid = c.post("/v1/jobs", json=job_doc()).json()["id"]
        helpers.wait_for(lambda: "results" in " ".join(c.get("/v1/health").json()["reasons"]) or None, 10, 0.2,
                         "health to name the results folder")
        import time
        time.sleep(1.5)
        assert c.get(f"/v1/jobs/{jid}").json()["status"] == "queued"
        disk.writable()
        done = helpers.wait_status(c, jid, {"succeeded", "failed"}, timeout=60)
        assert done["status"] == "succeeded" and done["attempt"] == 1, done


@pytest.fixture
def rig(tmp_path, helpers, monkeypatch):
    monkeypatch.syspath_prepend(str(HERE))
    made = []

    def make(results: Path, **env_extra):
        settings = Settings(results_dir=results, database_url=f"sqlite:///{tmp_path / f'{uuid.uuid4().hex}.db'}",
                            lease_s=3, heartbeat_s=0.1, poll_s=0.05, max_attempts=2, min_free_bytes=0)
        store = JobStore(settings.database)
        env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), str(HERE)]), **env_extra)
        sup = Supervisor(store, settings, slots=1, runner=load_runner("standin_jobs:RUNNER"), env=env).start()
        made.append((sup, store))

        def submit(**doc):
            return store.create_job(name=doc["name"], spec=doc, spec_hash="h", max_attempts=2)[0].id

        def wait(jid, statuses, timeout=30):
            return helpers.wait_for(lambda: (j := store.get(jid)).status in statuses and j, timeout, 0.05,
                                    f"job {jid} to reach {statuses}")

        return store, sup, submit, wait

    yield make
    for sup, store in made:
        sup.stop()
        store.dispose()


@pytest.mark.slow
def test_a_disk_filled_mid_run_is_a_storage_error(rig, disk):
    """The results disk fills while a job runs: its result cannot be written, and the job
    ends ``failed`` with ``error.code = "storage"`` (path relative to the results root, errno),
    not ``worker_lost`` after three reruns."""
    store, sup, submit, wait = rig(disk.path / "results")
    jid = submit(name="full", seconds=0.4, mode="big")
    wait(jid, {JobStatus.RUNNING})
    disk.fill()
    try:
        job = wait(jid, {JobStatus.FAILED, JobStatus.SUCCEEDED}, timeout=30)
    finally:
        disk.unfill()
    assert job.status is JobStatus.FAILED and job.error_code == "storage", (job.error_code, job.error_message)
    assert job.error_message.startswith(f"jobs/{jid}/.tmp-attempt-1-"), job.error_message
    assert "[Errno 28]" in job.error_message and str(disk.path) not in job.error_message
    assert job.attempt == 1


@pytest.mark.slow
def test_a_finished_result_is_kept_when_it_cannot_be_moved(rig, tmp_path, monkeypatch):
    import damperopt.api.service.worker as worker

    real = os.rename

    def rename(src, dst):
        if Path(dst).name.startswith("attempt-"):
            raise OSError(errno.EROFS, "Read-only file system", str(dst))
        return real(src, dst)

    monkeypatch.setattr(worker.os, "rename", rename)
    store, sup, submit, wait = rig(tmp_path / "results")
    jid = submit(name="kept")
    job = wait(jid, {JobStatus.SUCCEEDED, JobStatus.FAILED})
    assert job.status is JobStatus.SUCCEEDED, (job.error_code, job.error_message)
    assert ".tmp-attempt-1-" in job.result_path
    assert (tmp_path / "results" / job.result_path / "result.json").is_file()


@pytest.mark.slow
def test_a_job_child_gets_a_minimal_environment(rig, tmp_path):
    store, sup, submit, wait = rig(tmp_path / "results", DAMPEROPT_API_TOKEN="s3cret",
                                   DAMPEROPT_DATABASE_URL="postgresql://u:pw@db/x", AWS_SECRET_ACCESS_KEY="k")
    jid = submit(name="env", mode="env")
    job = wait(jid, {JobStatus.SUCCEEDED, JobStatus.FAILED})
    assert job.status is JobStatus.SUCCEEDED, job.error_message
    import json

    seen = json.loads((tmp_path / "results" / job.result_path / "result.json").read_text())["env"]
    assert "PATH" in seen and "PYTHONPATH" in seen
    assert not {"DAMPEROPT_API_TOKEN", "DAMPEROPT_DATABASE_URL", "AWS_SECRET_ACCESS_KEY"} & set(seen)


def _serve(args: list[str], env: dict, timeout: float = 20) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "damperopt.api.cli", "serve", *args], env=env, capture_output=True,
                          text=True, timeout=timeout, cwd=str(ROOT))


def _free_port() -> int:
    import socket

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _env(tmp_path: Path, **extra) -> dict:
    env = {k: v for k, v in os.environ.items() if not k.startswith("DAMPEROPT_")}
    env.update(DAMPEROPT_RESULTS_DIR=str(tmp_path / "results"), PYTHONPATH=str(ROOT), **extra)
    return env


@pytest.mark.slow
def test_exposure_without_a_token_is_refused(tmp_path):
    port = str(_free_port())
    r = subprocess.run([sys.executable, "-m", "damperopt.api.cli", "serve", "--host", "0.0.0.0", "--port", port,
                        "--workers", "0"], env=_env(tmp_path), capture_output=True, text=True, timeout=60,
                       cwd=str(ROOT))
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert "--host = '0.0.0.0'" in r.stderr and "DAMPEROPT_API_TOKEN" in r.stderr and "--insecure" in r.stderr


@pytest.mark.slow
@pytest.mark.parametrize("insecure", [True, False])
def test_insecure_exposure_warns_at_every_start(tmp_path, helpers, insecure):
    port = _free_port()
    extra = {} if insecure else {"DAMPEROPT_API_TOKEN": "t0ken"}
    log = tmp_path / "serve.log"
    args = ["serve", "--host", "0.0.0.0", "--port", str(port), "--workers", "0"] + (["--insecure"] if insecure else [])
    with open(log, "wb") as fh:
        p = subprocess.Popen([sys.executable, "-m", "damperopt.api.cli", *args], env=_env(tmp_path, **extra),
                             stdout=fh, stderr=subprocess.STDOUT, cwd=str(ROOT))
    try:
        def up():
            assert p.poll() is None, log.read_text()
            try:
                return httpx.get(f"http://127.0.0.1:{port}/v1/health", timeout=1).status_code == 200
            except httpx.HTTPError:
                return False
        helpers.wait_for(up, 30, 0.1, "the server")
        assert httpx.get(f"http://127.0.0.1:{port}/v1/health", headers={"host": "evil.example"}).status_code == 400
    finally:
        p.terminate()
        p.wait(20)
    warned = "WITHOUT a token (--insecure)" in log.read_text()
    assert warned is insecure, log.read_text()


@pytest.mark.slow
def test_a_completion_the_store_cannot_take_is_retried_not_rerun(rig, tmp_path):
    """The store turns read-only while the attempt finishes (the in-process storage shim): the
    supervisor keeps the result and retries the completion; once the store heals the job is
    ``succeeded`` at attempt 1 (before: run three times, then ``worker_lost``)."""
    import importlib.util
    import time

    spec = importlib.util.spec_from_file_location("_hi", HERE / "test_hardening_inputs.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    store, sup, submit, wait = rig(tmp_path / "results")
    shim = mod.ReadOnlyShim(store)
    jid = submit(name="late", seconds=0.15)
    wait(jid, {JobStatus.RUNNING})
    shim.on = True
    time.sleep(1.6)  # the child finishes meanwhile; every write fails (within the 3 s lease)
    shim.on = False
    job = wait(jid, {JobStatus.SUCCEEDED, JobStatus.FAILED, JobStatus.QUEUED}, timeout=20)
    assert job.status is JobStatus.SUCCEEDED and job.attempt == 1, (job.status, job.error_message)
    assert [t.to_status for t in store.history(jid)].count(JobStatus.RUNNING) == 1
    assert (tmp_path / "results" / job.result_path / "result.json").is_file()
