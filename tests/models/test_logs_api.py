"""``POST /v1/logs/{show,compare,road}``: the log uploaded as content, same results as the CLI."""

from pathlib import Path

import pytest
import yaml
from fastapi.testclient import TestClient

from damperopt.api.service.settings import Settings
from damperopt.api.web.app import create_app
from damperopt.models.logs.synthetic import synthesise_log, write_motec_csv
from damperopt.models.vehicle import load_vehicle

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
DATA = Path(__file__).resolve().parents[1] / "data" / "logs"
VEHICLE = yaml.safe_load((EXAMPLES / "ure05e_vehicle.yaml").read_text())


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("api")
    with TestClient(create_app(Settings(results_dir=tmp / "results", database=f"sqlite:///{tmp / 'jobs.db'}"))) as c:
        yield c


@pytest.fixture(scope="module")
def log_text(tmp_path_factory):
    road = {"kind": "iso8608", "gd_n0": 256e-6, "waviness": 2.0, "length": 800.0, "seed": 3}
    t, ch = synthesise_log(load_vehicle(VEHICLE), road, 15.0, 20.0, rate=200.0, noise=5e-5, quantum=2e-5)
    p = tmp_path_factory.mktemp("logs") / "run.csv"
    write_motec_csv(p, t, ch)
    return p.read_text()


def test_show_upload(client):
    r = client.post("/v1/logs/show", json={"log": (DATA / "aim_racestudio_export.csv").read_text(),
                                           "window_ms": 50.0, "knee": 0.02})
    assert r.status_code == 200, r.text
    d = r.json()["dampers"]["FL"]
    assert d["knee_m_s"] == [0.02, 0.02] and sum(d["shares"].values()) == pytest.approx(1.0)
    assert r.json()["log"]["format"] == "aim" and r.json()["log"]["source"] == "<upload>"


def test_road_and_compare_upload(client, log_text):
    r = client.post("/v1/logs/road", json={"log": log_text, "vehicle": VEHICLE})
    assert r.status_code == 200, r.text
    out = r.json()
    assert out["road"]["kind"] == "iso8608" and out["road"]["gd_n0"] == pytest.approx(256e-6, rel=0.3)
    assert "interval" in out["road_yaml"]
    r = client.post("/v1/logs/compare", json={"log": log_text, "vehicle": VEHICLE, "road": out["road"]})
    assert r.status_code == 200, r.text
    assert r.json()["corners"]["FL"]["ks_statistic"] < 0.1


@pytest.mark.parametrize("body,message", [
    ({"log": "Damper FL [mm]\n1\n2\n"}, "time: the log <upload> has no time channel"),
    ({"log": "x", "bogus": 1}, "bogus: unknown key"),
    ({"log": "Time [s],Damper FL [mm]\n0,1\n0.01,2\n", "vehicle": VEHICLE,
      "road": {"kind": "csv", "path": "/etc/passwd"}}, "road.path: a request cannot name a file on the server"),
])
def test_bad_upload_is_422(client, body, message):
    route = "/v1/logs/compare" if "road" in body else "/v1/logs/show"
    r = client.post(route, json=body)
    assert r.status_code == 422 and message in r.json()["detail"], r.text


def test_compare_with_a_csv_road_sent_as_content(client, log_text):
    rows = "\n".join(f"{0.2 * k:.1f},0,0" for k in range(3501))  # 700 m of flat road at dx = 0.2 m
    road = {"kind": "csv", "content": "x_m,z_left_m,z_right_m\n" + rows + "\n"}
    r = client.post("/v1/logs/compare", json={"log": log_text, "vehicle": VEHICLE, "road": road})
    assert r.status_code == 200, r.text
    fl = r.json()["corners"]["FL"]
    assert fl["model"]["velocity_rms_m_s"] < 1e-6 and fl["ks_statistic"] > 0.4  # a flat road: the model rests
