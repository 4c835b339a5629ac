"""Hardening of the HTTP API, in-process (TestClient): each defect of issue 16 as a test.

Requests never name server files; strict numbers and documents; cost limits checked
before a job is accepted; Content-Type, Host, queue limits, 405 Allow, truncated ids,
``Connection: close`` after a 5xx; a store fault answered 503 and healed without restart.
"""

from __future__ import annotations

import json
import sqlite3

import pytest
import sqlalchemy as sa
from fastapi.testclient import TestClient

from damperopt.api.service.runner import JobRunner, default_runner
from damperopt.api.service.settings import Settings
from damperopt.api.service.store import JobStore
from damperopt.api.web.app import create_app

CSV = "x_m,z_left_m,z_right_m\n" + "\n".join(f"{0.05 * k:.2f},0,0" for k in range(4001)) + "\n"


@pytest.fixture
def api(tmp_path):
    made = []

    def make(**kw):
        settings = Settings(results_dir=tmp_path / f"results{len(made)}", **kw)
        store = JobStore(settings.database)
        client = TestClient(create_app(settings, store), base_url="http://localhost")
        client.__enter__()
        made.append((client, store))
        return client, store

    yield make
    for client, store in made:
        client.__exit__(None, None, None)
        store.dispose()


def raw_post(client, doc_text: str, path: str = "/v1/jobs"):
    return client.post(path, content=doc_text.encode(), headers={"content-type": "application/json"})


# -- requests never name server files ------------------------------------------------------

@pytest.mark.parametrize("path", ["/etc/passwd", "road.csv", "../../etc/hostname"])
def test_a_csv_road_path_is_refused_naming_the_field(api, job_doc, path):
    client, store = api()
    doc = job_doc()
    doc["scenarios"][0]["road"] = {"kind": "csv", "path": path}
    r = client.post("/v1/jobs", json=doc)
    assert r.status_code == 422, r.text
    detail = r.json()["detail"]
    assert detail.startswith("scenarios.0.road.path") and "cannot name a file on the server" in detail
    assert "Expected" not in detail and "not found" not in detail  # nothing about the file's content
    assert store.list()[0] == []


def test_a_csv_road_travels_as_content(api, job_doc):
    client, _ = api()
    doc = job_doc()
    doc["scenarios"][0]["road"] = {"kind": "csv", "content": CSV}
    r = client.post("/v1/jobs", json=doc)
    assert r.status_code == 202, r.text


def test_vehicle_file_and_tyre_file_are_refused(api, job_doc):
    client, _ = api()
    doc = job_doc()
    doc["vehicle_file"] = "/etc/passwd"
    del doc["vehicle"]
    r = client.post("/v1/jobs", json=doc)
    assert r.status_code == 422 and r.json()["detail"].startswith("vehicle_file"), r.text
    doc = job_doc()
    doc["vehicle"]["front"]["tyre"] = {"model": "tir", "file": "/etc/passwd"}
    r = client.post("/v1/jobs", json=doc)
    assert r.status_code == 422 and "vehicle.front.tyre.file" in r.json()["detail"], r.text


# -- strict input ------------------------------------------------------------------------------

def _text_with(doc: dict, marker: str, literal: str) -> str:
    return json.dumps(doc).replace(json.dumps(marker), literal)


@pytest.mark.parametrize("where", ["length", "duration", "settle", "c"])
def test_overflowing_numbers_are_422(api, job_doc, where):
    client, _ = api()
    doc = job_doc()
    sc = doc["scenarios"][0]
    (sc["road"] if where in ("length", "c") else sc)[where] = "@@"
    r = raw_post(client, _text_with(doc, "@@", "1e309"))
    assert r.status_code == 422 and "finite" in r.json()["detail"], r.text


