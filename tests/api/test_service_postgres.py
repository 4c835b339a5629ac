"""The whole service on PostgreSQL: an API server and two worker processes on one job store."""

from __future__ import annotations

import pytest

pytestmark = pytest.mark.slow


def test_server_and_workers_share_a_postgres_store(service, helpers, job_doc, postgres_url):
    helpers.reset_postgres(postgres_url)
    api = service(workers=0, database=postgres_url)
    service(kind="worker", workers=1, database=postgres_url)
    service(kind="worker", workers=1, database=postgres_url)
    with api.client() as c:
        ids = [c.post("/v1/jobs", json=job_doc(name=f"pg-{i}", seed=i, grid=4, duration=5.0, length=150.0))
               .json()["id"] for i in range(2)]
        for jid in ids:
            done = helpers.wait_status(c, jid, "succeeded", 120)
            assert done["attempt"] == 1  # each job claimed exactly once
            assert c.get(f"/v1/jobs/{jid}/result").json()["name"].startswith("pg-")
        h = c.get("/v1/health").json()
        assert h["database"] == "postgresql" and h["workers"] == 2
