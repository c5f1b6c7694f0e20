"""Bounded HTTP load on loopback: concurrent clients against the real server, then the database is counted.

    python bench/load.py                          # 8 clients × 250 requests, its own server (2 solver workers)
    python bench/load.py --clients 4 --requests 25 --json out.json

Without ``--url`` it starts ``python -m app`` on a free 127.0.0.1 port with
``--workers 2`` on a new SQLite file and stops it afterwards. Each client
sends its requests one after another, a fixed mix: design POSTs (the paper's
rail, stall speed varied), simulation POSTs (count and cord length varied),
reads of stored designs and simulations, and lists (designs, cords). The
run is bounded in count (clients × requests) and in time (``--deadline-s``:
requests not sent by then count as errors). Only loopback addresses are
accepted as targets.

It then checks, on the database itself, that the number of stored designs
and simulations equals the number of 201s, and prints p50/p99 latencies per
kind. Exit status 1 on any error or mismatch.
"""

from __future__ import annotations

import argparse
import copy
import ipaddress
import json
import os
import random
import signal
import socket
import sqlite3
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from collections import Counter, defaultdict
from contextlib import contextmanager
from pathlib import Path
from urllib.parse import urlsplit

import httpx

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from app.schemas.examples import DESIGN_EXAMPLE, SIMULATION_EXAMPLE  # noqa: E402

#: Share of each kind of request in a client's sequence.
MIX = (("design", 0.25), ("simulation", 0.30), ("read", 0.30), ("list", 0.15))


def loopback_only(url: str) -> str:
    host = urlsplit(url).hostname or ""
    try:
        ok = host == "localhost" or ipaddress.ip_address(host).is_loopback
    except ValueError:
        ok = False
    if not ok:
        raise SystemExit(f"refusing to load {url}: only loopback addresses (127.0.0.0/8, ::1, localhost)")
    return url.rstrip("/")


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@contextmanager
def own_server(workers: int, log_path: Path, database: Path):
    """``python -m app`` on a free loopback port with a new SQLite database; stopped with SIGINT afterwards."""
    port = free_port()
    env = {**os.environ, "DATABASE_URL": f"sqlite:///{database}", "CATAPULT_SOLVER_TIME_LIMIT_S": "30"}
    with log_path.open("a") as log:
        process = subprocess.Popen([sys.executable, "-m", "app", "--host", "127.0.0.1", "--port", str(port),
                                    "--workers", str(workers), "--log-level", "warning"],
                                   cwd=ROOT, env=env, stdout=log, stderr=subprocess.STDOUT)
        base = f"http://127.0.0.1:{port}"
        try:
            deadline = time.monotonic() + 120
            while True:
                if process.poll() is not None:
                    raise SystemExit(f"server exited with {process.returncode}; see {log_path}")
                try:
                    if httpx.get(f"{base}/health", timeout=2).status_code == 200:
                        break
                except httpx.TransportError:
                    pass
                if time.monotonic() > deadline:
                    raise SystemExit(f"server not healthy within 120 s; see {log_path}")
                time.sleep(0.2)
            yield base
        finally:
            if process.poll() is None:
                process.send_signal(signal.SIGINT)
                try:
                    process.wait(30)
                except subprocess.TimeoutExpired:
                    process.kill()
                    process.wait()


def plan(requests: int, rng: random.Random) -> list[str]:
    kinds = [kind for kind, share in MIX for _ in range(round(share * requests))]
    kinds = (kinds + ["read"] * requests)[:requests]
    rng.shuffle(kinds)
    return kinds


class Client(threading.Thread):
    def __init__(self, index: int, base: str, requests: int, deadline: float, seed: int):
        super().__init__(name=f"load-client-{index}", daemon=True)
        self.base, self.deadline = base, deadline
        self.rng = random.Random(seed * 1000 + index)
        self.kinds = plan(requests, self.rng)
        self.samples: list[tuple[str, int, float]] = []      # (kind, status or 0, seconds)
        self.errors: list[str] = []
        self.created: dict[str, list[str]] = {"design": [], "simulation": []}

    def body(self, kind: str) -> dict:
        if kind == "design":
            body = copy.deepcopy(DESIGN_EXAMPLE)
            body["name"] = f"{self.name} design"
            body["uav"]["stall_speed_m_s"] = round(self.rng.uniform(15.0, 21.0), 3)
            body["search"]["alternatives"] = 1
            return body
        body = copy.deepcopy(SIMULATION_EXAMPLE)
        body["configuration"]["count"] = self.rng.choice([4, 5, 6])
        body["configuration"]["cord_length_m"] = round(self.rng.uniform(7.5, 8.5), 3)
        return body

    def request(self, http: httpx.Client, kind: str) -> tuple[httpx.Response, int]:
        if kind in ("design", "simulation"):
            return http.post(f"/api/v1/{kind}s", json=self.body(kind)), 201
        if kind == "read":
            stored = [(k, i) for k, ids in self.created.items() for i in ids]
            if not stored:
                return http.get("/api/v1/cords/sandow-18"), 200
            what, identifier = self.rng.choice(stored)
            return http.get(f"/api/v1/{what}s/{identifier}"), 200
        if self.rng.random() < 0.7:
            return http.get("/api/v1/designs", params={"limit": 20, "offset": self.rng.randint(0, 40)}), 200
        return http.get("/api/v1/cords"), 200

    def run(self) -> None:
        with httpx.Client(base_url=self.base, timeout=120) as http:
            for n, kind in enumerate(self.kinds):
                if time.monotonic() > self.deadline:
                    self.errors.append(f"deadline reached with {len(self.kinds) - n} requests unsent")
                    return
                started = time.perf_counter()
                try:
                    response, expected = self.request(http, kind)
                except httpx.HTTPError as exc:
                    self.samples.append((kind, 0, time.perf_counter() - started))
                    self.errors.append(f"{kind}: {type(exc).__name__}: {exc}")
                    continue
                self.samples.append((kind, response.status_code, time.perf_counter() - started))
                if response.status_code != expected:
                    self.errors.append(f"{kind}: {response.status_code} {response.text[:300]}")
                elif kind in self.created:
                    self.created[kind].append(response.json()["id"])


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    if not ordered:
        return float("nan")
    rank = max(0, min(len(ordered) - 1, int(round(q / 100 * len(ordered) + 0.5)) - 1))
    return ordered[rank]


