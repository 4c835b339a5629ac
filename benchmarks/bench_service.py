"""Service load benchmark: poll latency while a CPU-heavy job runs, and submissions per second.

Starts ``damperopt serve`` on 127.0.0.1 (a free port, a SQLite store in a temporary
folder, one job slot), then:

1. baseline: 50 concurrent pollers on ``GET /v1/jobs/{id}`` of a queued job with no job
   running, for a fixed number of requests each;
2. the same 50 pollers while a CPU-heavy quarter-car job (the example job) runs in the
   worker's child process;
3. ``POST /v1/jobs`` from 8 concurrent clients, 200 submissions (a server with no job
   slots, so they stay queued).

Prints p50/p99 latency of both polling runs, their ratio, and submissions/s. Every
request goes to 127.0.0.1; every loop is bounded in count and time.

    python benchmarks/bench_service.py [--pollers 50] [--requests 40]
"""

from __future__ import annotations

import argparse
import os
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import httpx
import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]


def job_doc(name: str, heavy: bool) -> dict:
    doc = yaml.safe_load((ROOT / "examples" / "quarter_car_job.yaml").read_text())
    doc["vehicle"] = yaml.safe_load((ROOT / "examples" / doc.pop("vehicle_file")).read_text())
    doc["name"] = name
    if not heavy:
        doc["search"]["grid"] = {"c": 3}
    return doc


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_server(tmp: Path, workers: int) -> tuple[subprocess.Popen, str]:
    port = free_port()
    env = {k: v for k, v in os.environ.items() if not k.startswith("DAMPEROPT_")}
    env.update(DAMPEROPT_RESULTS_DIR=str(tmp / f"results-{workers}"), DAMPEROPT_POLL_S="0.1",
               DAMPEROPT_MAX_QUEUED_PER_CLIENT="100000", DAMPEROPT_MAX_QUEUED="100000")  # one client submits them all
    p = subprocess.Popen([sys.executable, "-m", "damperopt.api.cli", "serve", "--port", str(port), "--workers", str(workers),
                          "--log-level", "warning"], env=env, cwd=ROOT, stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL)
    url = f"http://127.0.0.1:{port}"
    end = time.monotonic() + 60
    while time.monotonic() < end:
        try:
            if httpx.get(url + "/v1/health", timeout=1).status_code == 200:
                return p, url
        except httpx.HTTPError:
            time.sleep(0.1)
    p.kill()
    raise SystemExit("server did not start")


