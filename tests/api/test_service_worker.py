"""The supervisor in-process, on a stand-in job module: verdicts, strict JSON, graceful stop."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from damperopt.api.service.runner import load_runner
from damperopt.api.service.settings import Settings
from damperopt.api.service.store import JobStatus, JobStore
from damperopt.api.service.worker import Supervisor

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]


@pytest.fixture
def rig(tmp_path, helpers, monkeypatch):
    monkeypatch.syspath_prepend(str(HERE))  # the stand-in runner, importable here and in the children
    settings = Settings(results_dir=tmp_path / "results", lease_s=3, heartbeat_s=0.1, poll_s=0.05, max_attempts=2)
    store = JobStore(settings.database)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), str(HERE)]))
    sup = Supervisor(store, settings, slots=2, runner=load_runner("standin_jobs:RUNNER"), env=env).start()

    def submit(**doc):
        return store.create_job(name=doc["name"], spec=doc, spec_hash="h", max_attempts=2)[0].id

    def wait(jid, statuses, timeout=30):
        return helpers.wait_for(lambda: (j := store.get(jid)).status in statuses and j, timeout, 0.05,
                                f"job {jid} to reach {statuses}")

    yield store, settings, sup, submit, wait
    sup.stop()
    store.dispose()


def test_verdicts_and_strict_json(rig):
    store, settings, sup, submit, wait = rig
    ok, nan, err, bad, none = (submit(name="ok"), submit(name="nan", mode="nan"), submit(name="err", mode="error"),
                               submit(name="bad", mode="invalid"), submit(name="none", mode="no_answer"))
    job = wait(nan, {JobStatus.SUCCEEDED})
    text = (settings.results_dir / job.result_path / "result.json").read_text()
    doc = json.loads(text, parse_constant=lambda c: pytest.fail(f"{c} in result.json"))
    assert doc["objective"] is None and doc["windows"]["front"]["c"] == [1.0, None]
    assert wait(ok, {JobStatus.SUCCEEDED}).progress_done == 4
    e = wait(err, {JobStatus.FAILED})
    assert e.error_code == "error" and "the model diverged" in e.error_message
    b = wait(bad, {JobStatus.FAILED})
    assert b.error_code == "invalid_job" and "scenarios.0.speed" in b.error_message
    # the runner's declared failure type, not a name or a message, makes it job_failed
    n = wait(none, {JobStatus.FAILED})
    assert n.error_code == "job_failed" and "StandinFailure" in n.error_message
    # the failed attempt's traceback is in its log
    assert "RuntimeError" in (settings.results_dir / "jobs" / err / "attempt-1.log").read_text()
    assert sorted(p.name for p in (settings.results_dir / "jobs" / ok).iterdir()) == ["attempt-1", "attempt-1.log"]


def test_progress_is_written_while_running(rig, helpers):
    store, _, _, submit, wait = rig
    jid = submit(name="slow", seconds=0.4)
    j = helpers.wait_for(lambda: (x := store.get(jid)).progress_message.startswith("step") and x, 10, 0.05,
                         "progress in the store")
    assert j.status is JobStatus.RUNNING and j.progress_total == 4 and 0 <= j.progress_done < 4
    assert wait(jid, {JobStatus.SUCCEEDED}).progress_done == 4


def test_graceful_stop_gives_the_job_back_uncounted(rig, helpers):
    store, _, sup, submit, wait = rig
    jid = submit(name="long", seconds=5)
    wait(jid, {JobStatus.RUNNING})
    pids = helpers.wait_for(lambda: helpers.job_children(jid), 10, 0.05, "the job process")
    sup.stop()
    j = store.get(jid)
    assert j.status is JobStatus.QUEUED and j.attempt == 1 and store.live_workers(60) == 0
    assert helpers.job_children(jid) == [] and all(not Path(f"/proc/{p}").exists() or
                                                   "Z" in Path(f"/proc/{p}/stat").read_text().split()[2]
                                                   for p in pids)
    assert store.history(jid)[-1].reason == "worker shut down"


def test_runner_entry_point_is_checked_at_start(tmp_path, monkeypatch):
    from damperopt.api.service.runner import JobRunner
    from damperopt.errors import InputError

    monkeypatch.syspath_prepend(str(HERE))
    for bad, says in [("standin_jobs", "package.module:attribute"), ("standin_jobs:NOPE", "NoneType"),
                      ("standin_jobs:NOT_A_RUNNER", "function"), ("no_such_module_x:RUNNER", "cannot import")]:
        with pytest.raises(InputError, match=says):
            load_runner(bad)
    settings = Settings(results_dir=tmp_path / "results")
    store = JobStore(settings.database)
    try:
        inline = JobRunner(parse=dict, spec_hash=str, count_evaluations=len, run=lambda *a, **k: {})
        with pytest.raises(InputError, match="entry point"):  # a child process could not find it
            Supervisor(store, settings, runner=inline)
    finally:
        store.dispose()


def test_job_children_leave_a_core_to_the_api():
    from damperopt.api.service.worker import child_environment, child_threads

    assert child_threads(1, cpus=2) == 1 and child_threads(2, cpus=2) == 1
    assert child_threads(1, cpus=8) == 7 and child_threads(3, cpus=8) == 2
    env = child_environment({"PATH": "/bin", "DAMPEROPT_API_TOKEN": "secret", "OMP_NUM_THREADS": "4"}, threads=1)
    assert env["NUMBA_NUM_THREADS"] == "1" and env["OPENBLAS_NUM_THREADS"] == "1"
    assert env["OMP_NUM_THREADS"] == "4"  # what the operator set is kept
    assert "DAMPEROPT_API_TOKEN" not in env
