"""The durable job store: SQLAlchemy over SQLite (default) or PostgreSQL.

A job is a row of ``jobs``; its life is a sequence of explicit transitions, each
recorded in ``job_transitions`` in the same transaction as the change::

    queued ──claim──▶ running ──complete──▶ succeeded
      │                 │  │ └──fail──────▶ failed      (error, timeout, worker_lost)
      │                 │  └──release────▶ queued      (lease expired / child died, attempts left)
      │                 └──cancel──▶ cancelling ──▶ cancelled   (once the work has stopped)
      └──cancel──▶ cancelled

Concurrency and durability:

* SQLite: WAL journal, ``synchronous=FULL`` (a commit survives power loss), a busy
  timeout, and every read-then-write transaction opened with ``BEGIN IMMEDIATE`` so two
  writers never interleave between their read and their write.
* PostgreSQL (``postgresql+psycopg://``): the same code; rows are locked with
  ``SELECT ... FOR UPDATE`` and claims skip rows another worker holds
  (``FOR UPDATE SKIP LOCKED``), so many workers on many machines share one queue.
* Fencing: a claim increments ``attempt``; the attempt number is the fencing token.
  Heartbeats, progress, completion and failure are accepted only from the worker that
  holds the current attempt of a job in a live state, so a worker whose lease expired
  can never overwrite the result of a newer attempt.
* Schema: Alembic migrations (``migrations/``), applied when a store is opened; a
  database made before migrations (by ``create_all``) is recognised and stamped at
  the baseline.
* Leases: a claimed job carries ``lease_expires_at``; its worker renews it. The reaper
  returns jobs with expired leases to ``queued`` while ``attempt < max_attempts``,
  after that ``failed`` with ``error.code = "worker_lost"``.
"""

from __future__ import annotations

import enum
import json
import os
import socket
import time
import uuid
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import sqlalchemy as sa
from sqlalchemy.engine import Connection, Engine

from damperopt.errors import InputError
from damperopt.jsonio import canonical_json

__all__ = [
    "JobStatus", "JobRecord", "Transition", "JobStore", "TRANSITIONS", "TERMINAL", "LIVE",
    "CancelOutcome", "TransitionError", "StoreUnavailable", "QueueFull", "storage_reason",
]


class JobStatus(str, enum.Enum):
    """A job's state; the database column's enum has exactly these values."""

    QUEUED = "queued"
    RUNNING = "running"
    CANCELLING = "cancelling"
    SUCCEEDED = "succeeded"
    FAILED = "failed"
    CANCELLED = "cancelled"


S = JobStatus
#: Every allowed transition; anything else raises :class:`TransitionError`.
TRANSITIONS: dict[JobStatus, frozenset[JobStatus]] = {
    S.QUEUED: frozenset({S.RUNNING, S.CANCELLED}),
    S.RUNNING: frozenset({S.SUCCEEDED, S.FAILED, S.CANCELLING, S.QUEUED}),
    S.CANCELLING: frozenset({S.CANCELLED}),
    S.SUCCEEDED: frozenset(),
    S.FAILED: frozenset(),
    S.CANCELLED: frozenset(),
}
TERMINAL = frozenset({S.SUCCEEDED, S.FAILED, S.CANCELLED})
LIVE = frozenset({S.QUEUED, S.RUNNING, S.CANCELLING})
#: States in which a worker holds the job (and its lease).
HELD = frozenset({S.RUNNING, S.CANCELLING})


class TransitionError(RuntimeError):
    """A transition that :data:`TRANSITIONS` does not allow."""


class StoreUnavailable(RuntimeError):
    """The database cannot be used now (read-only, full, unreachable, busy): retry later.

    The pool has been reset, so the next call opens fresh connections and succeeds
    as soon as the fault clears. ``reason`` says what it is, in a few words.
    """

    def __init__(self, reason: str, detail: str = ""):
        super().__init__(f"job store unavailable: {reason}" + (f" ({detail})" if detail else ""))
        self.reason = reason


#: Database error texts (SQLite's, PostgreSQL's) and what they mean.
_REASONS = (
    ("readonly", "the database is read-only"),
    ("read-only", "the database is read-only"),
    ("disk is full", "the disk is full"),
    ("no space", "the disk is full"),
    ("disk i/o", "disk I/O error"),
    ("unable to open", "the database cannot be opened"),
    ("locked", "the database is busy"),
    ("connection", "the database is unreachable"),
    ("server closed", "the database is unreachable"),
    ("terminating", "the database is unreachable"),
)


