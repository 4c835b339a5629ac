"""The nightly runner: every job file in a folder, each result once (``damperopt nightly``).

* every ``*.yaml``, ``*.yml`` and ``*.json`` in ``jobs_dir`` (sorted; not recursive) is a job,
  except a document the vehicle schema describes (top-level keys of a vehicle file, with
  ``front`` or ``rear``) or a scenario file (a registered scenario ``kind``): those are
  skipped with a note, never run or reported invalid;
* a job whose spec hash already has a result anywhere under ``results/<date>/`` is
  skipped (the result is a pure function of the spec and the package version);
* each job is written to ``results/<YYYY-MM-DD>/<job-name>/`` through a temporary
  folder renamed into place, so a killed run leaves no half-written result, and a new
  run resumes where it stopped (finished jobs are found by their hash);
* ``results/<YYYY-MM-DD>/index.json`` and ``index.md`` list every job file with its
  status (``succeeded``, ``skipped``, ``failed``, ``invalid``), rewritten after each job; a
  second run on the same date appends to the day's index (``runs``, each entry's ``run``),
  and ``summary`` counts the latest run.

Jobs run in this process through the :class:`~damperopt.api.service.runner.JobRunner`
the caller hands in; ``result.json`` is written by
:func:`~damperopt.api.service.jobspec.write_result`, as for the worker.
"""

from __future__ import annotations

import contextlib
import datetime as dt
import fcntl
import json
import os
import re
import shutil
import time
import uuid
from collections.abc import Callable
from contextlib import AbstractContextManager
from pathlib import Path
from typing import Any

from damperopt.api.service.settings import default_limits
from damperopt.api.service.jobspec import safe_name, write_result
from damperopt.api.service.runner import JobRunner, ProgressFn
from damperopt.errors import InputError
from damperopt.jsonio import fsync_dir, fsync_tree, write_json_atomic, write_text_atomic
from damperopt.spec import load_document

__all__ = ["run_nightly", "known_results", "index_markdown", "DATE_RE", "JOB_SUFFIXES", "STATUSES"]

DATE_RE = re.compile(r"\d{4}-\d{2}-\d{2}")
JOB_SUFFIXES = (".yaml", ".yml", ".json")
STATUSES = ("succeeded", "skipped", "failed", "invalid")

#: ``progress(label, total)``: a context manager yielding the job's progress callable (or None).
ProgressFactory = Callable[[str, int], AbstractContextManager[ProgressFn | None]]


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
            except (OSError, ValueError, AttributeError):
                continue
            if isinstance(h, str):
                mtime = f.stat().st_mtime
                if h not in out or mtime > out[h][0]:
                    out[h] = (mtime, job_dir.relative_to(results).as_posix())
    return {h: p for h, (_, p) in out.items()}


def not_a_job(doc: Any) -> str | None:
    """Why a document in the jobs folder is not a job, by schema (None: treat it as a job).

    A vehicle file (its top-level keys are the vehicle schema's, with ``front`` or ``rear``)
    or a scenario file (a registered scenario ``kind``) is not a job; anything else is
    handed to the runner, which reports it invalid if it is a broken job.
    """
    if not isinstance(doc, dict):
        return None
    from damperopt.models.scenario_registry import SPECS
    from damperopt.models.vehicle import Vehicle

    keys = set(doc)
    if keys & {"front", "rear"} and keys <= set(Vehicle.model_fields):
        return "a vehicle file (vehicle schema), not a job: skipped; a job names it with vehicle_file"
    if isinstance(doc.get("kind"), str) and doc["kind"] in SPECS:
        return f"a scenario file (kind {doc['kind']}), not a job: skipped; a job lists it under scenarios"
    return None


