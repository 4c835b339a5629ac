"""One attempt of one job, in its own process: ``python -m damperopt.api.service.job_child``.

Started by :class:`damperopt.api.service.worker.Supervisor` as the leader of a new process group, so
that a cancel or a deadline kills it and everything it started (joblib workers) with
one ``killpg``. It talks to its supervisor with JSON lines on its original standard
output; anything else printed goes to its log (standard error). It watches its parent
and kills its own process group if the parent dies, so a ``kill -9`` of a worker
leaves no simulation running.

The job is run by the :class:`~damperopt.api.service.runner.JobRunner` named by
``--runner package.module:attribute`` (resolved by ``load_runner``, as the
supervisor did when it started); ``result.json`` is written from what it returns
by :func:`damperopt.api.service.jobspec.write_result`.

Messages: ``{"progress": [done, total, message]}``, then exactly one of
``{"ok": {"evaluations": n}}`` or ``{"error": {"code": ..., "message": ...}}``; a disk or
permission fault is ``code = "storage"`` with the path relative to the results root and
the errno. The child's environment is minimal (``worker.child_environment``).
"""

from __future__ import annotations

import argparse
import errno
import json
import os
import signal
import sys
import threading
import time
import traceback
from pathlib import Path

from damperopt.jsonio import dumps


#: errno values that mean the disk or its permissions, reported as ``error.code = "storage"``.
STORAGE_ERRNOS = frozenset({errno.EROFS, errno.ENOSPC, errno.EDQUOT, errno.EACCES, errno.EPERM, errno.EIO})

JOB_NICENESS = 10
"""Added to the job process's niceness (Unix): the service stays responsive under load."""


def _watch_parent(ppid: int, interval: float = 0.25) -> None:
    def loop():
        while True:
            time.sleep(interval)
            if os.getppid() != ppid:
                try:
                    os.killpg(os.getpgid(0), signal.SIGKILL)
                finally:
                    os._exit(137)

    threading.Thread(target=loop, name="parent-watch", daemon=True).start()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m damperopt.api.service.job_child")
    ap.add_argument("--runner", required=True, metavar="PACKAGE.MODULE:ATTRIBUTE",
                    help="entry point of the JobRunner (damperopt.api.service.runner.load_runner)")
    ap.add_argument("--job-id", required=True)
    ap.add_argument("--attempt", type=int, required=True)
    ap.add_argument("--spec", required=True, type=Path)
    ap.add_argument("--out", required=True, type=Path)
    ap.add_argument("--n-jobs", type=int, default=1)
    ap.add_argument("--backend", default="loky")
    ap.add_argument("--scheduler", default=None)
    ap.add_argument("--results-root", type=Path, default=None,
                    help="the results folder: storage errors name paths relative to it")
    args = ap.parse_args(argv)

    # the simulation yields the CPU to the API and the supervisor: a job may take
    # minutes, a poll must answer in milliseconds (joblib workers inherit the niceness)
    try:
        os.nice(JOB_NICENESS)
    except OSError:  # pragma: no cover - not permitted on this system
        pass
    proto = os.fdopen(os.dup(1), "w", buffering=1, encoding="utf-8")
    os.dup2(2, 1)  # stray prints (ours, libraries', C code's) go to the log, not the protocol
    _watch_parent(os.getppid())
    lock = threading.Lock()

    def send(msg: dict) -> None:
        with lock:
            proto.write(dumps(msg, indent=None) + "\n")
            proto.flush()

    last = [0.0]

    def progress(done: int, total: int, message: str = "") -> None:
        now = time.monotonic()
        if done < total and now - last[0] < 0.2:
            return
        last[0] = now
        send({"progress": [int(done), int(total), str(message)[:200]]})

    from damperopt.api.service.jobspec import write_result
    from damperopt.api.service.runner import load_runner
    from damperopt.errors import InputError
    from damperopt.jsonio import fsync_tree

    failures: tuple[type[Exception], ...] = ()
    try:
        runner = load_runner(args.runner)
        failures = runner.failures
        job = runner.parse(json.loads(args.spec.read_text(encoding="utf-8")))
        args.out.mkdir(parents=True, exist_ok=True)
        result = runner.run(job, args.out, progress=progress, n_jobs=args.n_jobs, backend=args.backend,
                            scheduler=args.scheduler)
        doc = write_result(args.out, result)  # the stored result is strict JSON whatever the runner wrote
        fsync_tree(args.out)
        send({"ok": {"evaluations": doc.get("evaluations")}})
        return 0
    except InputError as exc:
        send({"error": {"code": "invalid_job", "message": str(exc)}})
        return 3
    except OSError as exc:
        # the verdict first: the log may be on the very disk that failed
        if exc.errno in STORAGE_ERRNOS:
            from damperopt.api.service.jobspec import storage_message

            send({"error": {"code": "storage",
                            "message": storage_message(exc, args.results_root or args.out.parent, args.out)}})
            _log_traceback()
            return 5
        send({"error": {"code": "error", "message": f"{type(exc).__name__}: {exc}"}})
        _log_traceback()
        return 4
    except Exception as exc:  # noqa: BLE001 - reported to the supervisor, traceback to the log
        code = "job_failed" if isinstance(exc, failures) else "error"
        send({"error": {"code": code, "message": f"{type(exc).__name__}: {exc}"}})
        _log_traceback()
        return 4


def _log_traceback() -> None:
    try:
        traceback.print_exc()
        sys.stderr.flush()
    except OSError:  # the log's disk is full or read-only: the verdict has been sent
        pass

if __name__ == "__main__":  # pragma: no cover - run as a process
    sys.exit(main())