def storage_reason(exc: BaseException) -> str | None:
    """What a database error means for its availability (``None``: not an availability fault)."""
    if isinstance(exc, sa.exc.IntegrityError):
        return None
    if not isinstance(exc, (sa.exc.OperationalError, sa.exc.InterfaceError, sa.exc.DatabaseError)):
        return None
    text = str(getattr(exc, "orig", exc)).lower()
    for key, reason in _REASONS:
        if key in text:
            return reason
    if isinstance(exc, (sa.exc.OperationalError, sa.exc.InterfaceError)) or getattr(exc, "connection_invalidated",
                                                                                      False):
        return "the database failed"
    return None


class CancelOutcome(str, enum.Enum):
    CANCELLED = "cancelled"          # was queued: now cancelled (200)
    CANCELLING = "cancelling"        # was running: the worker stops it (202)
    ALREADY = "already"              # was already cancelled (200)
    FINISHED = "finished"            # succeeded or failed: nothing to cancel (409)


#: The schema the store's queries use. It changes only together with a new revision
#: under ``migrations/versions/`` (a test checks the migrated database equals it).
metadata = sa.MetaData()
status_type = sa.Enum(
    JobStatus, name="job_status", values_callable=lambda e: [m.value for m in e],
    create_constraint=True, validate_strings=True, metadata=metadata,
)

jobs = sa.Table(
    "jobs", metadata,
    sa.Column("seq", sa.Integer, primary_key=True, autoincrement=True),
    sa.Column("id", sa.String(32), nullable=False, unique=True),
    sa.Column("name", sa.String(64), nullable=False),
    sa.Column("status", status_type, nullable=False),
    sa.Column("spec", sa.Text, nullable=False),
    sa.Column("spec_hash", sa.String(64), nullable=False, index=True),
    sa.Column("idempotency_key", sa.String(255), nullable=True, unique=True),
    sa.Column("request_hash", sa.String(64), nullable=True),
    sa.Column("evaluations", sa.Integer, nullable=True),
    sa.Column("attempt", sa.Integer, nullable=False, default=0),
    sa.Column("max_attempts", sa.Integer, nullable=False),
    sa.Column("worker_id", sa.String(80), nullable=True),
    sa.Column("lease_expires_at", sa.Float, nullable=True),
    sa.Column("progress_done", sa.Integer, nullable=False, default=0),
    sa.Column("progress_total", sa.Integer, nullable=False, default=0),
    sa.Column("progress_message", sa.Text, nullable=False, default=""),
    sa.Column("error_code", sa.String(40), nullable=True),
    sa.Column("error_message", sa.Text, nullable=True),
    sa.Column("result_path", sa.String(255), nullable=True),
    sa.Column("created_at", sa.Float, nullable=False),
    sa.Column("started_at", sa.Float, nullable=True),
    sa.Column("updated_at", sa.Float, nullable=False),
    sa.Column("finished_at", sa.Float, nullable=True),
    sa.Index("ix_jobs_status_seq", "status", "seq"),
)

transitions = sa.Table(
    "job_transitions", metadata,
    sa.Column("seq", sa.Integer, primary_key=True, autoincrement=True),
    sa.Column("job_id", sa.String(32), nullable=False, index=True),
    sa.Column("from_status", status_type, nullable=True),
    sa.Column("to_status", status_type, nullable=False),
    sa.Column("attempt", sa.Integer, nullable=False),
    sa.Column("worker_id", sa.String(80), nullable=True),
    sa.Column("reason", sa.Text, nullable=False, default=""),
    sa.Column("at", sa.Float, nullable=False),
)

workers = sa.Table(
    "workers", metadata,
    sa.Column("id", sa.String(80), primary_key=True),
    sa.Column("host", sa.String(255), nullable=False),
    sa.Column("pid", sa.Integer, nullable=False),
    sa.Column("slots", sa.Integer, nullable=False),
    sa.Column("started_at", sa.Float, nullable=False),
    sa.Column("heartbeat_at", sa.Float, nullable=False),
)


