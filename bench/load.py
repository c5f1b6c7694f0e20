"""Bounded HTTP load on loopback: concurrent clients against the real server, then the database is counted.

    python bench/load.py                          # 8 clients × 250 requests, its own server (2 solver workers)
    python bench/load.py --clients 4 --requests 25 --json out.json

    python bench/load.py --starvation             # four attackers and one small design: p99 idle vs attacked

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

``--starvation`` measures fair use instead: a fifth client sends small
designs (the paper's rail with one cord) one after another, first on an idle
server, then while four attackers send the worst requests they can craft
(two send slow infeasible whole-catalogue designs, 64 cords, 20
alternatives, least energy, several at once; two post the largest batches of
such cases), from a process of their own, as other machines would. Each
client connects from its own loopback address (127.0.0.2 …), so an open
server tells them apart as it would tell apart API keys. It prints the small design's p50/p99 idle and attacked, and the
p99 ratio beside the target (≤ 3). With ``--rounds N`` (default 3) it
alternates N idle and N attacked phases on one server (after each attack
the attackers' batches are cancelled and the server drains before the next
idle phase), so that a change in the host's load from other work falls on
both sides; it prints each round and the pooled figures, whose ratio is the
one compared with the target.
"""

from __future__ import annotations

import argparse
import copy
import ipaddress
import json
import multiprocessing
import os
import random
import signal
import socket
import sqlite3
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


#: The starvation target: the small design's p99 under attack over its idle p99.
STARVATION_TARGET_RATIO = 3.0
#: Requests each design attacker keeps in flight at once.
ATTACKER_CONCURRENCY = 4


def small_design() -> dict:
    body = copy.deepcopy(DESIGN_EXAMPLE)
    body["name"] = "small design"
    body["search"]["alternatives"] = 0
    return body


def worst_design(rng: random.Random) -> dict:
    """Slow and infeasible: the whole catalogue, 64 cords, 20 alternatives, least energy, a stall speed no
    catapult of the paper's rail reaches, a heavy vehicle and a tiny cradle."""
    body = copy.deepcopy(DESIGN_EXAMPLE)
    body["name"] = "worst design"
    body["uav"]["mass_kg"] = round(rng.uniform(140.0, 160.0), 2)
    body["uav"]["stall_speed_m_s"] = round(rng.uniform(30.0, 34.0), 3)
    body["cradle"]["mass_kg"] = 0.5
    body["search"] = {"max_cords": 64, "objective": "min_stored_energy", "alternatives": 20}
    return body


def attacker_client(address: str, base: str) -> httpx.Client:
    return httpx.Client(base_url=base, timeout=300, transport=httpx.HTTPTransport(local_address=address))


class Attacker(threading.Thread):
    """Sends its worst requests until stopped: ``design`` (several in flight) or ``batch`` attackers."""

    def __init__(self, index: int, kind: str, base: str, stop: threading.Event, max_cases: int, seed: int = 0):
        super().__init__(name=f"attacker-{index}-{kind}", daemon=True)
        self.address, self.kind, self.base, self.stop, self.max_cases = f"127.0.0.{2 + index}", kind, base, stop, \
            max_cases
        self.statuses: Counter = Counter()
        self.rng = random.Random(seed * 100 + index)
        self.batch_ids: list[str] = []

    def run(self) -> None:
        if self.kind == "design":
            helpers = [threading.Thread(target=self.designs, daemon=True) for _ in range(ATTACKER_CONCURRENCY)]
            for helper in helpers:
                helper.start()
            for helper in helpers:
                helper.join()
        else:
            self.batches()

    def designs(self) -> None:
        with attacker_client(self.address, self.base) as http:
            while not self.stop.is_set():
                try:
                    response = http.post("/api/v1/designs", json=worst_design(self.rng))
                    self.statuses[f"design {response.status_code}"] += 1
                    if response.status_code in (429, 503):
                        self.stop.wait(float(response.headers.get("retry-after", 1)))
                except httpx.HTTPError as exc:
                    self.statuses[type(exc).__name__] += 1

    def batches(self) -> None:
        with attacker_client(self.address, self.base) as http:
            while not self.stop.is_set():
                cases = [worst_design(self.rng) for _ in range(self.max_cases)]
                try:
                    response = http.post("/api/v1/batches", json={"name": "worst batch", "cases": cases})
                    self.statuses[f"batch {response.status_code}"] += 1
                    if response.status_code == 202:
                        self.batch_ids.append(response.json()["id"])
                except httpx.HTTPError as exc:
                    self.statuses[type(exc).__name__] += 1
                self.stop.wait(5.0)                # a new big batch every few seconds keeps the queue deep


