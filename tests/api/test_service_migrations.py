"""Alembic migrations of the job store: the baseline equals the pre-migration ``create_all``
schema; a store made by that code, with jobs in it, is upgraded and keeps every row;
concurrent first starts migrate once. SQLite always; PostgreSQL with
DAMPEROPT_TEST_POSTGRES_URL."""

from __future__ import annotations

import threading

import pytest
import sqlalchemy as sa
from alembic.autogenerate import compare_metadata
from alembic.runtime.migration import MigrationContext

from damperopt.api.service import migrations
from damperopt.api.service.store import JobStatus, JobStore, metadata

TABLES = ("jobs", "job_transitions", "workers")


def _legacy_store(url: str) -> None:
    """A store as the code before migrations made it: ``metadata.create_all``, no alembic_version."""
    eng = sa.create_engine(url)
    with eng.begin() as conn:
        metadata.create_all(conn)
    eng.dispose()


def _fill(url: str) -> list[str]:
    """Jobs in every state, written through the store's own API (without migrating)."""
    st = JobStore(url, migrate=False)
    try:
        ids = [st.create_job(name=f"j{i}", spec={"name": f"j{i}", "n": i}, spec_hash=f"{i:064x}",
                             evaluations=10 + i, idempotency_key=f"key-{i}", request_hash="r")[0].id
               for i in range(4)]
        st.worker_heartbeat("w1", 2)
        a = st.claim("w1", 30)
        st.heartbeat(a.id, a.attempt, "w1", 30, (3, 10, "half way"))
        st.complete(a.id, a.attempt, "w1", f"jobs/{a.id}/attempt-1")
        b = st.claim("w1", 30)
        st.fail(b.id, b.attempt, "w1", "error", "RuntimeError: boom")
        st.request_cancel(ids[3])
        return ids
    finally:
        st.dispose()


def _dump(url: str) -> dict[str, list[tuple]]:
    eng = sa.create_engine(url)
    with eng.connect() as conn:
        out = {t: [tuple(r) for r in conn.execute(sa.text(f"SELECT * FROM {t} ORDER BY 1"))] for t in TABLES}
    eng.dispose()
    return out


def _revision(url: str) -> str | None:
    eng = sa.create_engine(url)
    with eng.connect() as conn:
        rev = migrations.current_revision(conn)
    eng.dispose()
    return rev


def _schema_diff(url: str) -> list:
    eng = sa.create_engine(url)
    with eng.connect() as conn:
        diff = compare_metadata(MigrationContext.configure(conn, opts={"compare_type": True}), metadata)
    eng.dispose()
    return diff


def _sqlite_ddl(url: str) -> dict[str, str]:
    eng = sa.create_engine(url)
    with eng.connect() as conn:
        rows = conn.execute(sa.text("SELECT name, sql FROM sqlite_master WHERE sql IS NOT NULL "
                                    "AND name != 'alembic_version'")).all()
    eng.dispose()
    return {name: sql for name, sql in rows}


def _upgrade_keeps_rows(url: str) -> None:
    _legacy_store(url)
    ids = _fill(url)
    before = _dump(url)
    assert _revision(url) is None and len(before["jobs"]) == 4 and len(before["job_transitions"]) >= 9
    st = JobStore(url)  # opening the store migrates
    try:
        assert _revision(url) == migrations.head_revision()
        assert _dump(url) == before
        assert _schema_diff(url) == []
        states = {st.get(i).status for i in ids}
        assert states == {JobStatus.SUCCEEDED, JobStatus.FAILED, JobStatus.QUEUED, JobStatus.CANCELLED}
        done = next(st.get(i) for i in ids if st.get(i).status is JobStatus.SUCCEEDED)
        assert done.progress_message == "done" and done.result_path.endswith("attempt-1")
        # the migrated store keeps working: the queued job is claimed, a new one is created
        assert st.claim("w2", 30).id in ids
        assert st.create_job(name="new", spec={"name": "new"}, spec_hash="f" * 64)[1] is True
    finally:
        st.dispose()
    # a second start changes nothing
    st = JobStore(url)
    st.dispose()
    assert _revision(url) == migrations.head_revision() and len(_dump(url)["jobs"]) == 5


def test_baseline_is_the_create_all_schema_sqlite(tmp_path):
    legacy, migrated = f"sqlite:///{tmp_path / 'legacy.db'}", f"sqlite:///{tmp_path / 'migrated.db'}"
    _legacy_store(legacy)
    JobStore(migrated).dispose()
    assert _sqlite_ddl(migrated) == _sqlite_ddl(legacy)  # the same DDL text, table by table, index by index
    assert set(_sqlite_ddl(legacy)) >= set(TABLES)
    assert _schema_diff(migrated) == []
    assert _revision(migrated) == migrations.head_revision()


def test_legacy_sqlite_store_with_jobs_is_upgraded_and_keeps_them(tmp_path):
    _upgrade_keeps_rows(f"sqlite:///{tmp_path / 'jobs.sqlite3'}")


def test_concurrent_first_starts_migrate_once_sqlite(tmp_path):
    url = f"sqlite:///{tmp_path / 'jobs.sqlite3'}"
    errors: list[BaseException] = []

    def start():
        try:
            JobStore(url).dispose()
        except BaseException as exc:  # noqa: BLE001
            errors.append(exc)

    threads = [threading.Thread(target=start) for _ in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    assert errors == []
    eng = sa.create_engine(url)
    with eng.connect() as conn:
        assert conn.execute(sa.text("SELECT version_num FROM alembic_version")).scalars().all() == [
            migrations.head_revision()]
    eng.dispose()


def test_a_partial_store_is_not_taken_for_a_legacy_one(tmp_path):
    # a half-made store (only some tables) is not mistaken for a pre-migration one
    url = f"sqlite:///{tmp_path / 'odd.db'}"
    eng = sa.create_engine(url)
    with eng.begin() as conn:
        metadata.tables["workers"].create(conn)
    eng.dispose()
    with pytest.raises(sa.exc.OperationalError, match="already exists"):
        JobStore(url)


def test_postgres_baseline_and_upgrade_with_jobs(postgres_url, helpers):
    helpers.reset_postgres(postgres_url)
    try:
        JobStore(postgres_url).dispose()
        assert _schema_diff(postgres_url) == []
        helpers.reset_postgres(postgres_url)
        _upgrade_keeps_rows(postgres_url)
    finally:
        helpers.reset_postgres(postgres_url)