@dataclass(frozen=True)
class JobRecord:
    """One job as stored; immutable (a transition returns a new record)."""

    seq: int
    id: str
    name: str
    status: JobStatus
    spec: str
    spec_hash: str
    idempotency_key: str | None
    request_hash: str | None
    evaluations: int | None
    attempt: int
    max_attempts: int
    worker_id: str | None
    lease_expires_at: float | None
    progress_done: int
    progress_total: int
    progress_message: str
    error_code: str | None
    error_message: str | None
    result_path: str | None
    created_at: float
    started_at: float | None
    updated_at: float
    finished_at: float | None

    @classmethod
    def from_row(cls, row: Any) -> "JobRecord":
        m = dict(row._mapping)
        m["status"] = JobStatus(m["status"])
        return cls(**m)

    def spec_data(self) -> dict:
        return json.loads(self.spec)

    @property
    def terminal(self) -> bool:
        return self.status in TERMINAL


@dataclass(frozen=True)
class Transition:
    job_id: str
    from_status: JobStatus | None
    to_status: JobStatus
    attempt: int
    worker_id: str | None
    reason: str
    at: float


class QueueFull(RuntimeError):
    """A submission beyond the queue limits (429)."""


def _submitted(client: str | None) -> str:
    return "submitted" if client is None else f"submitted by {client[:200]}"


def new_worker_id() -> str:
    return f"{socket.gethostname()[:40]}-{os.getpid()}-{uuid.uuid4().hex[:8]}"


def _sqlite_pragmas(dbapi_connection, _record) -> None:
    # Autocommit at the driver level: SQLAlchemy's "begin" hook emits BEGIN itself.
    dbapi_connection.isolation_level = None
    cur = dbapi_connection.cursor()
    cur.execute("PRAGMA journal_mode=WAL")
    cur.execute("PRAGMA synchronous=FULL")
    cur.execute("PRAGMA busy_timeout=30000")
    cur.execute("PRAGMA foreign_keys=ON")
    cur.close()


def _sqlite_begin(conn: Connection) -> None:
    mode = conn.get_execution_options().get("sqlite_begin", "DEFERRED")
    conn.exec_driver_sql(f"BEGIN {mode}")


def make_engine(url: str) -> Engine:
    """An engine for ``url`` configured for durability (see the module docstring)."""
    u = sa.engine.make_url(url)
    if u.get_backend_name() == "sqlite":
        if u.database and u.database != ":memory:":
            os.makedirs(os.path.dirname(os.path.abspath(u.database)), exist_ok=True)
        engine = sa.create_engine(
            u, connect_args={"check_same_thread": False, "timeout": 30},
            pool_size=8, max_overflow=32, pool_timeout=60,
        )
        sa.event.listen(engine, "connect", _sqlite_pragmas)
        sa.event.listen(engine, "begin", _sqlite_begin)
        return engine
    if u.get_backend_name() == "postgresql":
        return sa.create_engine(u, pool_pre_ping=True, pool_size=8, max_overflow=32, pool_timeout=60)
    raise InputError(
        f"database = {url!r}: unsupported; must be sqlite:///PATH or postgresql+psycopg://USER@HOST/DB",
        field="database",
    )