def server_timing(header: str) -> dict[str, float]:
    """``Server-Timing: queue;dur=1.2, solve;dur=30.0, …`` as {phase: milliseconds}."""
    phases = {}
    for part in header.split(","):
        name, _, duration = part.strip().partition(";dur=")
        if name:
            phases[name] = float(duration or 0.0)
    return phases


def small_designs(base: str, count: int, address: str) -> tuple[list[float], Counter, list[dict[str, float]]]:
    latencies, statuses, timings = [], Counter(), []
    with attacker_client(address, base) as http:
        for _ in range(count):
            started = time.perf_counter()
            response = http.post("/api/v1/designs", json=small_design())
            latencies.append(time.perf_counter() - started)
            statuses[response.status_code] += 1
            timings.append({**server_timing(response.headers.get("server-timing", "")),
                            "client": 1e3 * latencies[-1]})
    return latencies, statuses, timings


def breakdown(timings: list[dict[str, float]]) -> dict[str, dict[str, float]]:
    """p50 and p99 of each Server-Timing phase over the samples [ms]; ``reserve``: how many ran on the reserve."""
    phases = sorted({name for t in timings for name in t if name not in ("reserve", "general")})
    out = {name: {"p50_ms": round(percentile([t.get(name, 0.0) for t in timings], 50), 1),
                  "p99_ms": round(percentile([t.get(name, 0.0) for t in timings], 99), 1)} for name in phases}
    out["on_reserve"] = {"count": sum("reserve" in t for t in timings), "of": len(timings)}
    return out


def wait_until_warm(base: str) -> None:
    deadline = time.monotonic() + 600
    with httpx.Client(base_url=base, timeout=10) as http:          # every worker warm, the reserve too
        while any(w.get("state") == "starting" for w in http.get("/health").json()["solver"].get("worker_memory", [])):
            if time.monotonic() > deadline:
                raise SystemExit("the solver workers did not warm up within 600 s")
            time.sleep(1.0)


def attack(base: str, stop, max_cases: int, seed: int, results) -> None:
    """The four attackers until ``stop`` is set; then ``{attacker: (statuses, batch ids)}`` on ``results``.

    Run in a process of its own: in the victim's process the attackers' threads (encoding 100 KB bodies,
    reading answers) held its interpreter lock, and its measured latency grew by up to 90 ms that no server
    spent (the gap between its own time and the server's ``total``).
    """
    halt = threading.Event()
    attackers = [Attacker(i, kind, base, halt, max_cases, seed)
                 for i, kind in enumerate(("design", "design", "batch", "batch"))]
    for attacker in attackers:
        attacker.start()
    stop.wait()
    halt.set()
    for attacker in attackers:
        attacker.join(600)
    results.put({attacker.name: (dict(attacker.statuses), attacker.batch_ids) for attacker in attackers})


def drain(base: str, batch_ids: list[str], timeout_s: float = 600.0) -> float:
    """Cancel the attackers' batches and wait until the server has nothing queued or running [s waited]."""
    started = time.monotonic()
    with httpx.Client(base_url=base, timeout=30) as http:
        for batch_id in batch_ids:
            http.post(f"/api/v1/batches/{batch_id}/cancel")
        quiet = 0
        while quiet < 2:                                            # twice in a row: nothing left to come back
            solver = http.get("/health").json()["solver"]
            idle = sum(solver.get("queued", {}).values()) == 0 and all(
                w.get("state") != "busy" for w in solver.get("worker_memory", []))
            quiet = quiet + 1 if idle else 0
            if time.monotonic() - started > timeout_s:
                raise SystemExit(f"the server did not drain within {timeout_s:.0f} s of the attack's end")
            time.sleep(0.5)
    return time.monotonic() - started


