"""``damperopt nightly JOBS_DIR [--results results/]``: run every job file in a folder.

* every ``*.yaml``, ``*.yml`` and ``*.json`` in ``JOBS_DIR`` (sorted; not recursive) is a job;
* a job whose spec hash already has a result anywhere under ``results/<date>/`` is
  skipped (the result is a pure function of the spec and the package version);
* each job is written to ``results/<YYYY-MM-DD>/<job-name>/`` through a temporary
  folder renamed into place, so a killed run leaves no half-written result, and a new
  run resumes where it stopped (finished jobs are found by their hash);
* ``results/<YYYY-MM-DD>/index.json`` and ``index.md`` list every job file with its
  status (``succeeded``, ``skipped``, ``failed``, ``invalid``), rewritten after each job;
* exit status 1 if any job failed or was invalid, else 0.
"""

from __future__ import annotations

import argparse
import datetime as dt
import fcntl
import json
import os
import re
import shutil
import sys
import time
import uuid
from pathlib import Path

from damperopt.errors import InputError

DATE_RE = re.compile(r"\d{4}-\d{2}-\d{2}")
JOB_SUFFIXES = (".yaml", ".yml", ".json")


def add_parser(sub) -> None:
    p = sub.add_parser("nightly", help="run every job file in a folder; skip specs that already have a result",
                       description="Run every job file (*.yaml, *.yml, *.json) in JOBS_DIR into "
                                   "RESULTS/<YYYY-MM-DD>/<job-name>/, skipping jobs whose spec hash already has a "
                                   "result, and write RESULTS/<YYYY-MM-DD>/index.{json,md}. Resumable after an "
                                   "interruption. Exit status 1 if any job failed.")
    p.add_argument("jobs_dir", metavar="JOBS_DIR", type=Path)
    p.add_argument("--results", metavar="DIR", type=Path, default=Path("results"),
                   help="results folder (default results/)")
    p.add_argument("--date", metavar="YYYY-MM-DD", help="the run's folder name (default: today, local time)")
    p.add_argument("--workers", type=int, default=1, metavar="N", help="joblib workers inside each job")
    p.add_argument("--backend", choices=("loky", "dask"), default=None,
                   help="joblib backend of each job (default DAMPEROPT_BACKEND or loky)")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="dask.distributed scheduler address (with --backend dask; default DAMPEROPT_SCHEDULER)")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=run)


def _say(args, text: str) -> None:
    if not args.quiet:
        print(text, file=sys.stderr, flush=True)


def known_results(results: Path) -> dict[str, str]:
    """spec hash -> result folder (relative to ``results``) of every finished nightly job."""
    out: dict[str, tuple[float, str]] = {}
    if not results.is_dir():
        return {}
    for day in results.iterdir():
        if not (day.is_dir() and DATE_RE.fullmatch(day.name)):
            continue
        for job_dir in day.iterdir():
            f = job_dir / "result.json"
            if job_dir.name.startswith(".") or not f.is_file():
                continue
            try:
                h = json.loads(f.read_text(encoding="utf-8")).get("spec_hash")
            except (OSError, ValueError):
                continue
            if isinstance(h, str):
                mtime = f.stat().st_mtime
                if h not in out or mtime > out[h][0]:
                    out[h] = (mtime, job_dir.relative_to(results).as_posix())
    return {h: p for h, (_, p) in out.items()}


