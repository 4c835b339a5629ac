"""The job store: transitions, idempotency, claims, leases, fencing, reaping, listing.

Every test runs against SQLite and against a real PostgreSQL server (see conftest).
A fake clock drives the leases, so nothing here sleeps.
"""

from __future__ import annotations

import threading

import pytest
import sqlalchemy as sa

from damperopt.api.service.store import (TERMINAL, TRANSITIONS, CancelOutcome, JobStatus, JobStore, TransitionError)
from damperopt.errors import InputError

S = JobStatus


class Clock:
    def __init__(self, t: float = 1_800_000_000.0):
        self.t = t

    def __call__(self) -> float:
        return self.t


@pytest.fixture(params=["sqlite", "postgresql"])
def store(request, tmp_path):
    clock = Clock()
    if request.param == "sqlite":
        url = f"sqlite:///{tmp_path / 'jobs.sqlite3'}"
    else:
        url = request.getfixturevalue("postgres_url")
        request.getfixturevalue("helpers").reset_postgres(url)
    st = JobStore(url, clock=clock)
    st.test_clock = clock
    yield st
    st.dispose()


def _new(store, name="a", key=None, body="b", spec=None):
    return store.create_job(name=name, spec=spec or {"name": name}, spec_hash="h" * 64, evaluations=10,
                            idempotency_key=key, request_hash=body, max_attempts=2)


def test_status_enum_matches_the_database(store):
    with store.engine.connect() as c:
        if store.dialect == "postgresql":
            vals = c.execute(sa.text("SELECT unnest(enum_range(NULL::job_status))::text")).scalars().all()
            assert vals == [s.value for s in JobStatus]
        else:
            sql = c.execute(sa.text("SELECT sql FROM sqlite_master WHERE name='jobs'")).scalar_one()
            assert "CHECK (status IN ('queued', 'running', 'cancelling', 'succeeded', 'failed', 'cancelled'))" in sql
            assert c.execute(sa.text("PRAGMA journal_mode")).scalar_one() == "wal"
            assert c.execute(sa.text("PRAGMA synchronous")).scalar_one() == 2  # FULL
            assert c.execute(sa.text("PRAGMA busy_timeout")).scalar_one() >= 1000
    with pytest.raises(sa.exc.DBAPIError):  # the database itself refuses any other value
        with store.engine.begin() as c:
            c.execute(sa.text(
                "INSERT INTO jobs (id, name, status, spec, spec_hash, attempt, max_attempts, progress_done, "
                "progress_total, progress_message, created_at, updated_at) "
                "VALUES ('x', 'x', 'exploded', '{}', 'h', 0, 1, 0, 0, '', 0, 0)"))

def test_transition_table_is_closed():
    assert all(not TRANSITIONS[s] for s in TERMINAL)
    assert set(TRANSITIONS) == set(JobStatus)


def test_create_is_committed_and_recorded(store):
    job, created = _new(store)
    assert created and job.status is S.QUEUED and job.attempt == 0
    other = JobStore(store.url)  # another connection pool sees it: committed
    assert other.get(job.id).status is S.QUEUED
    other.dispose()
    assert [(t.from_status, t.to_status) for t in store.history(job.id)] == [(None, S.QUEUED)]


def test_idempotency_key(store):
    a, created = _new(store, key="k1", body="x")
    b, again = _new(store, key="k1", body="x")
    assert created and not again and a.id == b.id
    with pytest.raises(InputError, match="Idempotency-Key = 'k1': already used"):
        _new(store, key="k1", body="y")
    c, created = _new(store, key="k2", body="x")
    assert created and c.id != a.id


def test_full_life_with_fencing(store):
    job, _ = _new(store)
    got = store.claim("w1", lease_s=10)
    assert got.id == job.id and got.status is S.RUNNING and got.attempt == 1 and got.worker_id == "w1"
    assert store.claim("w2", lease_s=10) is None
    assert store.heartbeat(job.id, 1, "w1", 10, (3, 10, "x")) is S.RUNNING
    assert store.get(job.id).progress_done == 3
    assert store.heartbeat(job.id, 1, "w2", 10) is None  # not the holder
    assert store.heartbeat(job.id, 0, "w1", 10) is None  # not the attempt
    done = store.complete(job.id, 1, "w1", "jobs/x/attempt-1")
    assert done.status is S.SUCCEEDED and done.result_path == "jobs/x/attempt-1" and done.finished_at
    assert store.complete(job.id, 1, "w1", "again") is None  # no second completion
    assert [t.to_status for t in store.history(job.id)] == [S.QUEUED, S.RUNNING, S.SUCCEEDED]


