"""``nightly``: only job documents run (a vehicle or scenario file in the jobs folder is skipped
with a note, by schema, whatever its name), and a second run on the same date appends to the
day's index."""

import json
from pathlib import Path

import yaml

from damperopt.api.service.nightly import not_a_job, run_nightly
from damperopt.api.service.runner import load_runner

ROOT = Path(__file__).resolve().parents[2]
DATE = "2026-02-01"


def _runner(monkeypatch):
    monkeypatch.syspath_prepend(str(Path(__file__).resolve().parent))
    return load_runner("standin_jobs:RUNNER")


def test_vehicle_and_scenario_files_are_not_jobs_by_schema():
    vehicle = yaml.safe_load((ROOT / "examples" / "ure05e_vehicle.yaml").read_text())
    assert "vehicle file" in not_a_job(vehicle)
    assert "scenario file" in not_a_job(yaml.safe_load((ROOT / "examples" / "scenarios" / "bump.yaml").read_text()))
    job = yaml.safe_load((ROOT / "examples" / "quarter_car_job.yaml").read_text())
    assert not_a_job(job) is None
    assert not_a_job({"name": "x", "front": {}, "search": {}}) is None   # a (broken) job: the runner says why
    assert not_a_job([1, 2]) is None


def test_vehicle_file_named_like_a_job_is_skipped_and_second_run_appends(tmp_path, monkeypatch):
    runner = _runner(monkeypatch)
    jobs = tmp_path / "jobs"
    jobs.mkdir()
    (jobs / "a.json").write_text(json.dumps({"name": "ok-1", "seconds": 0.01}))
    (jobs / "job_car.yaml").write_text((ROOT / "examples" / "ure05e_vehicle.yaml").read_text())
    results = tmp_path / "results"
    first = run_nightly(jobs, results, runner, date=DATE)
    st = {e["file"]: (e["status"], e.get("reason", "")) for e in first["jobs"]}
    assert st["a.json"][0] == "succeeded"
    assert st["job_car.yaml"][0] == "skipped" and "vehicle file" in st["job_car.yaml"][1]
    assert first["summary"] == {"succeeded": 1, "skipped": 1, "failed": 0, "invalid": 0}

    (jobs / "b.json").write_text(json.dumps({"name": "ok-2", "seconds": 0.01}))
    second = run_nightly(jobs, results, runner, date=DATE)
    day = results / DATE
    index = json.loads((day / "index.json").read_text())
    assert [r["run"] for r in index["runs"]] == [1, 2]
    assert [(e["run"], e["file"], e["status"]) for e in index["jobs"]] == [
        (1, "a.json", "succeeded"), (1, "job_car.yaml", "skipped"),
        (2, "a.json", "skipped"), (2, "b.json", "succeeded"), (2, "job_car.yaml", "skipped")]
    assert second["summary"] == index["summary"] == {"succeeded": 1, "skipped": 2, "failed": 0, "invalid": 0}
    assert index["runs"][0]["summary"] == first["summary"]
    md = (day / "index.md").read_text()
    assert "- run 1 " in md and "- run 2 " in md
    assert "| 1 | a.json | ok-1 | succeeded |" in md and "| 2 | b.json | ok-2 | succeeded |" in md
    assert "vehicle file" in md