@pytest.mark.parametrize("mutate,field", [
    (lambda d: d["scenarios"][0]["road"].update(length="Infinity"), "scenarios.0.road.length"),
    (lambda d: d["scenarios"][0].update(duration="Infinity"), "scenarios.0.duration"),
    (lambda d: d["scenarios"][0].update(speed=True), "scenarios.0.speed"),
    (lambda d: d["scenarios"][0].update(speed="20"), "scenarios.0.speed"),
    (lambda d: d["vehicle"].update(sprung_mass=True), "vehicle.sprung_mass"),
    (lambda d: d["vehicle"].update(sprung_mass="278.2"), "vehicle.sprung_mass"),
    (lambda d: d["vehicle"]["front"].update(motion_ratio=True), "vehicle.front.motion_ratio"),
    (lambda d: d["vehicle"]["front"].update(motion_ratio="1.0"), "vehicle.front.motion_ratio"),
    (lambda d: d["search"].update(coupled="yes"), "search.coupled"),
    (lambda d: d["search"].update(grid={"c": "5"}), "search.grid.c"),
    (lambda d: d["search"].update(grid={"c": True}), "search.grid.c"),
    (lambda d: d["search"].update(method="scipy", options={"budget": "x"}), "search.options.budget"),
    (lambda d: d["search"].update(method="scipy", options={"budget": -5}), "search.options.budget"),
    (lambda d: d["search"].update(method="scipy", options={"popsize": -1}), "search.options.popsize"),
    (lambda d: d["search"].update(method="scipy", options={"maxiter": 2.5}), "search.options.maxiter"),
    (lambda d: d["search"].update(method="surrogate", options={"popsize": 8}), "search.options.popsize"),
    (lambda d: d["search"].update(max_evaluations=-1), "search.max_evaluations"),
])
def test_loose_types_are_422_naming_the_field(api, job_doc, mutate, field):
    client, _ = api()
    doc = job_doc()
    mutate(doc)
    r = client.post("/v1/jobs", json=doc)
    assert r.status_code == 422 and field in r.json()["detail"], r.text


def test_a_unit_string_in_the_vehicle_is_still_a_number(api, job_doc):
    client, _ = api()
    doc = job_doc()
    doc["vehicle"]["front"]["spring_rate"] = "61 N/mm"
    assert client.post("/v1/jobs", json=doc).status_code == 202


@pytest.mark.parametrize("where", ["top", "vehicle", "options"])
def test_deep_json_is_4xx(api, job_doc, where):
    client, _ = api()
    doc = job_doc()
    deep = "[" * 1000 + "]" * 1000
    if where == "top":
        text = deep
    elif where == "vehicle":
        doc["vehicle"]["notes"] = "@@"
        text = _text_with(doc, "@@", deep)
    else:
        doc["search"]["options"] = {"x": "@@"}
        text = _text_with(doc, "@@", deep)
    r = raw_post(client, text)
    assert r.status_code == 422 and "nested" in r.json()["detail"], r.text
    # a moderately deep document (within the body's limit) is refused by the job contract
    doc = job_doc()
    doc["vehicle"]["notes"] = "@@"
    r = raw_post(client, _text_with(doc, "@@", "[" * 40 + "]" * 40))
    assert r.status_code == 422 and "vehicle.notes" in r.json()["detail"], r.text


def test_analyse_set_values_nested_deep_are_422(api, job_doc):
    client, _ = api()
    vehicle = job_doc()["vehicle"]
    for value in ("[" * 1000 + "]" * 1000, "{a: " * 300 + "1" + "}" * 300):
        r = client.post("/v1/analyse", json={"vehicle": vehicle, "set": [f"front.damper.c={value}"]})
        assert r.status_code == 422 and "set.0" in r.json()["detail"], r.text
    r = client.post("/v1/analyse", json={"vehicle": vehicle, "set": ["front.motion_ratio='1.0'"]})
    assert r.status_code == 422, r.text
    assert client.post("/v1/analyse", json={"vehicle": vehicle, "set": ["front.damper.c=3000"]}).status_code == 200


# -- cost limits -----------------------------------------------------------------------------

@pytest.mark.parametrize("mutate,field,limit", [
    (lambda d: d["search"].update(method="scipy", options={"popsize": 2000, "maxiter": 5000}, max_evaluations=10 ** 9),
     "search.options.popsize", "DAMPEROPT_MAX_EVALUATIONS"),
    (lambda d: d["scenarios"][0].update(duration=1e7), "scenarios.0.duration", "DAMPEROPT_MAX_SIMULATION_STEPS"),
    (lambda d: d["scenarios"][0]["road"].update(length=1e12), "scenarios.0.road.length", "DAMPEROPT_MAX_ROAD_SAMPLES"),
    (lambda d: d["scenarios"][0].update(step=1e-300), "scenarios.0.step", "DAMPEROPT_MAX_SIMULATION_STEPS"),
    (lambda d: d["search"].update(grid={"c": 10 ** 6}, max_evaluations=10 ** 9), "search.grid.c",
     "DAMPEROPT_MAX_EVALUATIONS"),
])
def test_costly_jobs_are_refused_naming_the_field_and_the_limit(api, job_doc, mutate, field, limit):
    client, store = api()
    doc = job_doc()
    mutate(doc)
    r = client.post("/v1/jobs", json=doc)
    assert r.status_code == 422, r.text
    assert r.json()["detail"].startswith(field) and limit in r.json()["detail"], r.text
    assert store.list()[0] == []


