"""``damperopt nightly``: every job file, index.{json,md}, exit 1 on failure, no recompute, resume after kill."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

pytestmark = pytest.mark.slow
ROOT = Path(__file__).resolve().parents[2]
DATE = "2026-01-15"


def _jobs_dir(tmp_path: Path, job_doc) -> Path:
    d = tmp_path / "jobs"
    d.mkdir()
    for name, seed in (("alpha", 1), ("bravo", 2)):
        doc = job_doc(name=name, seed=seed, grid=4, points=5, duration=5.0, length=150.0)
        doc.pop("vehicle")
        doc["vehicle_file"] = "../car.yaml"  # relative to the job file, as the CLI allows
        (d / f"{name}.yaml").write_text(yaml.safe_dump(doc))
    (d / "notes.txt").write_text("not a job: ignored (wrong suffix)")
    (tmp_path / "car.yaml").write_text((ROOT / "examples" / "ure05e_vehicle.yaml").read_text())
    bad = job_doc(name="charlie")
    bad["search"]["parameters"]["c"] = [1000, -5]
    (d / "charlie.json").write_text(json.dumps(bad))
    return d


def _nightly(jobs: Path, results: Path, *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "damperopt.api.cli", "nightly", str(jobs), "--results", str(results),
                           "--date", DATE, *extra], capture_output=True, text=True, cwd=ROOT, timeout=300)


def test_nightly_runs_skips_and_reports(tmp_path, job_doc):
    jobs = _jobs_dir(tmp_path, job_doc)
    results = tmp_path / "results"
    first = _nightly(jobs, results)
    assert first.returncode == 1, first.stderr  # charlie is invalid
    day = results / DATE
    index = json.loads((day / "index.json").read_text())
    status = {e["file"]: e["status"] for e in index["jobs"]}
    assert status == {"alpha.yaml": "succeeded", "bravo.yaml": "succeeded", "charlie.json": "invalid"}
    charlie = next(e for e in index["jobs"] if e["file"] == "charlie.json")
    assert "search.parameters.c" in charlie["error"]
    assert index["summary"] == {"succeeded": 2, "skipped": 0, "failed": 0, "invalid": 1}
    for name in ("alpha", "bravo"):
        res = json.loads((day / name / "result.json").read_text())
        assert res["name"] == name and (day / name / "revalving.csv").is_file()
        assert all((day / name / a).is_file() for a in res["artifacts"])
    md = (day / "index.md").read_text()
    assert "| alpha.yaml | alpha | succeeded |" in md and "| charlie.json |" in md and "invalid" in md
    assert not list(day.glob(".tmp-*"))
    mtimes = {n: (day / n / "result.json").stat().st_mtime_ns for n in ("alpha", "bravo")}

    second = _nightly(jobs, results)
    assert second.returncode == 1
    index = json.loads((day / "index.json").read_text())
    assert {e["file"]: e["status"] for e in index["jobs"]} == {
        "alpha.yaml": "skipped", "bravo.yaml": "skipped", "charlie.json": "invalid"}
    assert {n: (day / n / "result.json").stat().st_mtime_ns for n in ("alpha", "bravo")} == mtimes
    assert "2 skipped" in second.stdout

    (jobs / "charlie.json").unlink()
    assert _nightly(jobs, results).returncode == 0


def test_nightly_resumes_after_kill(tmp_path, job_doc):
    jobs = tmp_path / "jobs"
    jobs.mkdir()
    for name, seed in (("a1", 1), ("a2", 2), ("a3", 3)):
        (jobs / f"{name}.json").write_text(json.dumps(job_doc(name=name, seed=seed, grid=4, points=5,
                                                              duration=5.0, length=150.0)))
    results = tmp_path / "results"
    day = results / DATE
    p = subprocess.Popen([sys.executable, "-m", "damperopt.api.cli", "nightly", str(jobs), "--results", str(results),
                          "--date", DATE, "--quiet"], cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    end = time.monotonic() + 120
    while time.monotonic() < end and not (day / "a1" / "result.json").is_file():
        time.sleep(0.05)
    assert (day / "a1" / "result.json").is_file()
    os.kill(p.pid, signal.SIGKILL)  # mid-run: a2 is in progress
    p.wait()
    assert not (day / "a3").exists()
    before = (day / "a1" / "result.json").stat().st_mtime_ns
    again = _nightly(jobs, results, "--quiet")
    assert again.returncode == 0, again.stderr
    index = json.loads((day / "index.json").read_text())
    st = {e["name"]: e["status"] for e in index["jobs"]}
    assert st["a1"] == "skipped" and st["a3"] == "succeeded" and st["a2"] in ("succeeded", "skipped")
    assert (day / "a1" / "result.json").stat().st_mtime_ns == before
    assert not list(day.glob(".tmp-*"))


def test_nightly_bad_folder_exits_2(tmp_path):
    r = _nightly(tmp_path / "nope", tmp_path / "results")
    assert r.returncode == 2 and "JOBS_DIR" in r.stderr and "Traceback" not in r.stderr


def test_run_nightly_in_process_with_a_stand_in_runner(tmp_path, monkeypatch):
    """The service function itself, on the stand-in runner: statuses, strict result.json, progress, report."""
    import contextlib

    from damperopt.api.service.nightly import run_nightly
    from damperopt.api.service.runner import load_runner

    monkeypatch.syspath_prepend(str(Path(__file__).resolve().parent))
    runner = load_runner("standin_jobs:RUNNER")
    jobs = tmp_path / "jobs"
    jobs.mkdir()
    for name, doc in {"a.json": {"name": "ok-1", "seconds": 0.01}, "b.yaml": {"name": "nan-1", "mode": "nan",
                                                                                "seconds": 0.01},
                      "c.json": {"name": "err-1", "mode": "error", "seconds": 0.01}, "d.json": {"mode": "ok"},
                      "e.json": {"name": "Bad Name"}}.items():
        (jobs / name).write_text(json.dumps(doc) if name.endswith(".json") else yaml.safe_dump(doc))
    calls, lines = [], []

    @contextlib.contextmanager
    def progress(label, total):
        calls.append((label, total))
        yield lambda done, tot, msg="": calls.append((label, done, tot))

    index = run_nightly(jobs, tmp_path / "results", runner, date=DATE, progress=progress, report=lines.append)
    st = {e["file"]: e["status"] for e in index["jobs"]}
    assert st == {"a.json": "succeeded", "b.yaml": "succeeded", "c.json": "failed", "d.json": "invalid",
                  "e.json": "invalid"}
    assert index["summary"] == {"succeeded": 2, "skipped": 0, "failed": 1, "invalid": 2}
    day = tmp_path / "results" / DATE
    doc = json.loads((day / "nan-1" / "result.json").read_text(),
                     parse_constant=lambda c: pytest.fail(f"{c} in result.json"))
    assert doc["objective"] is None and doc["windows"]["front"]["c"] == [1.0, None]
    assert ("ok-1", 4) in calls and ("ok-1", 3, 4) in calls
    assert any("err-1: failed: RuntimeError: the model diverged" in x for x in lines)
    assert "name: required field is missing" in next(e for e in index["jobs"] if e["file"] == "d.json")["error"]
    assert json.loads((day / "index.json").read_text())["summary"] == index["summary"]
    again = run_nightly(jobs, tmp_path / "results", runner, date="2026-01-16")
    assert {e["file"]: e["status"] for e in again["jobs"] if e["status"] == "skipped"} == {
        "a.json": "skipped", "b.yaml": "skipped"}
