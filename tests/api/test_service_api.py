"""The HTTP API through TestClient: every route, status, header and error of docs/service.md.

No worker runs here; a finished job is made by driving the store as a worker would.
"""

from __future__ import annotations

import json
import math

import pytest
import yaml
from fastapi.testclient import TestClient

from damperopt.api.web.app import create_app
from damperopt.api.service.settings import Settings
from damperopt.api.service.store import JobStatus, JobStore

from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture
def app_env(tmp_path):
    settings = Settings(results_dir=tmp_path / "results", max_evaluations=1000)
    store = JobStore(settings.database)
    with TestClient(create_app(settings, store)) as client:
        yield client, store, settings
    store.dispose()


def test_submit_answers_202_with_location_committed(job_doc, app_env):
    client, store, _ = app_env
    r = client.post("/v1/jobs", json=job_doc())
    assert r.status_code == 202, r.text
    body = r.json()
    assert r.headers["location"] == f"/v1/jobs/{body['id']}"
    assert body["status"] == "queued" and body["name"] == "qc-small" and body["attempt"] == 0
    assert body["progress"] == {"done": 0, "total": body["progress"]["total"], "message": "queued"}
    assert body["links"]["self"] == r.headers["location"] and len(body["spec_hash"]) == 64
    assert store.get(body["id"]).status is JobStatus.QUEUED
    got = client.get(r.headers["location"]).json()
    assert set(got) >= {"id", "name", "status", "progress", "attempt", "created_at", "started_at", "updated_at",
                        "finished_at", "error", "links"}
    assert got["error"] is None and got["started_at"] is None and got["created_at"].endswith("Z")


def test_idempotency_key(job_doc, app_env):
    client, _, _ = app_env
    doc = job_doc()
    a = client.post("/v1/jobs", json=doc, headers={"Idempotency-Key": "nightly-42"})
    b = client.post("/v1/jobs", json=doc, headers={"Idempotency-Key": "nightly-42"})
    assert a.status_code == b.status_code == 202 and a.json()["id"] == b.json()["id"]
    assert b.headers["location"] == a.headers["location"] and b.headers["idempotent-replayed"] == "true"
    other = client.post("/v1/jobs", json=job_doc(name="other"), headers={"Idempotency-Key": "nightly-42"})
    assert other.status_code == 422 and "Idempotency-Key = 'nightly-42': already used" in other.json()["detail"]
    c = client.post("/v1/jobs", json=doc)
    assert c.json()["id"] != a.json()["id"]
    assert len(client.get("/v1/jobs").json()["jobs"]) == 2


@pytest.mark.parametrize("mutate, message", [
    (lambda d: d.update(name="Bad Name"), "name = 'Bad Name'"),
    (lambda d: d["search"].update(method="magic"), "search.method"),
    (lambda d: d["vehicle"]["front"].update(spring_rate=-1.0), "vehicle.front.spring_rate"),
    (lambda d: d.update(colour="red"), "colour: unknown key"),
    (lambda d: (d.pop("vehicle"), d.update(vehicle_file="../../etc/passwd")), "vehicle_file: a path is not accepted"),
])
def test_invalid_job_is_422_naming_the_field(job_doc, app_env, mutate, message):
    client, store, _ = app_env
    doc = job_doc()
    mutate(doc)
    r = client.post("/v1/jobs", json=doc)
    assert r.status_code == 422 and message in r.json()["detail"], r.text
    assert store.list()[0] == []


def test_too_many_evaluations_is_422(job_doc, app_env):
    client, _, settings = app_env
    r = client.post("/v1/jobs", json=job_doc(grid=2000, points=5))
    assert r.status_code == 422
    assert f"at most {settings.max_evaluations}" in r.json()["detail"] and "DAMPEROPT_MAX_EVALUATIONS" in r.json()["detail"]


def test_body_limits(job_doc, app_env):
    client, _, _ = app_env
    doc = job_doc()
    doc["vehicle"]["name"] = "x" * (1024 * 1024)
    r = client.post("/v1/jobs", json=doc)
    assert r.status_code == 413 and "1 MiB" in r.json()["detail"]
    assert client.post("/v1/jobs", content=b"{not json", headers={"content-type": "application/json"}).status_code == 422
    assert client.post("/v1/jobs", content=b"[1, 2]", headers={"content-type": "application/json"}).status_code == 422
    assert client.post("/v1/jobs", content=b"[1, 2]").status_code == 415
    nan = client.post("/v1/jobs", content=b'{"name": NaN}', headers={"content-type": "application/json"})
    assert nan.status_code == 422 and "NaN" in nan.json()["detail"]