def test_total_steps_and_batch_memory_are_limited_by_settings(api, job_doc):
    client, _ = api(max_total_steps=1e5)
    r = client.post("/v1/jobs", json=job_doc())
    assert r.status_code == 422 and "DAMPEROPT_MAX_TOTAL_STEPS" in r.json()["detail"], r.text
    client, _ = api(max_batch_bytes=4096)
    r = client.post("/v1/jobs", json=job_doc())
    assert r.status_code == 422 and "DAMPEROPT_MAX_BATCH_BYTES" in r.json()["detail"], r.text
    assert r.json()["detail"].startswith("scenarios.0.duration")


def test_the_progress_total_is_the_real_evaluation_count(api, job_doc):
    from damperopt.optimizer.jobs import parse_job, search_evaluations

    client, _ = api()
    doc = job_doc()
    doc["search"].update(method="scipy", options={"popsize": 4, "maxiter": 3, "polish_maxfev": 10}, grid={})
    r = client.post("/v1/jobs", json=doc)
    assert r.status_code == 202, r.text
    # one active parameter: population 2 ** ceil(log2(max(5, 4))) = 8, for 4 generations, + 10 polish
    assert search_evaluations(parse_job(doc)) == 8 * 4 + 10
    assert r.json()["progress"]["total"] > 0


# -- HTTP ----------------------------------------------------------------------------------

@pytest.mark.parametrize("headers,body", [
    ({"content-type": "text/plain"}, b"{}"),
    ({"content-type": "application/x-www-form-urlencoded"}, b"name=x"),
    ({"content-type": "multipart/form-data; boundary=x"}, b"--x--"),
    ({}, b"{}"),
])
def test_post_needs_application_json(api, headers, body):
    client, _ = api()
    for path in ("/v1/jobs", "/v1/analyse", "/v1/logs/show"):
        r = client.post(path, content=body, headers=headers)
        assert r.status_code == 415 and "application/json" in r.json()["detail"], (path, r.text)


def test_host_is_checked(api):
    client, _ = api()
    assert client.get("/v1/jobs", headers={"host": "localhost:8000"}).status_code == 200
    assert client.get("/v1/jobs", headers={"host": "[::1]:8000"}).status_code == 200
    r = client.get("/v1/jobs", headers={"host": "evil.example"})
    assert r.status_code == 400 and "evil.example" in r.json()["detail"]
    client, _ = api(allowed_hosts="damper.lab, 127.0.0.1")
    assert client.get("/v1/health", headers={"host": "damper.lab:80"}).status_code == 200
    assert client.get("/v1/health", headers={"host": "localhost"}).status_code == 400
    client, _ = api(allowed_hosts="*")
    assert client.get("/v1/health", headers={"host": "anything.example"}).status_code == 200


def test_queue_limits_per_client_and_total(api, job_doc):
    client, _ = api(max_queued_per_client=2, max_queued=3)
    assert [client.post("/v1/jobs", json=job_doc(name=f"a{i}")).status_code for i in range(2)] == [202, 202]
    r = client.post("/v1/jobs", json=job_doc(name="a2"))
    assert r.status_code == 429 and r.headers["retry-after"] == "5" and "max_queued_per_client" in r.json()["detail"]
    # another client (the same store, another address) still has room, up to the total
    other = TestClient(client.app, base_url="http://localhost", client=("10.0.0.9", 5000))
    assert other.post("/v1/jobs", json=job_doc(name="b0")).status_code == 202
    r = other.post("/v1/jobs", json=job_doc(name="b1"))
    assert r.status_code == 429 and "max_queued = 3" in r.json()["detail"]


def test_405_names_the_allowed_methods_and_ids_are_truncated(api):
    client, _ = api()
    r = client.put("/v1/jobs")
    assert r.status_code == 405 and r.headers["allow"] == "GET, POST"
    r = client.patch("/v1/jobs/abc")
    assert r.status_code == 405 and r.headers["allow"] == "DELETE, GET"
    long_id = "x" * 20_000
    for method, path in (("get", ""), ("post", "/cancel"), ("delete", "")):
        r = getattr(client, method)(f"/v1/jobs/{long_id}{path}")
        assert r.status_code == 404 and len(r.json()["detail"]) < 120, (method, path)