def test_stale_worker_cannot_overwrite_a_newer_attempt(store):
    job, _ = _new(store)
    store.claim("old", lease_s=5)
    store.test_clock.t += 6  # the old worker stalls past its lease
    (reaped,) = store.reap()
    assert reaped.status is S.QUEUED and reaped.worker_id is None
    new = store.claim("new", lease_s=5)
    assert new.attempt == 2
    # the old worker wakes up: every write with its token is refused
    assert store.heartbeat(job.id, 1, "old", 5) is None
    assert store.complete(job.id, 1, "old", "jobs/x/attempt-1") is None
    assert store.fail(job.id, 1, "old", "error", "boom") is None
    assert store.release(job.id, 1, "old", "gone") is None
    assert store.complete(job.id, 2, "new", "jobs/x/attempt-2").result_path == "jobs/x/attempt-2"
    assert store.complete(job.id, 1, "old", "jobs/x/attempt-1") is None
    assert store.get(job.id).result_path == "jobs/x/attempt-2"


def test_reaper_gives_up_after_max_attempts(store):
    job, _ = _new(store)  # max_attempts = 2
    for attempt in (1, 2):
        assert store.claim("w", lease_s=5).attempt == attempt
        assert store.reap() == []  # lease still valid
        store.test_clock.t += 5.5
        (r,) = store.reap()
    assert r.status is S.FAILED and r.error_code == "worker_lost" and "max_attempts = 2" in r.error_message
    assert [t.to_status for t in store.history(job.id)] == [S.QUEUED, S.RUNNING, S.QUEUED, S.RUNNING, S.FAILED]


def test_release_by_live_worker(store):
    job, _ = _new(store)
    store.claim("w", 5)
    assert store.release(job.id, 1, "w", "child died").status is S.QUEUED
    store.claim("w", 5)
    assert store.release(job.id, 2, "w", "child died").status is S.FAILED  # attempts used up
    job2, _ = _new(store, name="b")
    store.claim("w", 5)
    store.release(job2.id, 1, "w", "shutdown", count_attempt=False)
    store.claim("w", 5)
    assert store.release(job2.id, 2, "w", "shutdown", count_attempt=False).status is S.QUEUED


def test_cancel_semantics(store):
    q, _ = _new(store, name="q")
    outcome, job = store.request_cancel(q.id)
    assert outcome is CancelOutcome.CANCELLED and job.status is S.CANCELLED
    assert store.request_cancel(q.id)[0] is CancelOutcome.ALREADY
    r, _ = _new(store, name="r")
    store.claim("w", 5)
    outcome, job = store.request_cancel(r.id)
    assert outcome is CancelOutcome.CANCELLING and job.status is S.CANCELLING
    assert store.heartbeat(r.id, 1, "w", 5) is S.CANCELLING  # the worker learns of it
    assert store.mark_cancelled(r.id, 1, "w").status is S.CANCELLED
    f, _ = _new(store, name="f")
    store.claim("w", 5)
    store.fail(f.id, 1, "w", "error", "boom")
    assert store.request_cancel(f.id)[0] is CancelOutcome.FINISHED
    assert store.request_cancel("0" * 32) is None
    # a cancel that races the completion: the job ends cancelled, not succeeded
    c, _ = _new(store, name="c")
    store.claim("w", 5)
    store.request_cancel(c.id)
    assert store.complete(c.id, 1, "w", "p").status is S.CANCELLED
    # a cancelling job whose worker vanished ends cancelled, not queued
    d, _ = _new(store, name="d")
    store.claim("w", 5)
    store.request_cancel(d.id)
    store.test_clock.t += 10
    assert [j.status for j in store.reap()] == [S.CANCELLED]


def test_delete_only_finished(store):
    job, _ = _new(store)
    with pytest.raises(TransitionError, match="queued"):
        store.delete(job.id)
    store.request_cancel(job.id)
    assert store.delete(job.id).id == job.id
    assert store.get(job.id) is None and store.history(job.id) == []
    assert store.delete(job.id) is None


def test_list_newest_first_with_filter_and_cursor(store):
    ids = [_new(store, name=f"j{i}")[0].id for i in range(7)]
    store.request_cancel(ids[1])
    page, cur = store.list(limit=3)
    assert [j.id for j in page] == ids[::-1][:3] and cur
    page2, cur2 = store.list(limit=3, cursor=cur)
    page3, cur3 = store.list(limit=3, cursor=cur2)
    assert [j.id for j in page + page2 + page3] == ids[::-1] and cur3 is None
    assert [j.id for j in store.list(status=S.CANCELLED)[0]] == [ids[1]]
    with pytest.raises(InputError, match="cursor"):
        store.list(cursor="abc")


def test_concurrent_claims_take_each_job_once(store):
    n = 12
    for i in range(n):
        _new(store, name=f"j{i}")
    got: list[str] = []
    lock = threading.Lock()

    def worker(w):
        while True:
            j = store.claim(f"w{w}", 30)
            if j is None:
                return
            with lock:
                got.append(j.id)

    threads = [threading.Thread(target=worker, args=(w,)) for w in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(got) == n and len(set(got)) == n


def test_worker_registry(store):
    store.worker_heartbeat("w1", 2)
    store.worker_heartbeat("w2", 1)
    assert store.live_workers(30) == 3
    store.test_clock.t += 60
    store.worker_heartbeat("w2", 1)
    assert store.live_workers(30) == 1
    store.worker_gone("w2")
    assert store.live_workers(30) == 0