def test_list_filter_limit_cursor(job_doc, app_env):
    client, _, _ = app_env
    ids = [client.post("/v1/jobs", json=job_doc(name=f"j{i}")).json()["id"] for i in range(5)]
    client.post(f"/v1/jobs/{ids[0]}/cancel")
    page = client.get("/v1/jobs", params={"limit": 2}).json()
    assert [j["id"] for j in page["jobs"]] == ids[::-1][:2] and page["next_cursor"]
    rest = client.get("/v1/jobs", params={"limit": 10, "cursor": page["next_cursor"]}).json()
    assert [j["id"] for j in rest["jobs"]] == ids[::-1][2:] and rest["next_cursor"] is None
    assert [j["id"] for j in client.get("/v1/jobs?status=cancelled").json()["jobs"]] == [ids[0]]
    bad = client.get("/v1/jobs?status=exploded")
    assert bad.status_code == 422 and "status" in bad.json()["detail"]
    assert client.get("/v1/jobs?limit=0").status_code == 422
    assert client.get("/v1/jobs?cursor=zz").status_code == 422


def test_unknown_job_is_404_everywhere(app_env):
    client, _, _ = app_env
    jid = "0" * 32
    for method, path in [("get", ""), ("post", "/cancel"), ("delete", ""), ("get", "/result"), ("get", "/windows"),
                         ("get", "/revalving"), ("get", "/artifacts/x.png")]:
        r = getattr(client, method)(f"/v1/jobs/{jid}{path}")
        assert r.status_code == 404, (method, path)
        assert "not found" in r.json()["detail"]


def test_cancel_and_delete(job_doc, app_env):
    client, store, _ = app_env
    jid = client.post("/v1/jobs", json=job_doc()).json()["id"]
    assert client.delete(f"/v1/jobs/{jid}").status_code == 409  # live
    r = client.post(f"/v1/jobs/{jid}/cancel")
    assert r.status_code == 200 and r.json()["status"] == "cancelled"
    assert client.post(f"/v1/jobs/{jid}/cancel").status_code == 200  # already cancelled
    res = client.get(f"/v1/jobs/{jid}/result")
    assert res.status_code == 409 and res.json()["status"] == "cancelled"
    assert client.delete(f"/v1/jobs/{jid}").status_code == 204
    assert client.get(f"/v1/jobs/{jid}").status_code == 404
    # running: 202 and cancelling, until the worker has stopped it
    jid = client.post("/v1/jobs", json=job_doc()).json()["id"]
    job = store.claim("w", 30)
    r = client.post(f"/v1/jobs/{jid}/cancel")
    assert r.status_code == 202 and r.json()["status"] == "cancelling"
    assert client.delete(f"/v1/jobs/{jid}").status_code == 409
    store.mark_cancelled(jid, job.attempt, "w")
    assert client.get(f"/v1/jobs/{jid}").json()["status"] == "cancelled"


def _finish(store, settings, jid: str, result: dict, files: dict[str, bytes]) -> None:
    job = store.claim("w", 30)
    assert job.id == jid
    d = settings.results_dir / "jobs" / jid / "attempt-1"
    d.mkdir(parents=True)
    (d / "result.json").write_text(json.dumps(result))  # may hold NaN, as a careless runner would write
    for name, data in files.items():
        (d / name).write_bytes(data)
    store.complete(jid, 1, "w", f"jobs/{jid}/attempt-1")


def test_result_windows_revalving_artifacts(job_doc, app_env):
    client, store, settings = app_env
    jid = client.post("/v1/jobs", json=job_doc()).json()["id"]
    assert client.get(f"/v1/jobs/{jid}/windows").status_code == 409
    result = {"name": "qc-small", "windows": {"front": {"c": [3000.0, 4000.0]}}, "objective_change": float("nan"),
              "artifacts": ["damper_curves.png"]}
    png = b"\x89PNG\r\n\x1a\n" + b"0" * 100
    _finish(store, settings, jid, result, {"damper_curves.png": png, "secret.png": png,
                                           "revalving.csv": b"velocity_m_s,compression_min_N\n0.05,100\n",
                                           "revalving.md": b"# Revalving\n", "revalving.json": b'{"axles": {}}'})
    r = client.get(f"/v1/jobs/{jid}/result")
    assert r.status_code == 200 and r.json()["objective_change"] is None  # never NaN on the wire
    assert "NaN" not in r.text
    assert client.get(f"/v1/jobs/{jid}/windows").json() == {"front": {"c": [3000.0, 4000.0]}}
    csv = client.get(f"/v1/jobs/{jid}/revalving?format=csv")
    assert csv.headers["content-type"].startswith("text/csv") and csv.text.startswith("velocity_m_s")
    assert client.get(f"/v1/jobs/{jid}/revalving?format=md").headers["content-type"].startswith("text/markdown")
    assert client.get(f"/v1/jobs/{jid}/revalving").json() == {"axles": {}}
    assert client.get(f"/v1/jobs/{jid}/revalving?format=pdf").status_code == 422
    a = client.get(f"/v1/jobs/{jid}/artifacts/damper_curves.png")
    assert a.status_code == 200 and a.headers["content-type"] == "image/png" and a.content == png
    for name in ["secret.png", "result.json", "..%2F..%2Fjobs.sqlite3", "%2Fetc%2Fpasswd", ".hidden.png"]:
        assert client.get(f"/v1/jobs/{jid}/artifacts/{name}").status_code == 404, name
    assert client.post(f"/v1/jobs/{jid}/cancel").status_code == 409
    assert client.delete(f"/v1/jobs/{jid}").status_code == 204
    assert not (settings.results_dir / "jobs" / jid).exists()


