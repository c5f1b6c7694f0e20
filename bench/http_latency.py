"""HTTP design latency and throughput against in-process solving, side by side.

Run: .venv/bin/python bench/http_latency.py [--requests N] [--concurrency C] [--workers W]

1. In-process: ``size_catapult`` called directly on the paper's design
   problem (the OpenAPI example: paper rail, sandow-18), warm, one call at a
   time in this process: latency p50/p99 and throughput of one core.
2. HTTP: the real server (``python -m app``, W solver workers, a temporary
   SQLite database, loopback only), warm; C concurrent clients POST the same
   request to /api/v1/designs (each answer is solved and stored).

It prints both and the ratios: HTTP latency over in-process latency (what
validation, the process hop, the database write and HTTP add to one
request), and HTTP throughput over W × the in-process throughput (how well
the pool uses its workers). Request counts are bounded (at most 2000).
"""

from __future__ import annotations

import argparse
import asyncio
import os
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from app.schemas.designs import DesignRequest  # noqa: E402
from app.schemas.examples import DESIGN_EXAMPLE  # noqa: E402
from app.services.designs import prepare  # noqa: E402
from catalog.loader import load_catalog  # noqa: E402
from solver.sizing import size_catapult  # noqa: E402

MAX_REQUESTS = 2000
WARM_REQUESTS = 5


def percentile(samples: list[float], q: float) -> float:
    ordered = sorted(samples)
    return ordered[min(len(ordered) - 1, round(q / 100 * (len(ordered) - 1)))]


def summary(label: str, latencies_s: list[float], wall_s: float) -> dict[str, float]:
    figures = {"p50_ms": 1e3 * statistics.median(latencies_s), "p99_ms": 1e3 * percentile(latencies_s, 99),
               "throughput_per_s": len(latencies_s) / wall_s}
    print(f"{label:<34} p50 {figures['p50_ms']:8.2f} ms   p99 {figures['p99_ms']:8.2f} ms   "
          f"{figures['throughput_per_s']:8.1f} designs/s   ({len(latencies_s)} requests)")
    return figures


def in_process(requests: int) -> dict[str, float]:
    problem = prepare(DesignRequest.model_validate(DESIGN_EXAMPLE), load_catalog(use_env=False), 30.0).problem
    for _ in range(WARM_REQUESTS):
        size_catapult(problem)
    latencies = []
    started = time.perf_counter()
    for _ in range(requests):
        t0 = time.perf_counter()
        outcome = size_catapult(problem)
        latencies.append(time.perf_counter() - t0)
        assert outcome.status == "optimal", outcome.message
    return summary("in-process size_catapult (1 core)", latencies, time.perf_counter() - started)


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def start_server(workers: int, database: Path, log) -> tuple[subprocess.Popen, str]:
    port = free_port()
    env = {**os.environ, "DATABASE_URL": f"sqlite:///{database}"}
    process = subprocess.Popen([sys.executable, "-m", "app", "--host", "127.0.0.1", "--port", str(port),
                                "--workers", str(workers), "--log-level", "warning"],
                               cwd=ROOT, env=env, stdout=log, stderr=subprocess.STDOUT)
    base_url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise SystemExit(f"the server exited with {process.returncode}; see {log.name}")
        try:
            if httpx.get(f"{base_url}/health", timeout=2).status_code == 200:
                return process, base_url
        except httpx.TransportError:
            pass
        time.sleep(0.2)
    process.kill()
    raise SystemExit("the server did not become healthy within 120 s")


async def http_clients(base_url: str, requests: int, concurrency: int) -> tuple[list[float], float]:
    latencies: list[float] = []
    remaining = iter(range(requests))

    async def client(http: httpx.AsyncClient) -> None:
        for _ in remaining:
            t0 = time.perf_counter()
            response = await http.post("/api/v1/designs", json=DESIGN_EXAMPLE)
            latencies.append(time.perf_counter() - t0)
            assert response.status_code == 201 and response.json()["status"] == "optimal", response.text

    limits = httpx.Limits(max_connections=concurrency)
    async with httpx.AsyncClient(base_url=base_url, timeout=120, limits=limits) as http:
        for _ in range(WARM_REQUESTS):
            (await http.post("/api/v1/designs", json=DESIGN_EXAMPLE)).raise_for_status()
        started = time.perf_counter()
        await asyncio.gather(*(client(http) for _ in range(concurrency)))
        return latencies, time.perf_counter() - started


def over_http(requests: int, concurrency: int, workers: int) -> dict[str, float]:
    with tempfile.TemporaryDirectory(prefix="catapult-bench-") as folder:
        log_path = Path(folder) / "server.log"
        with log_path.open("w") as log:
            process, base_url = start_server(workers, Path(folder) / "bench.sqlite3", log)
            try:
                latencies, wall = asyncio.run(http_clients(base_url, requests, concurrency))
            finally:
                process.send_signal(signal.SIGINT)
                try:
                    process.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    process.kill()
        return summary(f"HTTP, {workers} workers, {concurrency} clients", latencies, wall)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--requests", type=int, default=200, help=f"requests per side (at most {MAX_REQUESTS})")
    parser.add_argument("--concurrency", type=int, default=4, help="concurrent HTTP clients")
    parser.add_argument("--workers", type=int, default=2, help="solver processes of the server")
    args = parser.parse_args()
    requests = max(1, min(args.requests, MAX_REQUESTS))
    concurrency = max(1, min(args.concurrency, 64))

    print(f"design: the paper's rail with sandow-18 (OpenAPI example); {requests} requests each side; "
          f"{os.cpu_count()} CPUs (server, workers and clients share them)")
    local = in_process(requests)
    remote = over_http(requests, concurrency, args.workers)
    print(f"latency overhead   HTTP p50 / in-process p50 = {remote['p50_ms'] / local['p50_ms']:.2f}×  "
          f"(+{remote['p50_ms'] - local['p50_ms']:.1f} ms)")
    print(f"throughput         HTTP / ({args.workers} × in-process) = "
          f"{remote['throughput_per_s'] / (args.workers * local['throughput_per_s']):.2f}")


if __name__ == "__main__":
    main()