def load_average() -> float:
    return round(os.getloadavg()[0], 2)


def phase_figures(latencies: list[float]) -> dict[str, float]:
    return {"p50_ms": round(1e3 * percentile(latencies, 50), 1), "p99_ms": round(1e3 * percentile(latencies, 99), 1),
            "max_ms": round(1e3 * max(latencies), 1)}


def starvation(base: str, samples: int, warm_up_s: float, max_cases: int = 200, rounds: int = 1) -> dict:
    """The fifth client's small design, idle and under attack, ``rounds`` times (see the module docstring)."""
    victim = "127.0.0.9"
    wait_until_warm(base)
    small_designs(base, 3, victim)                                  # warm: the first designs build functions
    idle, loaded, idle_timings, loaded_timings = [], [], [], []
    idle_statuses, loaded_statuses, per_round, attackers_seen = Counter(), Counter(), [], {}
    health: dict = {}
    for round_number in range(rounds):
        load_idle = load_average()
        round_idle, statuses, timings = small_designs(base, samples, victim)
        idle += round_idle
        idle_statuses.update(statuses)
        idle_timings += timings
        processes = multiprocessing.get_context("fork")          # nothing but this thread runs here yet
        stop, results = processes.Event(), processes.Queue()
        attackers = processes.Process(target=attack, args=(base, stop, max_cases, round_number, results),
                                      name="attackers", daemon=True)
        attackers.start()
        time.sleep(warm_up_s)                                       # let the attack fill the workers and queues
        load_attacked = load_average()
        round_loaded, statuses, timings = small_designs(base, samples, victim)
        loaded += round_loaded
        loaded_statuses.update(statuses)
        loaded_timings += timings
        with httpx.Client(base_url=base, timeout=10) as http:
            health = http.get("/health").json()
        stop.set()
        outcome = results.get(timeout=660)
        attackers.join(60)
        batch_ids = []
        for name, (statuses, ids) in outcome.items():
            attackers_seen.setdefault(name, Counter()).update(statuses)
            batch_ids += ids
        drained_s = drain(base, batch_ids) if round_number < rounds - 1 else 0.0
        idle_round, loaded_round = phase_figures(round_idle), phase_figures(round_loaded)
        per_round.append({"load_average_idle": load_idle, "load_average_attacked": load_attacked,
                          "idle": idle_round, "attacked": loaded_round,
                          "p99_ratio": round(loaded_round["p99_ms"] / idle_round["p99_ms"], 2),
                          "loaded_breakdown": breakdown(timings), "drained_s": round(drained_s, 1),
                          "attacked_samples": timings})             # each request's phases, in order [ms]
    idle_p99, loaded_p99 = percentile(idle, 99), percentile(loaded, 99)
    return {"samples": samples, "rounds": rounds, "idle_p50_ms": round(1e3 * percentile(idle, 50), 1),
            "idle_p99_ms": round(1e3 * idle_p99, 1), "loaded_p50_ms": round(1e3 * percentile(loaded, 50), 1),
            "loaded_p99_ms": round(1e3 * loaded_p99, 1), "p99_ratio": round(loaded_p99 / idle_p99, 2),
            "target_ratio": STARVATION_TARGET_RATIO, "idle_statuses": dict(idle_statuses),
            "loaded_statuses": dict(loaded_statuses), "solver": health.get("solver"),
            "idle_breakdown": breakdown(idle_timings), "loaded_breakdown": breakdown(loaded_timings),
            "per_round": per_round, "attackers": {name: dict(c) for name, c in attackers_seen.items()}}