def index_markdown(index: dict) -> str:
    """``index.md``: the day's runs and their jobs as a Markdown table."""
    runs = index.get("runs") or [{"run": 1, "jobs_dir": index["jobs_dir"], "started_at": index.get("started_at"),
                                  "summary": index["summary"]}]
    lines = [f"# Nightly run {index['date']}", ""]
    for r in runs:
        s = r.get("summary") or {k: 0 for k in STATUSES}
        lines.append(f"- run {r['run']} (started {r.get('started_at')}), jobs from `{r['jobs_dir']}`: "
                     f"{s['succeeded']} succeeded, {s['skipped']} skipped (result already present or not a job "
                     f"file), {s['failed']} failed, {s['invalid']} invalid.")
    lines += ["", "| run | job file | name | status | objective change | evaluations | elapsed [s] | "
                  "result / error |",
              "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for e in index["jobs"]:
        oc = e.get("objective_change")
        change = "" if oc is None else f"{oc:+.1%}"
        detail = e.get("error") or (f"[{e['result']}](../{e['result']}/result.json)" if e.get("result")
                                    else e.get("reason") or "")
        detail = str(detail).replace("|", "\\|").replace("\n", " ")
        el = e.get("elapsed_s")
        lines.append(f"| {e.get('run', 1)} | {e['file']} | {e.get('name') or ''} | {e['status']} | {change} | "
                     f"{e.get('evaluations') if e.get('evaluations') is not None else ''} | "
                     f"{'' if el is None else f'{el:.1f}'} | {detail} |")
    return "\n".join(lines) + "\n"


def _write_index(day_dir: Path, index: dict) -> None:
    run = index["runs"][-1]
    counts = {k: 0 for k in STATUSES}
    for e in index["jobs"]:
        if e.get("run") == run["run"]:
            counts[e["status"]] += 1
    index["summary"] = run["summary"] = counts
    run["finished_at"] = index["finished_at"]
    write_json_atomic(day_dir / "index.json", index)
    write_text_atomic(day_dir / "index.md", index_markdown(index))


def _no_progress(_label: str, _total: int) -> AbstractContextManager[ProgressFn | None]:
    return contextlib.nullcontext(None)


def run_nightly(jobs_dir: Path, results: Path, runner: JobRunner, *, date: str | None = None, n_jobs: int = 1,
                backend: str = "loky", scheduler: str | None = None,
                progress: ProgressFactory | None = None,
                report: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Run every job file of ``jobs_dir`` into ``results/<date>/``; return the index.

    Parameters
    ----------
    jobs_dir, results : path
        The folder of job files; the results folder.
    runner : JobRunner
        The job contract.
    date : str, optional
        ``YYYY-MM-DD`` folder of the run (default: today, local time).
    n_jobs, backend, scheduler
        Passed to ``runner.run`` for each job.
    progress : callable, optional
        ``progress(label, total)`` -> context manager yielding the job's progress callable.
    report : callable, optional
        Called with one line per job as it is decided (``[i/n] name: ...``).

    Returns
    -------
    dict
        The index (also written as ``index.json``): ``date``, ``jobs`` (one entry per
        file with its ``status``), ``summary`` (counts per status).

    Raises
    ------
    InputError
        ``jobs_dir`` is not a folder or holds no job file; ``date`` is malformed;
        another run holds the day's lock.
    """
    say = report or (lambda _line: None)
    progress = progress or _no_progress
    jobs_dir, results = Path(jobs_dir), Path(results)
    if not jobs_dir.is_dir():
        raise InputError(f"JOBS_DIR = {str(jobs_dir)!r}: not a folder; give the folder of job files", field="JOBS_DIR")
    files = sorted(p for p in jobs_dir.iterdir() if p.is_file() and p.suffix.lower() in JOB_SUFFIXES)
    if not files:
        raise InputError(f"JOBS_DIR = {str(jobs_dir)!r}: no job files (*.yaml, *.yml, *.json)", field="JOBS_DIR")
    date = date or dt.date.today().isoformat()
    if not DATE_RE.fullmatch(date):
        raise InputError(f"--date = {date!r}: must be YYYY-MM-DD", field="--date")
    day_dir = results / date
    day_dir.mkdir(parents=True, exist_ok=True)

    with open(day_dir / ".nightly.lock", "w") as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise InputError(f"{day_dir}: another nightly run is writing here; wait for it to finish") from None
        for stale in day_dir.glob(".tmp-*"):  # left by an interrupted run
            shutil.rmtree(stale, ignore_errors=True)
        earlier, runs = _day_index(day_dir)
        started = dt.datetime.now(dt.timezone.utc).isoformat()
        k = len(runs) + 1
        runs.append({"run": k, "jobs_dir": str(jobs_dir), "started_at": started, "finished_at": None, "summary": None})
        index: dict[str, Any] = {"date": date, "jobs_dir": str(jobs_dir), "started_at": started,
                                 "finished_at": None, "jobs": earlier, "runs": runs}
        known = known_results(results)
        names: dict[str, str] = {}
        for i, path in enumerate(files, 1):
            tag = f"[{i}/{len(files)}]"
            entry: dict[str, Any] = {"run": k, "file": path.name, "name": None, "status": "invalid", "spec_hash": None,
                                     "result": None}
            index["jobs"].append(entry)
            try:
                document = load_document(path)
                why = not_a_job(document)
                if why:
                    entry.update(status="skipped", reason=why)
                    say(f"{tag} {path.name}: {why}")
                    _write_index(day_dir, index)
                    continue
                job = runner.parse(document, base_dir=path.resolve().parent)
                name = safe_name(job.name, f"{path.name}: name")
                if name in names:
                    raise InputError(f"{path.name}: name = {name!r}: already used by {names[name]}; job names must "
                                     "be unique within a nightly folder", field="name")
                names[name] = path.name
                entry["name"], entry["spec_hash"] = name, runner.spec_hash(job)
                evaluations = int(runner.count_evaluations(job))
                if runner.check_cost is not None:  # the CLI's limits: the defaults of the service's settings
                    runner.check_cost(job, default_limits())
            except InputError as exc:
                msg = str(exc) if str(exc).startswith(path.name) else f"{path.name}: {exc}"
                entry["error"] = msg
                say(f"{tag} {path.name}: invalid: {msg}")
                _write_index(day_dir, index)
                continue
            h = entry["spec_hash"]
            if h in known:
                entry.update(status="skipped", result=known[h], reason="a result for this spec hash exists")
                say(f"{tag} {name}: skipped (result in {known[h]})")
                _write_index(day_dir, index)
                continue
            _run_one(runner, job, name, day_dir, results, entry, known, tag, say, progress, evaluations,
                     n_jobs=n_jobs, backend=backend, scheduler=scheduler)
            _write_index(day_dir, index)
        index["finished_at"] = dt.datetime.now(dt.timezone.utc).isoformat()
        _write_index(day_dir, index)
    return index


def _day_index(day_dir: Path) -> tuple[list, list]:
    """The entries and runs already in the day's ``index.json`` (a second run appends)."""
    try:
        old = json.loads((day_dir / "index.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return [], []
    if not isinstance(old, dict) or not isinstance(old.get("jobs"), list):
        return [], []
    runs = old.get("runs") or [{"run": 1, "jobs_dir": old.get("jobs_dir"), "started_at": old.get("started_at"),
                                "finished_at": old.get("finished_at"), "summary": old.get("summary")}]
    jobs = [{**e, "run": e.get("run", 1)} for e in old["jobs"] if isinstance(e, dict)]
    return jobs, list(runs)


def _run_one(runner: JobRunner, job: Any, name: str, day_dir: Path, results: Path, entry: dict, known: dict,
             tag: str, say: Callable[[str], None], progress: ProgressFactory, evaluations: int, **run_kw: Any) -> None:
    tmp = day_dir / f".tmp-{name}-{os.getpid()}-{uuid.uuid4().hex[:6]}"
    say(f"{tag} {name}: running {evaluations} evaluations")
    t0 = time.perf_counter()
    try:
        with progress(name, evaluations) as bar:
            result = runner.run(job, tmp, progress=bar, **run_kw)
        doc = write_result(tmp, result)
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
        known[entry["spec_hash"]] = rel
        entry.update(status="succeeded", result=rel, evaluations=doc.get("evaluations"),
                     objective_change=doc.get("objective_change"), elapsed_s=time.perf_counter() - t0)
        say(f"{tag} {name}: succeeded in {time.perf_counter() - t0:.1f} s -> {final}")
    except InputError as exc:
        entry.update(status="invalid", error=f"{entry['file']}: {exc}")
        say(f"{tag} {name}: invalid: {exc}")
    except Exception as exc:  # noqa: BLE001 - one job's failure must not stop the night
        entry.update(status="failed", error=f"{type(exc).__name__}: {exc}", elapsed_s=time.perf_counter() - t0)
        say(f"{tag} {name}: failed: {type(exc).__name__}: {exc}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