def count_rows(database: Path) -> dict[str, int]:
    with sqlite3.connect(database) as connection:
        return {table: connection.execute(f"SELECT count(*) FROM {table}").fetchone()[0]
                for table in ("designs", "simulations")}


def run(base: str, clients: int, requests: int, deadline_s: float, seed: int) -> dict:
    deadline = time.monotonic() + deadline_s
    threads = [Client(i, base, requests, deadline, seed) for i in range(clients)]
    started = time.perf_counter()
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(max(deadline - time.monotonic(), 0) + 130)
    elapsed = time.perf_counter() - started
    samples = [s for t in threads for s in t.samples]
    errors = [e for t in threads for e in t.errors] + [f"{t.name} still running" for t in threads if t.is_alive()]
    by_kind: dict[str, list[float]] = defaultdict(list)
    for kind, _, seconds in samples:
        by_kind[kind].append(seconds)
    statuses = Counter(f"{kind} {status}" for kind, status, _ in samples)
    latencies = [s for _, _, s in samples]
    return {
        "clients": clients, "requests_per_client": requests, "requests": len(samples),
        "seconds": round(elapsed, 2), "throughput_per_s": round(len(samples) / elapsed, 1) if elapsed else None,
        "errors": errors, "statuses": dict(statuses),
        "created_201": {kind: statuses[f"{kind} 201"] for kind in ("design", "simulation")},
        "p50_ms": round(1e3 * percentile(latencies, 50), 1), "p99_ms": round(1e3 * percentile(latencies, 99), 1),
        "by_kind": {kind: {"n": len(v), "p50_ms": round(1e3 * percentile(v, 50), 1),
                           "p99_ms": round(1e3 * percentile(v, 99), 1), "max_ms": round(1e3 * max(v), 1)}
                    for kind, v in sorted(by_kind.items())},
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clients", type=int, default=8)
    parser.add_argument("--requests", type=int, default=250, help="requests per client")
    parser.add_argument("--workers", type=int, default=2, help="solver processes of the server it starts")
    parser.add_argument("--deadline-s", type=float, default=600.0, help="the whole run stops after this")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--url", help="an already running server (loopback only; rows are then not counted)")
    parser.add_argument("--json", type=Path, help="also write the summary here")
    args = parser.parse_args(argv)
    if not (1 <= args.clients <= 64 and 1 <= args.requests <= 10_000):
        parser.error("at most 64 clients and 10000 requests per client")

    with tempfile.TemporaryDirectory(prefix="catapult-load-") as scratch:
        database = Path(scratch) / "load.sqlite3"
        if args.url:
            summary = run(loopback_only(args.url), args.clients, args.requests, args.deadline_s, args.seed)
        else:
            with own_server(args.workers, Path(scratch) / "server.log", database) as base:
                summary = run(base, args.clients, args.requests, args.deadline_s, args.seed)
            summary["rows"] = count_rows(database)
            summary["integrity_check"] = sqlite3.connect(database).execute("PRAGMA integrity_check").fetchone()[0]
            for kind, table in (("design", "designs"), ("simulation", "simulations")):
                if summary["rows"][table] != summary["created_201"][kind]:
                    summary["errors"].append(f"{table}: {summary['rows'][table]} rows, "
                                             f"{summary['created_201'][kind]} answered 201")
            if summary["integrity_check"] != "ok":
                summary["errors"].append(f"integrity_check: {summary['integrity_check']}")

    print(f"load: {summary['clients']} clients × {summary['requests_per_client']} requests = "
          f"{summary['requests']} in {summary['seconds']} s ({summary['throughput_per_s']}/s); "
          f"errors {len(summary['errors'])}")
    print(f"latency: p50 {summary['p50_ms']} ms, p99 {summary['p99_ms']} ms")
    for kind, figures in summary["by_kind"].items():
        print(f"  {kind:<10} n={figures['n']:<5} p50 {figures['p50_ms']:>8} ms  p99 {figures['p99_ms']:>8} ms  "
              f"max {figures['max_ms']:>8} ms")
    if "rows" in summary:
        print(f"rows: {summary['rows']} (201s: {summary['created_201']}); integrity_check {summary['integrity_check']}")
    for error in summary["errors"][:20]:
        print(f"error: {error}")
    if args.json:
        args.json.write_text(json.dumps(summary, indent=2))
    return 1 if summary["errors"] else 0


if __name__ == "__main__":
    sys.exit(main())