def main_starvation(args) -> int:
    with tempfile.TemporaryDirectory(prefix="catapult-starve-") as scratch:
        if args.url:
            summary = starvation(loopback_only(args.url), args.samples, args.attack_warm_up_s, rounds=args.rounds)
        else:
            with own_server(args.workers, Path(scratch) / "server.log", Path(scratch) / "load.sqlite3") as base:
                summary = starvation(base, args.samples, args.attack_warm_up_s, rounds=args.rounds)
    ok = summary["p99_ratio"] <= STARVATION_TARGET_RATIO
    print(f"starvation: small design, {summary['rounds']} rounds × {summary['samples']} samples each, 4 attackers "
          f"(2 × worst designs × {ATTACKER_CONCURRENCY} in flight, 2 × worst batches)")
    for number, figures in enumerate(summary["per_round"], 1):
        phases = figures["loaded_breakdown"]
        print(f"  round {number}: idle p50/p99 {figures['idle']['p50_ms']}/{figures['idle']['p99_ms']} ms (load "
              f"{figures['load_average_idle']}), attacked {figures['attacked']['p50_ms']}/"
              f"{figures['attacked']['p99_ms']} ms (load {figures['load_average_attacked']}), p99 ratio "
              f"{figures['p99_ratio']}; attacked before-queue p99 {phases.get('before-queue', {}).get('p99_ms')} ms, "
              f"queue p99 {phases.get('queue', {}).get('p99_ms')} ms, worker p99 "
              f"{phases.get('worker', {}).get('p99_ms')} ms")
    print("  pooled over the rounds:")
    print(f"  idle     p50 {summary['idle_p50_ms']:>8} ms  p99 {summary['idle_p99_ms']:>8} ms  {summary['idle_statuses']}")
    print(f"  attacked p50 {summary['loaded_p50_ms']:>8} ms  p99 {summary['loaded_p99_ms']:>8} ms  "
          f"{summary['loaded_statuses']}")
    print(f"  p99 attacked / idle = {summary['p99_ratio']}  (target <= {STARVATION_TARGET_RATIO:g}: "
          f"{'met' if ok else 'NOT met'})")
    for phase in ("idle", "loaded"):
        parts = summary[f"{phase}_breakdown"]
        print(f"  {phase:<8} Server-Timing p50/p99 ms: " + ", ".join(
            f"{name} {v['p50_ms']}/{v['p99_ms']}" for name, v in parts.items() if name != "on_reserve")
            + f"; on the reserve {parts['on_reserve']['count']}/{parts['on_reserve']['of']}")
    for name, statuses in summary["attackers"].items():
        print(f"  {name}: {statuses}")
    solver = summary["solver"] or {}
    print(f"  solver: queued {solver.get('queued')}, refused {solver.get('refused')}, timed out "
          f"{solver.get('timed_out')}, killed {solver.get('killed')}, worker memory "
          f"{[w.get('rss_mb') for w in solver.get('worker_memory', [])]} MB")
    if args.json:
        args.json.write_text(json.dumps(summary, indent=2))
    return 0 if ok else 1


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clients", type=int, default=8)
    parser.add_argument("--requests", type=int, default=250, help="requests per client")
    parser.add_argument("--workers", type=int, default=2, help="solver processes of the server it starts")
    parser.add_argument("--deadline-s", type=float, default=600.0, help="the whole run stops after this")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--url", help="an already running server (loopback only; rows are then not counted)")
    parser.add_argument("--json", type=Path, help="also write the summary here")
    parser.add_argument("--starvation", action="store_true",
                        help="measure the fifth client's small design idle and under four attackers")
    parser.add_argument("--samples", type=int, default=60, help="small designs per phase (--starvation)")
    parser.add_argument("--rounds", type=int, default=3,
                        help="idle and attacked phases, alternated on one server (--starvation)")
    parser.add_argument("--attack-warm-up-s", type=float, default=5.0,
                        help="how long the attack runs before the small designs are timed (--starvation)")
    args = parser.parse_args(argv)
    if args.starvation:
        return main_starvation(args)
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