def test_token_auth(tmp_path):
    settings = Settings(results_dir=tmp_path, api_token="s3cret")
    with TestClient(create_app(settings)) as client:
        assert client.get("/v1/health").status_code == 200
        for method, path in [("get", "/v1/jobs"), ("post", "/v1/jobs"), ("get", "/v1/jobs/x"),
                             ("post", "/v1/analyse")]:
            r = getattr(client, method)(path)
            assert r.status_code == 401 and r.headers["www-authenticate"] == "Bearer", path
        assert client.get("/v1/jobs", headers={"Authorization": "Bearer wrong"}).status_code == 401
        assert client.get("/v1/jobs", headers={"Authorization": "Basic s3cret"}).status_code == 401
        assert client.get("/v1/jobs", headers={"Authorization": "Bearer s3cret"}).status_code == 200
        spec = client.get("/openapi.json").json()
        assert spec["components"]["securitySchemes"]["bearer"]["scheme"] == "bearer"


def test_health_and_openapi(app_env):
    client, store, _ = app_env
    h = client.get("/v1/health").json()
    # no worker yet: the API answers, queued jobs would wait
    assert h["status"] == "degraded" and h["database"] == "sqlite" and h["workers"] == 0
    assert h["writable"] is True and h["free_bytes"] > 0 and h["reasons"] == ["no live worker: queued jobs wait"]
    store.worker_heartbeat("w1", 3)
    h = client.get("/v1/health").json()
    assert h["workers"] == 3 and h["status"] == "ok" and h["reasons"] == []
    spec = client.get("/openapi.json").json()
    comps = spec["components"]["schemas"]
    assert {"JobCreate", "JobPublic", "JobList", "AnalyseRequest"} <= set(comps)
    assert {"name", "scenarios", "search"} <= set(comps["JobCreate"]["properties"])
    post = spec["paths"]["/v1/jobs"]["post"]
    assert post["requestBody"]["content"]["application/json"]["schema"] == {"$ref": "#/components/schemas/JobCreate"}
    assert {"202", "413", "422"} <= set(post["responses"])
    # the result route answers the optimiser's JobResult (docs/result.schema.json)
    ok = spec["paths"]["/v1/jobs/{job_id}/result"]["get"]["responses"]["200"]
    assert ok["content"]["application/json"]["schema"] == {"$ref": "#/components/schemas/JobResult"}
    assert {"spec_hash", "windows", "revalving"} <= set(comps["JobResult"]["properties"])


def test_analyse_route_matches_the_cli(app_env, capsys):
    from damperopt.api.cli import main

    client, _, _ = app_env
    vehicle = yaml.safe_load((EXAMPLES / "ure05e_vehicle.yaml").read_text())
    r = client.post("/v1/analyse", json={"vehicle": vehicle, "model": "quarter", "corner": "rear"})
    assert r.status_code == 200, r.text
    assert main(["analyse", str(EXAMPLES / "ure05e_vehicle.yaml"), "--model", "quarter", "--corner", "rear",
                 "--json"]) == 0
    cli = json.loads(capsys.readouterr().out)
    got = r.json()
    assert [m["name"] for m in got["modes"]] == [m["name"] for m in cli["modes"]]
    for a, b in zip(got["modes"], cli["modes"]):
        assert math.isclose(a["natural_frequency_hz"], b["natural_frequency_hz"], rel_tol=1e-12)
    bad = client.post("/v1/analyse", json={"vehicle": vehicle, "model": "sixth"})
    assert bad.status_code == 422 and "model" in bad.json()["detail"]
    neg = client.post("/v1/analyse", json={"vehicle": vehicle, "set": ["front.spring_rate=-5"]})
    assert neg.status_code == 422 and "front.spring_rate" in neg.json()["detail"]