def _index_md(index: dict) -> str:
    s = index["summary"]
    lines = [f"# Nightly run {index['date']}", "",
             f"Jobs from `{index['jobs_dir']}`: {s['succeeded']} succeeded, {s['skipped']} skipped "
             f"(result already present), {s['failed']} failed, {s['invalid']} invalid.", "",
             "| job file | name | status | objective change | evaluations | elapsed [s] | result / error |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for e in index["jobs"]:
        oc = e.get("objective_change")
        change = "" if oc is None else f"{oc:+.1%}"
        detail = e.get("error") or (f"[{e['result']}](../{e['result']}/result.json)" if e.get("result") else "")
        detail = str(detail).replace("|", "\\|").replace("\n", " ")
        el = e.get("elapsed_s")
        lines.append(f"| {e['file']} | {e.get('name') or ''} | {e['status']} | {change} | "
                     f"{e.get('evaluations') if e.get('evaluations') is not None else ''} | "
                     f"{'' if el is None else f'{el:.1f}'} | {detail} |")
    return "\n".join(lines) + "\n"


def _write_index(day_dir: Path, index: dict) -> None:
    from damperopt.api.service.jobspec import write_json_atomic, write_text_atomic

    counts = {k: 0 for k in ("succeeded", "skipped", "failed", "invalid")}
    for e in index["jobs"]:
        counts[e["status"]] += 1
    index["summary"] = counts
    write_json_atomic(day_dir / "index.json", index)
    write_text_atomic(day_dir / "index.md", _index_md(index))


def run(args: argparse.Namespace) -> int:
    from damperopt.api.service.jobspec import JOB_MODULE, finite, fsync_dir, fsync_tree, job_module, safe_name, write_json_atomic
    from damperopt.api.service.settings import load_settings
    from damperopt.spec import load_document

    settings = load_settings(backend=args.backend, scheduler=args.scheduler)
    jobs_dir: Path = args.jobs_dir
    if not jobs_dir.is_dir():
        raise InputError(f"JOBS_DIR = {str(jobs_dir)!r}: not a folder; give the folder of job files", field="JOBS_DIR")
    files = sorted(p for p in jobs_dir.iterdir() if p.is_file() and p.suffix.lower() in JOB_SUFFIXES)
    if not files:
        raise InputError(f"JOBS_DIR = {str(jobs_dir)!r}: no job files (*.yaml, *.yml, *.json)", field="JOBS_DIR")
    date = args.date or dt.date.today().isoformat()
    if not DATE_RE.fullmatch(date):
        raise InputError(f"--date = {date!r}: must be YYYY-MM-DD", field="--date")
    results: Path = args.results
    day_dir = results / date
    day_dir.mkdir(parents=True, exist_ok=True)

    lock = open(day_dir / ".nightly.lock", "w")
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        raise InputError(f"{day_dir}: another nightly run is writing here; wait for it to finish") from None
    for stale in day_dir.glob(".tmp-*"):  # left by an interrupted run
        shutil.rmtree(stale, ignore_errors=True)

    mod = job_module(JOB_MODULE)
    run_job = getattr(mod, "run_job", None) or __import__("damperopt.optimizer.run", fromlist=["run_job"]).run_job
    known = known_results(results)
    index = {"date": date, "jobs_dir": str(jobs_dir), "started_at": dt.datetime.now(dt.timezone.utc).isoformat(),
             "finished_at": None, "jobs": []}
    names: dict[str, str] = {}
    for i, path in enumerate(files, 1):
        entry: dict = {"file": path.name, "name": None, "status": "invalid", "spec_hash": None, "result": None}
        index["jobs"].append(entry)
        try:
            data = load_document(path)
            job = mod.parse_job(data, base_dir=path.resolve().parent)
            name = safe_name(job.name, f"{path.name}: name")
            if name in names:
                raise InputError(f"{path.name}: name = {name!r}: already used by {names[name]}; job names must be "
                                 "unique within a nightly folder", field="name")
            names[name] = path.name
            entry["name"], entry["spec_hash"] = name, mod.spec_hash(job)
        except InputError as exc:
            msg = str(exc) if str(exc).startswith(path.name) else f"{path.name}: {exc}"
            entry["error"] = msg
            _say(args, f"[{i}/{len(files)}] {path.name}: invalid: {msg}")
            _write_index(day_dir, index)
            continue
        h = entry["spec_hash"]
        if h in known:
            entry.update(status="skipped", result=known[h], reason="a result for this spec hash exists")
            _say(args, f"[{i}/{len(files)}] {name}: skipped (result in {known[h]})")
            _write_index(day_dir, index)
            continue
        tmp = day_dir / f".tmp-{name}-{os.getpid()}-{uuid.uuid4().hex[:6]}"
        _say(args, f"[{i}/{len(files)}] {name}: running {mod.count_evaluations(job)} evaluations")
        t0 = time.perf_counter()
        try:
            progress = None
            if not args.quiet:
                try:
                    from damperopt.api.cli.progress import ProgressBar

                    progress = ProgressBar()
                except ImportError:  # pragma: no cover
                    progress = None
            kwargs = {"n_jobs": args.workers, "backend": settings.backend}
            if settings.scheduler:
                kwargs["scheduler"] = settings.scheduler
            result = finite(run_job(job, tmp, progress=progress, **kwargs))
            write_json_atomic(tmp / "result.json", result)
            fsync_tree(tmp)
            final = day_dir / name
            if final.exists():  # an older spec of the same name ran earlier today: replace it
                old = day_dir / f".tmp-old-{name}-{uuid.uuid4().hex[:6]}"
                os.rename(final, old)
                os.rename(tmp, final)
                shutil.rmtree(old, ignore_errors=True)
            else:
                os.rename(tmp, final)
            fsync_dir(day_dir)
            rel = final.relative_to(results).as_posix()
            known[h] = rel
            entry.update(status="succeeded", result=rel, evaluations=result.get("evaluations"),
                         objective_change=result.get("objective_change"), elapsed_s=time.perf_counter() - t0)
            _say(args, f"[{i}/{len(files)}] {name}: succeeded in {time.perf_counter() - t0:.1f} s -> {final}")
        except InputError as exc:
            entry.update(status="invalid", error=f"{path.name}: {exc}")
            _say(args, f"[{i}/{len(files)}] {name}: invalid: {exc}")
        except Exception as exc:  # noqa: BLE001 - one job's failure must not stop the night
            entry.update(status="failed", error=f"{type(exc).__name__}: {exc}", elapsed_s=time.perf_counter() - t0)
            _say(args, f"[{i}/{len(files)}] {name}: failed: {type(exc).__name__}: {exc}")
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        _write_index(day_dir, index)
    index["finished_at"] = dt.datetime.now(dt.timezone.utc).isoformat()
    _write_index(day_dir, index)
    s = index["summary"]
    print(f"nightly {date}: {s['succeeded']} succeeded, {s['skipped']} skipped, {s['failed']} failed, "
          f"{s['invalid']} invalid; index: {day_dir / 'index.md'}")
    lock.close()
    return 1 if s["failed"] or s["invalid"] else 0