def test_a_server_error_closes_the_connection(tmp_path, job_doc):
    def broken(data, base_dir=None):
        raise RuntimeError("a bug")

    base = default_runner()
    runner = JobRunner(parse=broken, spec_hash=base.spec_hash, count_evaluations=base.count_evaluations, run=base.run)
    settings = Settings(results_dir=tmp_path / "results")
    store = JobStore(settings.database)
    with TestClient(create_app(settings, store, runner), base_url="http://localhost",
                    raise_server_exceptions=False) as client:
        r = client.post("/v1/jobs", json=job_doc())
        assert r.status_code == 500 and r.headers["connection"] == "close"
        assert "RuntimeError" in r.json()["detail"] and "a bug" not in r.json()["detail"]
    store.dispose()


# -- a store that heals --------------------------------------------------------------------------

class ReadOnlyShim:
    """A fault shim at the storage layer: while ``on``, every write statement fails as SQLite
    fails on a read-only database file (what a chmod or a remount does; root ignores chmod)."""

    def __init__(self, store: JobStore, message: str = "attempt to write a readonly database"):
        self.on, self.message = False, message
        sa.event.listen(store.engine, "before_cursor_execute", self._check)

    def _check(self, conn, cursor, statement, *args):
        head = statement.lstrip().split(None, 1)[0].upper()
        if self.on and head in ("INSERT", "UPDATE", "DELETE"):
            raise sqlite3.OperationalError(self.message)


@pytest.mark.parametrize("message,reason", [
    ("attempt to write a readonly database", "read-only"),
    ("database or disk is full", "disk is full"),
])
def test_a_store_fault_is_503_with_retry_after_and_heals(api, job_doc, message, reason):
    client, store = api()
    shim = ReadOnlyShim(store, message)
    shim.on = True
    r = client.post("/v1/jobs", json=job_doc())
    assert r.status_code == 503 and r.headers["retry-after"] == "5" and r.headers["connection"] == "close"
    assert reason in r.json()["reason"] and reason in r.json()["detail"]
    h = client.get("/v1/health")
    assert h.status_code == 200 and h.json()["status"] == "degraded" and h.json()["writable"] is False
    assert any(reason in x for x in h.json()["reasons"])
    assert client.get("/v1/jobs").status_code == 200  # reads still answer
    shim.on = False  # the fault clears: the next request works, no restart
    r = client.post("/v1/jobs", json=job_doc())
    assert r.status_code == 202, r.text
    assert client.get("/v1/health").json()["writable"] is True


def test_a_connection_error_resets_the_pool(tmp_path):
    store = JobStore(f"sqlite:///{tmp_path / 'jobs.sqlite3'}")
    seen = []
    sa.event.listen(store.engine, "connect", lambda c, r: seen.append(id(c)))
    store.ping()
    first = list(seen)
    shim = ReadOnlyShim(store)
    shim.on = True
    from damperopt.api.service.store import StoreUnavailable

    with pytest.raises(StoreUnavailable, match="read-only"):
        store.create_job(name="a", spec={"name": "a"}, spec_hash="h")
    shim.on = False
    store.create_job(name="a", spec={"name": "a"}, spec_hash="h")
    assert len(seen) > len(first)  # a fresh connection, not the one that saw the fault
    store.dispose()


def test_the_cli_reads_a_csv_road_relative_to_the_job_file(tmp_path, job_doc):
    """The command line keeps reading local files: the path is relative to the job file, and
    its content goes into the job (the hash covers it; the service would never read it)."""
    import yaml

    from damperopt.errors import InputError
    from damperopt.optimizer.jobs import load_job, spec_hash

    (tmp_path / "roads").mkdir()
    (tmp_path / "roads" / "measured.csv").write_text(CSV)
    doc = job_doc()
    doc["scenarios"][0]["road"] = {"kind": "csv", "path": "roads/measured.csv"}
    (tmp_path / "job.yaml").write_text(yaml.safe_dump(doc))
    job = load_job(tmp_path / "job.yaml")
    assert job.scenarios[0].road == {"kind": "csv", "content": CSV}
    inline = dict(doc, scenarios=[dict(doc["scenarios"][0], road={"kind": "csv", "content": CSV})])
    (tmp_path / "inline.yaml").write_text(yaml.safe_dump(inline))
    assert spec_hash(load_job(tmp_path / "inline.yaml")) == spec_hash(job)
    (tmp_path / "roads" / "measured.csv").unlink()
    with pytest.raises(InputError, match=r"scenarios\.0\.road\.path = 'roads/measured.csv': cannot be read"):
        load_job(tmp_path / "job.yaml")
