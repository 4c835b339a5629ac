"""The worker supervisor: claims jobs, runs each attempt in its own process, keeps leases.

One :class:`Supervisor` has ``slots`` threads; each claims a queued job (a lease of
``lease_s``), starts ``python -m damperopt.api.service.job_child`` as the leader of a new process group,
and then, every ``heartbeat_s``:

* renews the lease and writes the latest progress, fenced by the attempt number: if
  the store no longer recognises the attempt (the lease expired and the job moved on),
  the child is killed and nothing it produced is used;
* kills the child's process group at once if the job became ``cancelling`` (then
  ``cancelled``), or if the attempt has run longer than ``job_timeout_s`` (then
  ``failed`` with ``error.code = "timeout"``).

The child writes into ``results/jobs/<id>/.tmp-attempt-<n>-*``; on success the
supervisor renames that folder to ``results/jobs/<id>/attempt-<n>`` (atomic, fsynced)
and only then asks the store to mark the job ``succeeded``, which it accepts only from
the current attempt. A stale worker's folder is never the one a job points to.

If the child dies without a verdict (killed, crashed), the job is released at once:
back to ``queued`` while attempts remain, else ``failed`` with ``worker_lost``. If the
whole worker dies, its leases expire and the reaper of any live supervisor does the
same. A housekeeping thread beats the worker registry (``GET /v1/health`` counts live
slots) and runs the reaper.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path

from damperopt.api.service.jobspec import storage_message
from damperopt.api.service.runner import JobRunner, default_runner, load_runner
from damperopt.api.service.settings import Settings
from damperopt.api.service.store import JobRecord, JobStatus, JobStore, StoreUnavailable, new_worker_id
from damperopt.errors import InputError
from damperopt.jsonio import fsync_dir

log = logging.getLogger("damperopt.worker")

#: Environment variables a job child inherits (nothing else: never the API token or the
#: database URL, which may hold a password).
CHILD_ENV = ("PATH", "HOME", "USER", "LOGNAME", "LANG", "LANGUAGE", "TZ", "TMPDIR", "PYTHONPATH", "PYTHONHASHSEED",
             "VIRTUAL_ENV", "SYSTEMROOT")
CHILD_ENV_PREFIXES = ("LC_", "OMP_", "MKL_", "OPENBLAS_", "NUMBA_", "NUMEXPR_", "JOBLIB_", "LOKY_", "DASK_")


#: Thread-count variables a job child gets unless the operator set them.
THREAD_VARS = ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def child_threads(slots: int, cpus: int | None = None) -> int:
    """Compute threads per job child: the cores less one for the API and the supervisor, shared by the slots.

    On the project's 2-core machine with one slot that is 1: a job's compiled core and
    BLAS never take the core the HTTP server answers on (with both, the pollers' p99
    went from ~10 ms to over 100 ms while a job ran).
    """
    cpus = (os.cpu_count() or 1) if cpus is None else cpus
    return max(1, (cpus - 1) // max(1, slots))


def child_environment(env: dict | None = None, threads: int | None = None) -> dict[str, str]:
    """The minimal environment of a job child, taken from ``env`` (default: this process's).

    With ``threads``, the thread counts of numba, OpenMP and BLAS (:data:`THREAD_VARS`)
    are set to it where ``env`` does not set them already.
    """
    env = dict(os.environ if env is None else env)
    out = {k: v for k, v in env.items() if k in CHILD_ENV or k.startswith(CHILD_ENV_PREFIXES)}
    if threads is not None:
        for var in THREAD_VARS:
            out.setdefault(var, str(threads))
    return out


@dataclass
class _Attempt:
    job: JobRecord
    proc: subprocess.Popen
    tmp: Path
    progress: tuple[int, int, str] | None = None
    progress_dirty: bool = False
    verdict: dict | None = None
    kept: Path | None = None
    lock: threading.Lock = field(default_factory=threading.Lock)


def kill_group(proc: subprocess.Popen) -> None:
    """SIGKILL the child's whole process group and reap the child."""
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    try:
        proc.kill()
    except ProcessLookupError:
        pass
    proc.wait()


class Supervisor:
    """Run queued jobs from ``store`` in child processes.

    Parameters
    ----------
    store : JobStore
    settings : Settings
        ``results_dir``, ``lease_s``, ``heartbeat_s``, ``poll_s``, ``job_timeout_s``,
        ``backend``, ``scheduler``, ``job_n_jobs``.
    slots : int, optional
        Jobs run at once (default ``settings.workers``).
    runner : JobRunner, optional
        The job contract (default: the optimiser's). Each attempt runs in a fresh
        interpreter, so the runner must have been loaded from an entry point
        (:func:`~damperopt.api.service.runner.load_runner`); it is checked here, at
        start, and the child resolves the same entry point. Tests of this machinery
        pass a stand-in.
    env : mapping, optional
        Environment the child processes' minimal environment is taken from
        (:func:`child_environment`; default: this process's).
    """

    def __init__(self, store: JobStore, settings: Settings, slots: int | None = None,
                 runner: JobRunner | None = None, env: dict | None = None):
        self.store = store
        self.settings = settings
        self.slots = settings.workers if slots is None else slots
        runner = default_runner() if runner is None else runner
        if runner.entry_point is None:
            raise InputError("job runner: a worker runs jobs in child processes and needs a runner loaded from "
                             "an entry point 'package.module:attribute' (load_runner)", field="runner")
        self.runner = load_runner(runner.entry_point)  # the child will resolve exactly this
        self.env = child_environment(env, threads=child_threads(self.slots))
        self.worker_id = new_worker_id()
        self.results_dir = Path(settings.results_dir).resolve()
        self._stop = threading.Event()
        self._threads: list[threading.Thread] = []
        self._active: dict[int, _Attempt] = {}

    # -- lifecycle ---------------------------------------------------------------------
    def start(self) -> "Supervisor":
        self.results_dir.mkdir(parents=True, exist_ok=True)
        self._safe(self.store.worker_heartbeat, self.worker_id, self.slots)
        for i in range(self.slots):
            t = threading.Thread(target=self._slot, args=(i,), name=f"damperopt-slot-{i}", daemon=True)
            t.start()
            self._threads.append(t)
        t = threading.Thread(target=self._housekeeping, name="damperopt-housekeeping", daemon=True)
        t.start()
        self._threads.append(t)
        log.info("worker %s: %d slot(s) on %s", self.worker_id, self.slots, self.store.url.split("@")[-1])
        return self

    def stop(self, timeout: float = 30.0) -> None:
        """Stop claiming, kill running children, give their jobs back (not counted as attempts)."""
        self._stop.set()
        for t in self._threads:
            t.join(timeout)
        self._safe(self.store.worker_gone, self.worker_id)

    def run_forever(self) -> None:
        """``damperopt worker``: run until SIGINT or SIGTERM."""
        done = threading.Event()

        def handler(signum, _frame):
            done.set()

        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, handler)
        self.start()
        while not done.wait(0.5):
            pass
        self.stop()

    def active_pids(self) -> list[int]:
        return [a.proc.pid for a in list(self._active.values())]

    # -- loops ---------------------------------------------------------------------
    def _safe(self, fn, *args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except Exception:  # noqa: BLE001 - a database hiccup must not kill the loop
            log.exception("worker %s: %s failed", self.worker_id, getattr(fn, "__name__", fn))
            return None

    def _housekeeping(self) -> None:
        period = max(0.2, min(self.settings.lease_s / 4, 5.0))
        while not self._stop.is_set():
            self._safe(self.store.worker_heartbeat, self.worker_id, self.slots)
            for job in self._safe(self.store.reap) or []:
                log.warning("job %s: lease expired -> %s", job.id, job.status.value)
            self._stop.wait(period)

    def can_run(self) -> str | None:
        """Why no job should be claimed now (the results folder cannot be written, or its disk
        is nearly full: a job's completion could not be recorded), or ``None``."""
        probe = self.results_dir / f".probe-{self.worker_id}"
        try:
            self.results_dir.mkdir(parents=True, exist_ok=True)
            with open(probe, "wb") as f:
                f.write(b"x")
                f.flush()
                os.fsync(f.fileno())
            probe.unlink()
            free = shutil.disk_usage(self.results_dir).free
        except OSError as exc:
            with contextlib.suppress(OSError):
                probe.unlink(missing_ok=True)
            return f"results folder: {storage_message(exc, self.results_dir)}"
        if free < self.settings.min_free_bytes:
            return (f"results folder: {free} bytes free, below DAMPEROPT_MIN_FREE_BYTES = "
                    f"{self.settings.min_free_bytes}")
        return None

    def _slot(self, index: int) -> None:
        waiting = None
        while not self._stop.is_set():
            why = self.can_run()
            if why is not None:
                if why != waiting:
                    log.warning("worker %s: not claiming jobs: %s", self.worker_id, why)
                waiting = why
                self._stop.wait(max(self.settings.poll_s, 1.0))
                continue
            waiting = None
            job = self._safe(self.store.claim, self.worker_id, self.settings.lease_s)
            if job is None:
                self._stop.wait(self.settings.poll_s)
                continue
            try:
                self._run_attempt(index, job)
            except OSError as exc:  # the results folder: unwritable, full
                log.error("job %s: storage error: %s", job.id, exc)
                self._record(self.store.fail, job.id, job.attempt, self.worker_id, "storage",
                             storage_message(exc, self.results_dir))
            except Exception:  # noqa: BLE001
                log.exception("job %s: supervisor error", job.id)
                self._record(self.store.release, job.id, job.attempt, self.worker_id, "supervisor error")
            finally:
                self._active.pop(index, None)

    def _record(self, fn, *args, **kwargs):
        """A verdict the store must get: retried while the store is unavailable (read-only, full),
        until it is recorded or the worker stops; what it is about (a finished result) is kept."""
        delay = 0.2
        while True:
            try:
                return fn(*args, **kwargs)
            except StoreUnavailable as exc:
                log.warning("worker %s: %s: %s; retrying", self.worker_id, getattr(fn, "__name__", fn), exc)
            except Exception:  # noqa: BLE001
                log.exception("worker %s: %s failed", self.worker_id, getattr(fn, "__name__", fn))
                return None
            if self._stop.wait(delay):
                return None
            delay = min(delay * 2, 1.0)  # retry promptly once it heals: well within a lease

    # -- one attempt -------------------------------------------------------------------
    def _start_child(self, job: JobRecord, job_dir: Path) -> _Attempt:
        n = job.attempt
        tmp = job_dir / f".tmp-attempt-{n}-{uuid.uuid4().hex[:8]}"
        tmp.mkdir(parents=True)
        spec = job_dir / f".spec-attempt-{n}.json"
        spec.write_text(job.spec, encoding="utf-8")
        s = self.settings
        cmd = [sys.executable, "-m", "damperopt.api.service.job_child", "--job-id", job.id, "--attempt", str(n),
               "--spec", str(spec), "--out", str(tmp), "--runner", str(self.runner.entry_point),
               "--results-root", str(self.results_dir),
               "--n-jobs", str(s.job_n_jobs), "--backend", s.backend]
        if s.scheduler:
            cmd += ["--scheduler", s.scheduler]
        with open(job_dir / f"attempt-{n}.log", "ab") as logf:
            proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=logf,
                                    start_new_session=True, env=self.env, close_fds=True)
        return _Attempt(job=job, proc=proc, tmp=tmp)

    @staticmethod
    def _read(att: _Attempt) -> None:
        assert att.proc.stdout is not None
        for raw in att.proc.stdout:
            try:
                msg = json.loads(raw)
            except ValueError:
                continue
            with att.lock:
                if "progress" in msg:
                    d, t, m = msg["progress"]
                    att.progress, att.progress_dirty = (int(d), int(t), str(m)), True
                elif "ok" in msg or "error" in msg:
                    att.verdict = msg

    def _run_attempt(self, index: int, job: JobRecord) -> None:
        s, st, wid = self.settings, self.store, self.worker_id
        job_dir = self.results_dir / "jobs" / job.id
        job_dir.mkdir(parents=True, exist_ok=True)
        att = self._start_child(job, job_dir)
        self._active[index] = att
        reader = threading.Thread(target=self._read, args=(att,), daemon=True)
        reader.start()
        deadline = time.monotonic() + s.job_timeout_s
        next_beat = 0.0
        log.info("job %s attempt %d: pid %d", job.id, job.attempt, att.proc.pid)
        try:
            while att.proc.poll() is None:
                now = time.monotonic()
                if self._stop.is_set():
                    kill_group(att.proc)
                    st.release(job.id, job.attempt, wid, "worker shut down", count_attempt=False)
                    return
                if now >= deadline:
                    kill_group(att.proc)
                    self._record(st.fail, job.id, job.attempt, wid, "timeout",
                            f"attempt {job.attempt} ran longer than DAMPEROPT_JOB_TIMEOUT_S = {s.job_timeout_s:g} s "
                            "and was stopped")
                    return
                if now >= next_beat:
                    next_beat = now + s.heartbeat_s
                    with att.lock:
                        prog = att.progress if att.progress_dirty else None
                        att.progress_dirty = False
                    try:
                        status = st.heartbeat(job.id, job.attempt, wid, s.lease_s, prog)
                    except Exception:  # noqa: BLE001 - keep running; the lease covers short outages (StoreUnavailable)
                        log.exception("job %s: heartbeat failed", job.id)
                        status = JobStatus.RUNNING
                    if status is None:
                        log.warning("job %s attempt %d: lease lost; stopping the attempt", job.id, job.attempt)
                        kill_group(att.proc)
                        return
                    if status is JobStatus.CANCELLING:
                        kill_group(att.proc)
                        self._record(st.mark_cancelled, job.id, job.attempt, wid)
                        return
                self._stop.wait(0.05)
            reader.join(5)
            rc = att.proc.returncode
            verdict = att.verdict or {}
            if rc == 0 and "ok" in verdict:
                self._finish(job, att, job_dir)
            elif "error" in verdict:
                err = verdict["error"]
                self._record(st.fail, job.id, job.attempt, wid, str(err.get("code", "error")),
                             str(err.get("message", "")))
            else:
                how = f"signal {-rc}" if rc is not None and rc < 0 else f"status {rc}"
                self._record(st.release, job.id, job.attempt, wid, f"job process {att.proc.pid} exited with {how} before finishing")
        finally:
            if att.proc.poll() is None:
                kill_group(att.proc)
            if att.proc.stdout is not None:
                att.proc.stdout.close()
            if att.kept != att.tmp:
                shutil.rmtree(att.tmp, ignore_errors=True)
            try:
                (job_dir / f".spec-attempt-{job.attempt}.json").unlink(missing_ok=True)
            except OSError:
                pass

    def _finish(self, job: JobRecord, att: _Attempt, job_dir: Path) -> None:
        final = job_dir / f"attempt-{job.attempt}"
        stale = "completion not accepted (stale): attempt %d is no longer the job's current attempt"
        if self._record(self.store.heartbeat, job.id, job.attempt, self.worker_id, self.settings.lease_s) is None:
            log.warning("job %s: " + stale, job.id, job.attempt)
            return
        kept = final
        try:
            if final.exists():  # only a crashed earlier run of this very attempt can leave one
                shutil.rmtree(final)
            os.rename(att.tmp, final)
        except FileNotFoundError:  # a newer attempt finished and cleared what this one left
            log.warning("job %s: " + stale, job.id, job.attempt)
            return
        except OSError as exc:  # the job folder became unwritable: the result stays where it was written
            log.error("job %s: cannot move the result into place (%s); keeping it in %s", job.id,
                      storage_message(exc, self.results_dir), att.tmp.name)
            kept = att.tmp
        try:
            fsync_dir(job_dir)
        except OSError as exc:
            log.error("job %s: %s", job.id, storage_message(exc, self.results_dir))
        rel = kept.relative_to(self.results_dir).as_posix()
        done = self._record(self.store.complete, job.id, job.attempt, self.worker_id, rel)
        if done is None or done.status is not JobStatus.SUCCEEDED:
            # a newer attempt owns the job (or it was cancelled): this result is never used
            if done is None:
                log.warning("job %s: " + stale, job.id, job.attempt)
            else:
                log.info("job %s attempt %d: %s before its result was accepted", job.id, job.attempt,
                         done.status.value)
            shutil.rmtree(kept, ignore_errors=True)
            return
        att.kept = kept  # the caller's cleanup leaves a result kept in its temporary folder
        # what earlier (dead or stale) attempts left behind is never used: remove it
        for other in job_dir.iterdir():
            if other.name == kept.name or other.name.endswith(".log"):
                continue
            if other.is_dir():
                shutil.rmtree(other, ignore_errors=True)
            elif other.name.startswith(".spec-attempt-"):
                other.unlink(missing_ok=True)


def run_worker(settings: Settings, runner: JobRunner | None = None) -> None:
    """``damperopt worker``: a supervisor of ``settings.workers`` slots on the shared store, until SIGINT/SIGTERM.

    Raises
    ------
    InputError
        If ``settings.workers`` is below 1.
    """
    if settings.workers < 1:
        raise InputError(f"--workers = {settings.workers}: a worker needs at least 1 slot", field="--workers")
    store = JobStore(settings.database)
    try:
        Supervisor(store, settings, runner=runner).run_forever()
    finally:
        store.dispose()