class JobStore:
    """All job state changes, one transaction each.

    Parameters
    ----------
    url : str
        SQLAlchemy database URL.
    clock : callable, optional
        Seconds since the epoch (``time.time``); injectable for tests.
    migrate : bool
        Apply the schema migrations first (default; see :meth:`migrate`).
    """

    def __init__(self, url: str, clock: Callable[[], float] = time.time, migrate: bool = True):
        self.url = url
        self.engine = make_engine(url)
        self.dialect = self.engine.dialect.name
        self.clock = clock
        if migrate:
            self.migrate()

    # -- plumbing ---------------------------------------------------------------------
    def migrate(self) -> None:
        """Bring the schema to the newest migration (``migrations/``), once across concurrent starts."""
        from damperopt.api.service import migrations

        with self.engine.connect() as conn:
            if self.dialect == "sqlite":
                conn = conn.execution_options(sqlite_begin="IMMEDIATE")
            with conn.begin():
                if self.dialect == "postgresql":
                    # concurrent first starts of several workers: migrate once
                    conn.exec_driver_sql("SELECT pg_advisory_xact_lock(74217001)")
                migrations.upgrade(conn)

    def dispose(self) -> None:
        self.engine.dispose()

    @contextmanager
    def _tx(self, write: bool = True) -> Iterator[Connection]:
        """One transaction. A fault of the database itself (read-only, full, unreachable)
        resets the pool and raises :class:`StoreUnavailable`: nothing is half-written, and the
        next transaction starts on fresh connections (so the store heals once the fault clears)."""
        try:
            with self.engine.connect() as conn:
                if self.dialect == "sqlite" and write:
                    conn = conn.execution_options(sqlite_begin="IMMEDIATE")
                with conn.begin():
                    yield conn
        except sa.exc.DBAPIError as exc:
            reason = storage_reason(exc)
            if reason is None:
                raise
            self.engine.dispose()  # connections that saw the fault are never reused
            raise StoreUnavailable(reason, str(getattr(exc, "orig", exc))[:200]) from exc

    def _locked(self, conn: Connection, job_id: str) -> JobRecord | None:
        row = conn.execute(sa.select(jobs).where(jobs.c.id == job_id).with_for_update()).first()
        return JobRecord.from_row(row) if row is not None else None

    def _move(self, conn: Connection, job: JobRecord, to: JobStatus, reason: str,
              by: str | None = None, **values: Any) -> JobRecord:
        if to not in TRANSITIONS[job.status]:
            raise TransitionError(f"job {job.id}: {job.status.value} -> {to.value} is not an allowed transition")
        now = self.clock()
        values.setdefault("updated_at", now)
        if to in TERMINAL:
            values.setdefault("finished_at", now)
            values.setdefault("lease_expires_at", None)
        conn.execute(sa.update(jobs).where(jobs.c.id == job.id).values(status=to, **values))
        conn.execute(sa.insert(transitions).values(
            job_id=job.id, from_status=job.status, to_status=to, attempt=values.get("attempt", job.attempt),
            worker_id=by if by is not None else job.worker_id, reason=reason, at=now))
        return JobRecord.from_row(conn.execute(sa.select(jobs).where(jobs.c.id == job.id)).first())

    # -- submission and queries ------------------------------------------------------
    def create_job(self, *, name: str, spec: dict, spec_hash: str, evaluations: int | None = None,
                   idempotency_key: str | None = None, request_hash: str | None = None,
                   max_attempts: int = 3, client: str | None = None,
                   queue_limits: tuple[int, int] | None = None) -> tuple[JobRecord, bool]:
        """Insert a queued job, committed before this returns.

        ``client`` (an address) is recorded with the submission; with ``queue_limits``
        ``(total, per_client)`` a job beyond either count of queued jobs is refused with
        :class:`QueueFull` (checked in the same transaction as the insert).

        Returns
        -------
        (JobRecord, bool)
            The job and whether it was created (``False``: the idempotency key's first job).

        Raises
        ------
        InputError
            If ``idempotency_key`` was used before with another request body.
        """
        for _ in range(3):
            try:
                with self._tx() as conn:
                    if idempotency_key is not None:
                        row = conn.execute(sa.select(jobs).where(jobs.c.idempotency_key == idempotency_key)).first()
                        if row is not None:
                            first = JobRecord.from_row(row)
                            if first.request_hash != request_hash:
                                raise InputError(
                                    f"Idempotency-Key = {idempotency_key!r}: already used for job {first.id} with "
                                    "another request body; send the same body, or use a new key",
                                    field="Idempotency-Key")
                            return first, False
                    if queue_limits is not None:
                        self._check_queue(conn, client, *queue_limits)
                    now = self.clock()
                    job_id = uuid.uuid4().hex
                    conn.execute(sa.insert(jobs).values(
                        id=job_id, name=name, status=S.QUEUED, spec=canonical_json(spec),
                        spec_hash=spec_hash, idempotency_key=idempotency_key, request_hash=request_hash,
                        evaluations=evaluations, attempt=0, max_attempts=max_attempts, progress_done=0,
                        progress_total=evaluations or 0, progress_message="queued", created_at=now, updated_at=now))
                    conn.execute(sa.insert(transitions).values(
                        job_id=job_id, from_status=None, to_status=S.QUEUED, attempt=0, worker_id=None,
                        reason=_submitted(client), at=now))
                    return JobRecord.from_row(conn.execute(sa.select(jobs).where(jobs.c.id == job_id)).first()), True
            except sa.exc.IntegrityError:
                # PostgreSQL: another request inserted the same key between our read and write
                if idempotency_key is None:
                    raise
        raise RuntimeError("could not create the job: idempotency key contention")

    def _check_queue(self, conn: Connection, client: str | None, total: int, per_client: int) -> None:
        n = conn.execute(sa.select(sa.func.count()).select_from(jobs).where(jobs.c.status == S.QUEUED)).scalar_one()
        if n >= total:
            raise QueueFull(f"the queue holds {n} jobs, the most this server takes (max_queued = {total}); "
                            "retry once some have run")
        if client is not None:
            mine = conn.execute(sa.select(sa.func.count()).select_from(jobs).where(
                jobs.c.status == S.QUEUED, jobs.c.id.in_(sa.select(transitions.c.job_id).where(
                    transitions.c.from_status.is_(None), transitions.c.reason == _submitted(client))))).scalar_one()
            if mine >= per_client:
                raise QueueFull(f"client {client[:64]} has {mine} queued jobs, the most one client may have "
                                f"(max_queued_per_client = {per_client}); retry once some have run")

    def get(self, job_id: str) -> JobRecord | None:
        with self._tx(write=False) as conn:
            row = conn.execute(sa.select(jobs).where(jobs.c.id == job_id)).first()
        return JobRecord.from_row(row) if row is not None else None

    def list(self, status: JobStatus | None = None, limit: int = 50,
             cursor: str | None = None) -> tuple[list[JobRecord], str | None]:
        """Jobs newest first; ``cursor`` is the ``next_cursor`` of the previous page."""
        q = sa.select(jobs).order_by(jobs.c.seq.desc()).limit(limit + 1)
        if status is not None:
            q = q.where(jobs.c.status == JobStatus(status))
        if cursor:
            if not cursor.isdigit() or len(cursor) > 18:
                raise InputError(f"cursor = {cursor!r}: not a cursor; pass next_cursor from the previous page",
                                 field="cursor")
            q = q.where(jobs.c.seq < int(cursor))
        with self._tx(write=False) as conn:
            rows = [JobRecord.from_row(r) for r in conn.execute(q)]
        nxt = str(rows[limit - 1].seq) if len(rows) > limit else None
        return rows[:limit], nxt

    def history(self, job_id: str) -> list[Transition]:
        """The job's recorded transitions, oldest first."""
        with self._tx(write=False) as conn:
            rows = conn.execute(sa.select(transitions).where(transitions.c.job_id == job_id)
                                .order_by(transitions.c.seq)).all()
        return [Transition(r.job_id, JobStatus(r.from_status) if r.from_status else None, JobStatus(r.to_status),
                           r.attempt, r.worker_id, r.reason, r.at) for r in rows]

    def find_succeeded(self, spec_hash: str) -> JobRecord | None:
        with self._tx(write=False) as conn:
            row = conn.execute(sa.select(jobs).where(jobs.c.spec_hash == spec_hash, jobs.c.status == S.SUCCEEDED)
                               .order_by(jobs.c.seq.desc()).limit(1)).first()
        return JobRecord.from_row(row) if row is not None else None

    # -- user actions ----------------------------------------------------------------
    def request_cancel(self, job_id: str) -> tuple[CancelOutcome, JobRecord] | None:
        """Cancel a job: queued at once; running via ``cancelling`` (the worker stops it)."""
        with self._tx() as conn:
            job = self._locked(conn, job_id)
            if job is None:
                return None
            if job.status is S.QUEUED:
                return CancelOutcome.CANCELLED, self._move(conn, job, S.CANCELLED, "cancelled while queued",
                                                           progress_message="cancelled")
            if job.status is S.RUNNING:
                return CancelOutcome.CANCELLING, self._move(conn, job, S.CANCELLING, "cancel requested",
                                                            progress_message="cancelling")
            if job.status is S.CANCELLING:
                return CancelOutcome.CANCELLING, job
            if job.status is S.CANCELLED:
                return CancelOutcome.ALREADY, job
            return CancelOutcome.FINISHED, job

    def delete(self, job_id: str) -> JobRecord | None:
        """Delete a finished job's row and history; returns the deleted record.

        Raises
        ------
        TransitionError
            If the job is still live (queued, running or cancelling).
        """
        with self._tx() as conn:
            job = self._locked(conn, job_id)
            if job is None:
                return None
            if job.status in LIVE:
                raise TransitionError(f"job {job_id} is {job.status.value}: cancel it and wait until it has stopped")
            conn.execute(sa.delete(transitions).where(transitions.c.job_id == job_id))
            conn.execute(sa.delete(jobs).where(jobs.c.id == job_id))
            return job

    # -- worker protocol (fenced by attempt) ---------------------------------------------
    def claim(self, worker_id: str, lease_s: float) -> JobRecord | None:
        """Take the oldest queued job: ``running``, ``attempt + 1``, a lease until now + ``lease_s``."""
        with self._tx() as conn:
            row = conn.execute(sa.select(jobs).where(jobs.c.status == S.QUEUED).order_by(jobs.c.seq)
                               .limit(1).with_for_update(skip_locked=True)).first()
            if row is None:
                return None
            job = JobRecord.from_row(row)
            now = self.clock()
            return self._move(conn, job, S.RUNNING, f"claimed by {worker_id}", by=worker_id,
                              worker_id=worker_id, attempt=job.attempt + 1, lease_expires_at=now + lease_s,
                              started_at=now, progress_done=0, progress_message=f"attempt {job.attempt + 1} started",
                              error_code=None, error_message=None)

    def _fenced(self, conn: Connection, job_id: str, attempt: int, worker_id: str) -> JobRecord | None:
        job = self._locked(conn, job_id)
        if job is None or job.attempt != attempt or job.worker_id != worker_id or job.status not in HELD:
            return None
        return job

    def heartbeat(self, job_id: str, attempt: int, worker_id: str, lease_s: float,
                  progress: tuple[int, int, str] | None = None) -> JobStatus | None:
        """Renew the lease (and write progress); the job's status, or ``None`` if the token is stale."""
        with self._tx() as conn:
            job = self._fenced(conn, job_id, attempt, worker_id)
            if job is None:
                return None
            now = self.clock()
            values: dict[str, Any] = {"lease_expires_at": now + lease_s, "updated_at": now}
            if progress is not None:
                done, total, message = progress
                values.update(progress_done=int(done), progress_total=int(total), progress_message=str(message)[:500])
            conn.execute(sa.update(jobs).where(jobs.c.id == job_id).values(**values))
            return job.status

    def complete(self, job_id: str, attempt: int, worker_id: str, result_path: str) -> JobRecord | None:
        """Accept a finished attempt: ``succeeded`` (or ``cancelled`` if a cancel came first).

        Returns ``None`` (nothing changed) unless ``attempt`` is the job's current attempt
        and ``worker_id`` holds it.
        """
        with self._tx() as conn:
            job = self._fenced(conn, job_id, attempt, worker_id)
            if job is None:
                return None
            if job.status is S.CANCELLING:
                return self._move(conn, job, S.CANCELLED, "cancelled; the attempt finished first",
                                  progress_message="cancelled")
            return self._move(conn, job, S.SUCCEEDED, "result written", result_path=result_path,
                              progress_done=max(job.progress_done, job.progress_total),
                              progress_message="done")

    def fail(self, job_id: str, attempt: int, worker_id: str, code: str, message: str) -> JobRecord | None:
        """A failed attempt (fenced): ``failed`` with ``error``; a cancelling job becomes ``cancelled``."""
        with self._tx() as conn:
            job = self._fenced(conn, job_id, attempt, worker_id)
            if job is None:
                return None
            if job.status is S.CANCELLING:
                return self._move(conn, job, S.CANCELLED, f"cancelled ({code})", progress_message="cancelled")
            return self._move(conn, job, S.FAILED, f"{code}: {message}"[:500], error_code=code,
                              error_message=message[:4000], progress_message="failed")

    def mark_cancelled(self, job_id: str, attempt: int, worker_id: str) -> JobRecord | None:
        """The worker has stopped a ``cancelling`` job's process (fenced)."""
        with self._tx() as conn:
            job = self._fenced(conn, job_id, attempt, worker_id)
            if job is None or job.status is not S.CANCELLING:
                return None
            return self._move(conn, job, S.CANCELLED, "work stopped", progress_message="cancelled")

    def _release(self, conn: Connection, job: JobRecord, reason: str, count_attempt: bool = True) -> JobRecord:
        if job.status is S.CANCELLING:
            return self._move(conn, job, S.CANCELLED, f"cancelled; {reason}", progress_message="cancelled")
        if count_attempt and job.attempt >= job.max_attempts:
            return self._move(conn, job, S.FAILED, f"worker_lost: {reason}", error_code="worker_lost",
                              error_message=f"the job's worker was lost {job.attempt} times "
                                            f"(max_attempts = {job.max_attempts}); last: {reason}",
                              progress_message="failed")
        return self._move(conn, job, S.QUEUED, reason, by=job.worker_id, worker_id=None, lease_expires_at=None,
                          progress_message=f"requeued: {reason}"[:500])

    def release(self, job_id: str, attempt: int, worker_id: str, reason: str,
                count_attempt: bool = True) -> JobRecord | None:
        """Give a held job back (its process died, or the worker shuts down), fenced.

        Back to ``queued`` while attempts remain (always when ``count_attempt`` is false),
        else ``failed`` with ``worker_lost``; a ``cancelling`` job becomes ``cancelled``.
        """
        with self._tx() as conn:
            job = self._fenced(conn, job_id, attempt, worker_id)
            if job is None:
                return None
            return self._release(conn, job, reason, count_attempt)

    def reap(self) -> list[JobRecord]:
        """Return every held job whose lease has expired (see :meth:`release`)."""
        now = self.clock()
        with self._tx() as conn:
            rows = conn.execute(sa.select(jobs).where(jobs.c.status.in_([S.RUNNING, S.CANCELLING]),
                                                      jobs.c.lease_expires_at < now)
                                .order_by(jobs.c.seq).with_for_update(skip_locked=True)).all()
            out = []
            for r in rows:
                job = JobRecord.from_row(r)
                out.append(self._release(conn, job, f"lease of {job.worker_id} expired (attempt {job.attempt})"))
            return out

    # -- worker registry -------------------------------------------------------------
    def worker_heartbeat(self, worker_id: str, slots: int) -> None:
        now = self.clock()
        with self._tx() as conn:
            n = conn.execute(sa.update(workers).where(workers.c.id == worker_id)
                             .values(heartbeat_at=now, slots=slots)).rowcount
            if not n:
                conn.execute(sa.insert(workers).values(id=worker_id, host=socket.gethostname()[:255],
                                                       pid=os.getpid(), slots=slots, started_at=now,
                                                       heartbeat_at=now))

    def worker_gone(self, worker_id: str) -> None:
        with self._tx() as conn:
            conn.execute(sa.delete(workers).where(workers.c.id == worker_id))

    def live_workers(self, within_s: float) -> int:
        """Worker slots whose supervisor has beaten within ``within_s`` seconds."""
        cutoff = self.clock() - within_s
        with self._tx(write=False) as conn:
            n = conn.execute(sa.select(sa.func.coalesce(sa.func.sum(workers.c.slots), 0))
                             .where(workers.c.heartbeat_at >= cutoff)).scalar_one()
        return int(n)

    def ping(self) -> bool:
        with self._tx(write=False) as conn:
            return conn.execute(sa.text("SELECT 1")).scalar_one() == 1

    def probe_write(self) -> None:
        """Write and delete a row (one transaction): raises :class:`StoreUnavailable` if the
        database cannot take a write now (read-only, full)."""
        probe = f"probe-{uuid.uuid4().hex[:12]}"
        with self._tx() as conn:
            conn.execute(sa.insert(workers).values(id=probe, host="probe", pid=0, slots=0, started_at=0.0,
                                                   heartbeat_at=0.0))
            conn.execute(sa.delete(workers).where(workers.c.id == probe))

    def queued(self, client: str | None = None) -> int:
        """Queued jobs in total, or those submitted by ``client`` (as recorded at submission)."""
        q = sa.select(sa.func.count()).select_from(jobs).where(jobs.c.status == S.QUEUED)
        if client is not None:
            q = q.where(jobs.c.id.in_(sa.select(transitions.c.job_id).where(
                transitions.c.from_status.is_(None), transitions.c.reason == _submitted(client))))
        with self._tx(write=False) as conn:
            return int(conn.execute(q).scalar_one())