def poll(url: str, job_id: str, pollers: int, requests: int, deadline_s: float = 120,
         interval: float = 0.0) -> np.ndarray:
    """Latencies [ms] of ``pollers`` concurrent clients each sending ``requests`` GETs, one
    every ``interval`` seconds (a team tool's polling; start times staggered), or back to
    back when ``interval`` is 0 (the server's capacity: the latency is then mostly
    queueing). The clients are coroutines on one event loop (httpx.AsyncClient), so the
    load generator itself costs little CPU on this 2-core machine."""
    import asyncio

    async def one(client, offset, out):
        loop = asyncio.get_running_loop()
        end = loop.time() + deadline_s
        tick = loop.time() + offset
        for _ in range(requests):
            if loop.time() > end:
                break
            if interval:
                await asyncio.sleep(max(0.0, tick - loop.time()))
                tick += interval
            t0 = time.perf_counter()
            r = await client.get(f"/v1/jobs/{job_id}")
            out.append(time.perf_counter() - t0)
            assert r.status_code == 200

    async def run():
        out: list[float] = []
        limits = httpx.Limits(max_connections=pollers, max_keepalive_connections=pollers)
        async with httpx.AsyncClient(base_url=url, timeout=30, limits=limits) as client:
            await asyncio.gather(*(one(client, interval * i / pollers, out) for i in range(pollers)))
        return out

    return np.array(asyncio.run(run())) * 1e3


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--pollers", type=int, default=50)
    ap.add_argument("--requests", type=int, default=40, help="requests per poller")
    ap.add_argument("--submissions", type=int, default=200)
    ap.add_argument("--interval", type=float, default=0.5, help="polling period of each poller [s]")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="damperopt-bench-") as d:
        tmp = Path(d)
        srv, url = start_server(tmp, workers=1)
        try:
            with httpx.Client(base_url=url, timeout=30) as c:
                # warm-up (first request imports the optimiser)
                c.post("/v1/jobs", json=job_doc("warm", heavy=False))
                while c.get("/v1/jobs?status=queued").json()["jobs"] or c.get("/v1/jobs?status=running").json()["jobs"]:
                    time.sleep(0.2)
                idle_job = c.post("/v1/jobs", json=job_doc("idle", heavy=False)).json()["id"]
                c.post(f"/v1/jobs/{idle_job}/cancel")  # a finished record, no job running
            base = poll(url, idle_job, args.pollers, args.requests, interval=args.interval)
            with httpx.Client(base_url=url, timeout=30) as c:
                heavy = c.post("/v1/jobs", json=job_doc("heavy", heavy=True)).json()["id"]
                end = time.monotonic() + 60
                while c.get(f"/v1/jobs/{heavy}").json()["progress"]["done"] == 0 and time.monotonic() < end:
                    time.sleep(0.1)
            single = poll(url, heavy, 1, 300, interval=0.01)  # one client, no client-side contention
            busy = poll(url, heavy, args.pollers, args.requests, interval=args.interval)
            busy_max = poll(url, heavy, args.pollers, args.requests)
            with httpx.Client(base_url=url, timeout=30) as c:
                status = c.get(f"/v1/jobs/{heavy}").json()["status"]
                c.post(f"/v1/jobs/{heavy}/cancel")
        finally:
            srv.send_signal(signal.SIGTERM)
            srv.wait(30)
        srv, url = start_server(tmp, workers=0)
        try:
            doc = job_doc("sub", heavy=False)
            n_clients = 8
            per = args.submissions // n_clients
            t0 = time.perf_counter()

            def submit():
                with httpx.Client(base_url=url, timeout=30) as c:
                    for _ in range(per):
                        assert c.post("/v1/jobs", json=doc).status_code == 202

            ts = [threading.Thread(target=submit) for _ in range(n_clients)]
            for t in ts:
                t.start()
            for t in ts:
                t.join()
            rate = per * n_clients / (time.perf_counter() - t0)
        finally:
            srv.send_signal(signal.SIGTERM)
            srv.wait(30)

    def pct(a, q):
        return float(np.percentile(a, q))

    print(f"GET /v1/jobs/{{id}}, {args.pollers} concurrent pollers x {args.requests} requests, "
          f"each poller every {args.interval:g} s")
    print(f"  idle server      : p50 {pct(base, 50):7.1f} ms   p99 {pct(base, 99):7.1f} ms   ({base.size} requests)")
    print(f"  CPU-heavy job on : p50 {pct(busy, 50):7.1f} ms   p99 {pct(busy, 99):7.1f} ms   ({busy.size} requests; "
          f"job {status} while polling)")
    print(f"  one poller, 100 requests/s, job on: p50 {pct(single, 50):7.1f} ms   p99 {pct(single, 99):7.1f} ms "
          "(the server's own latency)")
    print(f"  ratio busy/idle  : p50 {pct(busy, 50) / pct(base, 50):.2f}x   p99 {pct(busy, 99) / pct(base, 99):.2f}x")
    print(f"  back to back (capacity, job running): p50 {pct(busy_max, 50):7.1f} ms   p99 {pct(busy_max, 99):7.1f} ms, "
          f"{busy_max.size / (busy_max.sum() / 1e3 / args.pollers):.0f} requests/s")
    print(f"POST /v1/jobs: {rate:.0f} submissions/s ({n_clients} clients, {per * n_clients} jobs, SQLite, "
          "synchronous=FULL)")


if __name__ == "__main__":
    main()
