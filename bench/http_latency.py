"""Design latency of the shared request family: in process, the checks' share, and over HTTP, side by side.

Run: .venv/bin/python bench/http_latency.py [--rounds 3] [--requests 60] [--no-http] [--with-key]

The family is ``bench/request_family.py`` (60 seeded requests over six
synthetic user cords, a third infeasible). Every figure below is measured in
this one run, so the ratios compare like with like on the same load.

1. In process, one call at a time in this process (one BLAS/OpenMP thread):
   the very job the designs route runs in its worker (``designs.job_for`` of
   the prepared request, so the design checks are included), p50/p99 over
   all requests and for the feasible and infeasible ones apart.
2. The design checks alone (``jobs.design_checks``: what every answer gets,
   given the sizing's verification launch as the route's job gives it, the
   engine-out verdict without its setting search) against the sizing alone
   (``size_catapult``), per feasible request: the median share and the share
   of the totals. Target: checks ≤ 20 % of the sizing. Then the two tools as
   their endpoints answer on first read, each from nothing: the engine-out
   check with its setting search, and the sensitivities.
3. Over HTTP: the real server (``python -m app``, one solver worker, a
   temporary SQLite database, loopback), the six cords POSTed first, one
   client posting the family. Each request is timed in process and over HTTP
   in turn, ``--rounds`` times (the median kept), so that both sides meet the
   same load: p50/p99 and the ratio to in-process p50 (and the median of the
   per-request ratios). Target: HTTP p50 ≤ 1.3 × in-process p50. Two
   clients, each in a pass of its own: httpx, and the standard library's
   http.client, which adds about a millisecond less of its own: the service's
   share is the same in both, the rest is the client's. The
   server's own share is its ``Server-Timing`` total. The server runs
   open (no key exists), or with ``--with-key`` it has an engineer key, which
   every request sends and the server checks.
4. Where the HTTP extra goes: each step the route takes around the job, timed
   here with the service's own functions on a database like the server's —
   JSON parse + request validation, the catalogue as the caller sees it
   (``cords.catalog_now``, read on the event loop as the routes read it),
   ``designs.prepare``, pickling the job's arguments and its answer (bytes
   and time, and a real process round trip carrying them), the database
   write (the case's row, its answer built as the response model serves it),
   the response's JSON encoding (sent without validation) — and what is left
   (HTTP, event loop, scheduling). Then the server's own account of the same
   requests, from its ``Server-Timing`` phases: arrival to the queue (split
   at the instants the whole body was in and the route began, so that
   middleware and routing, then JSON, validation and the dependencies, then
   the route's own work stand apart), the hand-over to the worker and back,
   the worker's job against the same job in process, storing the case, the
   rest inside the server, and outside it.
"""

from __future__ import annotations

import os

# One core's worth of BLAS/OpenMP: set before numpy is imported.
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import asyncio  # noqa: E402
import http.client  # noqa: E402
import json  # noqa: E402
import pickle  # noqa: E402
import select  # noqa: E402
import signal  # noqa: E402
import socket  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from concurrent.futures import ProcessPoolExecutor  # noqa: E402
from contextlib import ExitStack, contextmanager  # noqa: E402
from multiprocessing import get_context  # noqa: E402
from pathlib import Path  # noqa: E402

import httpx  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

import request_family  # noqa: E402
from load import server_timing  # noqa: E402

from app.core.strict_json import loads_strict  # noqa: E402
from app.core.openapi import ServedJSON  # noqa: E402
from app.schemas.designs import DesignRequest  # noqa: E402
from app.services import designs, jobs  # noqa: E402
from solver.sizing import size_catapult  # noqa: E402

#: Targets of the issue, printed beside the figures.
CHECKS_SHARE_TARGET = 0.20
HTTP_RATIO_TARGET = 1.3
TIME_LIMIT_S = 30.0
WARM_REQUESTS = 6


def percentile(samples: list[float], q: float) -> float:
    ordered = sorted(samples)
    return ordered[min(len(ordered) - 1, round(q / 100 * (len(ordered) - 1)))]


def ms(seconds: float) -> str:
    return f"{1e3 * seconds:8.2f} ms"


def line(label: str, samples: list[float]) -> None:
    if not samples:
        print(f"  {label:<40} (none)")
        return
    print(f"  {label:<40} p50 {ms(statistics.median(samples))}   p99 {ms(percentile(samples, 99))}   "
          f"({len(samples)} requests)")


def timed(fn, *args, rounds: int = 1):
    """(median wall time [s] of ``rounds`` calls, the last answer)."""
    times, out = [], None
    for _ in range(rounds):
        t0 = time.perf_counter()
        out = fn(*args)
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def timed_on_loop(coroutine_fn, *args, rounds: int = 1):
    """:func:`timed` for a coroutine function, each call awaited on one running event loop."""
    async def run():
        times, out = [], None
        for _ in range(rounds):
            t0 = time.perf_counter()
            out = await coroutine_fn(*args)
            times.append(time.perf_counter() - t0)
        return statistics.median(times), out
    return asyncio.run(run())


def prepared_family(bodies: list[dict], catalog) -> list:
    return [designs.prepare(DesignRequest.model_validate(body), catalog, TIME_LIMIT_S) for body in bodies]


# -- 1 and 2: in process -------------------------------------------------------------------------
def warm(prepared: list) -> None:
    """Build the NLPs and the checks' functions in this process."""
    for item in prepared[:WARM_REQUESTS]:
        job, args = designs.job_for(item)
        job(*args)


def local_job(item) -> tuple[float, dict]:
    """(wall time [s], answer) of the route's job for one prepared request, in this process."""
    job, args = designs.job_for(item)
    t0 = time.perf_counter()
    answer = job(*args)
    return time.perf_counter() - t0, answer


def checks_share(prepared: list, rounds: int) -> dict:
    """Per feasible request: sizing alone, the checks every answer gets, and each check on its own [s]."""
    from solver.field import FieldDesign, engine_out, sensitivities

    rows = []
    for item in prepared:
        sizing_s, answer = timed(size_catapult, item.problem, rounds=rounds)
        if answer.best is None:
            continue
        design = FieldDesign.from_sizing(item.problem, answer.best.design)
        # As the route's job calls them: with the sizing's verification of the design's launch.
        checks_s, _ = timed(jobs.design_checks, design, answer.best.performance, rounds=rounds)
        rows.append({"sizing": sizing_s, "checks": checks_s,
                     "engine_out": _timed_or_nan(engine_out, design, rounds),
                     "sensitivities": _timed_or_nan(sensitivities, design, rounds)})
    return {"rows": rows}


def _timed_or_nan(fn, design, rounds: int) -> float:
    from solver.domain import LaunchError

    try:
        return timed(fn, design, rounds=rounds)[0]
    except LaunchError:
        return float("nan")


# -- 3: over HTTP ----------------------------------------------------------------------------------
def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def start_server(workers: int, database: Path, log) -> tuple[subprocess.Popen, str]:
    """``python -m app`` on a free loopback port with the SQLite ``database``; returns once /health says ready."""
    port = free_port()
    env = {**os.environ, "DATABASE_URL": f"sqlite:///{database}"}
    env.pop("CATAPULT_USER_CORDS", None)
    process = subprocess.Popen([sys.executable, "-m", "app", "--host", "127.0.0.1", "--port", str(port),
                                "--workers", str(workers), "--log-level", "warning"],
                               cwd=ROOT, env=env, stdout=log, stderr=subprocess.STDOUT)
    base_url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 180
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
    raise SystemExit("the server did not become healthy within 180 s")


def make_key(database: Path) -> str:
    """A new engineer key in the SQLite ``database``, made as an operator makes one (``python -m app keys
    create``; its first line is the key)."""
    made = subprocess.run([sys.executable, "-m", "app", "keys", "create", "--role", "engineer", "--name", "bench"],
                          cwd=ROOT, env={**os.environ, "DATABASE_URL": f"sqlite:///{database}"}, capture_output=True,
                          text=True, check=True)
    return made.stdout.splitlines()[0].strip()


@contextmanager
def server(folder: Path, workers: int = 1, with_key: bool = False):
    """:func:`start_server` with a fresh database in ``folder``, stopped (SIGINT) on exit; yields (its URL, the
    headers a request sends: with ``with_key``, an engineer key made before the start, so that every request
    needs one)."""
    database = folder / "bench.sqlite3"
    headers = {"Authorization": f"Bearer {make_key(database)}"} if with_key else {}
    with (folder / "server.log").open("w") as log:
        process, base_url = start_server(workers, database, log)
        try:
            yield base_url, headers
        finally:
            process.send_signal(signal.SIGINT)
            try:
                process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                process.kill()


def server_total_s(header: str | None) -> float:
    """The ``total`` of a ``Server-Timing`` header [s]: the request's time inside the server."""
    return server_timing(header or "").get("total", float("nan")) / 1e3


class LeanClient:
    """POST with :mod:`http.client` on one kept-alive connection: the least a client can add over HTTP/1.1 (httpx,
    in pure Python over h11, adds about a millisecond of its own to each request on this kind of host)."""

    def __init__(self, base_url: str, headers: dict[str, str], timeout_s: float):
        url = httpx.URL(base_url)
        self.connection = http.client.HTTPConnection(url.host, url.port, timeout=timeout_s)
        self.headers = {**headers, "Content-Type": "application/json"}

    def post(self, path: str, body: dict) -> tuple[int, str | None, bytes]:
        """(status, its Server-Timing header, the whole body); the body is JSON-encoded here, as httpx does."""
        self._reopen_if_closed()
        self.connection.request("POST", path, body=json.dumps(body).encode(), headers=self.headers)
        response = self.connection.getresponse()
        return response.status, response.getheader("server-timing"), response.read()

    def _reopen_if_closed(self) -> None:
        """Drop a connection the server has closed (idle past its keep-alive timeout, 5 s in uvicorn, while the
        other client's pass ran), as httpx does before reusing one: http.client opens a new one on the next
        request. A readable idle socket means the server's end is closed."""
        sock = self.connection.sock
        if sock is not None and select.select([sock], [], [], 0)[0]:
            self.connection.close()

    def close(self) -> None:
        self.connection.close()


#: The HTTP clients each request is timed with, each in a pass of its own.
CLIENTS = ("httpx", "http.client")


def side_by_side(bodies: list[dict], prepared: list, rounds: int, http: bool, with_key: bool = False) -> dict:
    """Per request, the median over ``rounds`` of the route's job in process and (``http``) of POST
    /api/v1/designs (one client, one worker) with the server's own time in it (its Server-Timing total), taken in
    turn so that both sides meet the same load [s].

    Each round makes one pass over the family per client of :data:`CLIENTS` (httpx, then http.client), each pass
    timing the job in process right before each POST, so that each client's ratio is to in-process times taken
    beside its own POSTs, on the same load."""
    clients = CLIENTS if http else ()
    local = {name: [[] for _ in bodies] for name in clients or ("in process",)}
    remote = {name: [[] for _ in bodies] for name in clients}
    in_server = {name: [[] for _ in bodies] for name in clients}
    phases: list[list[dict[str, float]]] = [[] for _ in bodies]
    answers: list = [None] * len(bodies)
    with tempfile.TemporaryDirectory(prefix="catapult-bench-") as folder, ExitStack() as stack:
        senders = {}
        if http:
            base_url, headers = stack.enter_context(server(Path(folder), with_key=with_key))
            client = stack.enter_context(httpx.Client(base_url=base_url, headers=headers, timeout=120))
            lean = LeanClient(base_url, headers, 120)
            stack.callback(lean.close)

            def post_httpx(body: dict) -> tuple[int, str | None, str]:
                response = client.post("/api/v1/designs", json=body)
                return response.status_code, response.headers.get("server-timing"), response.text

            senders = {"httpx": post_httpx, "http.client": lambda body: lean.post("/api/v1/designs", body)}
            for cord in request_family.family_cords():
                response = client.post("/api/v1/cords", json=cord)
                assert response.status_code == 201, response.text
            for body in bodies[:WARM_REQUESTS]:
                for post in senders.values():
                    assert post(body)[0] == 201
        for _ in range(rounds):
            for name in clients or ("in process",):
                for i, (body, item) in enumerate(zip(bodies, prepared)):
                    seconds, answers[i] = local_job(item)
                    local[name][i].append(seconds)
                    if name not in senders:
                        continue
                    t0 = time.perf_counter()
                    status, header, text = senders[name](body)
                    remote[name][i].append(time.perf_counter() - t0)
                    assert status == 201, text
                    in_server[name][i].append(server_total_s(header))
                    if name == "httpx":
                        phases[i].append(server_timing(header or ""))
    all_local = [statistics.median([s for per_client in local.values() for s in per_client[i]])
                 for i in range(len(bodies))]
    return {"times": all_local,
            "paired": {name: [statistics.median(s) for s in local[name]] for name in clients},
            "remote": {name: [statistics.median(s) for s in remote[name]] for name in clients} if http else None,
            "in_server": {name: [statistics.median(s) for s in in_server[name]] for name in clients},
            "server_phases": [server_account(p, t) for p, t in zip(phases, local["httpx"])] if http else None,
            "feasible": [a["outcome"].get("design") is not None for a in answers], "answers": answers}


#: The server's account of a design request, from its Server-Timing phases [ms]: (label, phase sum).
SERVER_ACCOUNT = (
    ("arrival to the whole body: middleware, routing, the body's bytes", lambda p: p["body-in"]),
    ("the body to the route: JSON, validation, dependencies (key, catalogue)",
     lambda p: p["route-start"] - p["body-in"]),
    ("the route to the queue: calibration, prepare", lambda p: p["before-queue"] - p["route-start"]),
    ("in the queue", lambda p: p["queue"]),
    ("hand-over to the worker and back: pickles, pipes, wake-ups", lambda p: p["worker"] - p["solve-wall"]),
    ("the job in the worker, less the same job in process", lambda p: p["solve-wall"] - p["local"]),
    ("storing the case", lambda p: p["store"]),
    ("the rest in the server: middleware, routing, the response",
     lambda p: p["total"] - p["before-queue"] - p["queue"] - p["worker"] - p["store"]),
)


def server_account(samples: list[dict[str, float]], local_s: list[float]) -> dict[str, float]:
    """Per request, the median over its rounds of each :data:`SERVER_ACCOUNT` line [s] (each round's Server-Timing
    phases [ms], and the same round's job in process [s])."""
    out: dict[str, list[float]] = {label: [] for label, _ in SERVER_ACCOUNT}
    for phases, seconds in zip(samples, local_s):
        phases = {"queue": 0.0, "store": 0.0, **phases, "local": 1e3 * seconds}
        if not {"body-in", "route-start", "before-queue", "worker", "solve-wall", "total"} <= phases.keys():
            continue                              # a job without a worker process (in-thread): nothing to split
        for label, value in SERVER_ACCOUNT:
            out[label].append(value(phases) / 1e3)
    return {label: statistics.median(values) for label, values in out.items() if values}


# -- 4: where the HTTP extra goes ------------------------------------------------------------------
@contextmanager
def service_database(folder: Path):
    """A migrated SQLite database holding the six cords, as the server's; (session, base catalogue, the reader
    the routes read the stored cords with on the event loop)."""
    from app.core import migrate
    from app.core.db import LoopReader, create_db_engine, session_factory
    from app.services import cords

    url = f"sqlite:///{folder / 'breakdown.sqlite3'}"
    migrate.upgrade(url)
    engine = create_db_engine(url)
    base = cords.base_catalog(None)
    try:
        with session_factory(engine)() as session:
            for body in request_family.family_cords():
                cords.add_cord(session, base, body)
            yield session, base, LoopReader.for_url(url)
    finally:
        engine.dispose()


def breakdown(bodies: list[dict], answers: list[dict], rounds: int) -> dict[str, list[float]]:
    """Each step the route takes around the job, per request [s] (see the module docstring)."""
    from app.services import cords

    steps: dict[str, list[float]] = {name: [] for name in (
        "parse + validate request", "catalogue for the caller", "prepare", "pickle job arguments",
        "pickle answer", "process round trip (args + answer)", "database write", "encode response")}
    sizes = {"arguments_bytes": [], "answer_bytes": []}
    context = get_context("spawn")
    with tempfile.TemporaryDirectory(prefix="catapult-bench-") as folder, \
            service_database(Path(folder)) as (session, base, reader), \
            ProcessPoolExecutor(max_workers=1, mp_context=context) as hop:
        hop.submit(len, designs.job_for(prepared_family(bodies[:1], cords.catalog_for(session, base))[0])[1]).result()
        for body, answer in zip(bodies, answers):
            raw = json.dumps(body).encode()
            t, request = timed(lambda: DesignRequest.model_validate(loads_strict(raw)), rounds=rounds)
            steps["parse + validate request"].append(t)
            t, catalog = timed_on_loop(cords.catalog_now, session, base, reader, rounds=rounds)
            steps["catalogue for the caller"].append(t)
            t, prepared = timed(designs.prepare, request, catalog, TIME_LIMIT_S, rounds=rounds)
            steps["prepare"].append(t)
            _, args = designs.job_for(prepared)
            t, blob = timed(lambda: pickle.loads(pickle.dumps(args)) and pickle.dumps(args), rounds=rounds)
            steps["pickle job arguments"].append(t)
            sizes["arguments_bytes"].append(len(blob))
            t, answer_blob = timed(lambda: pickle.loads(pickle.dumps(answer)) and pickle.dumps(answer),
                                   rounds=rounds)
            steps["pickle answer"].append(t)
            sizes["answer_bytes"].append(len(answer_blob))
            # A real hop to a spawned worker and back: the arguments go, the answer returns.
            t, _ = timed(lambda: hop.submit(_round_trip, args, answer_blob).result(), rounds=rounds)
            steps["process round trip (args + answer)"].append(t)
            copy = pickle.loads(answer_blob)
            request_document = prepared.request      # the route makes it while the worker solves
            t0 = time.perf_counter()
            stored = designs.store_now(session, designs.new_case_values(request_document, copy, catalog))
            steps["database write"].append(time.perf_counter() - t0)
            t, _ = timed(lambda: ServedJSON(stored, status_code=201).body, rounds=rounds)
            steps["encode response"].append(t)
    return {"steps": steps, "sizes": sizes}


def _round_trip(args, answer_blob: bytes):
    """Run in the hop's worker: receives the job's arguments, returns the answer (pickled back)."""
    del args
    return pickle.loads(answer_blob)


# -- report ----------------------------------------------------------------------------------------
def report(local: dict, shares: dict, remote: dict[str, list[float]] | None, parts: dict | None,
           with_key: bool = False) -> None:
    times, feasible = local["times"], local["feasible"]
    print("\n1. In process: the route's job (jobs.* via designs.job_for, checks included), one core")
    line("all", times)
    line("feasible", [t for t, f in zip(times, feasible) if f])
    line("infeasible", [t for t, f in zip(times, feasible) if not f])

    rows = shares["rows"]
    print("\n2. Design checks against the sizing alone, per feasible request")
    if rows:
        for name in ("sizing", "checks", "engine_out", "sensitivities"):
            label = {"sizing": "size_catapult", "checks": "jobs.design_checks (every answer)",
                     "engine_out": "  engine-out tool (setting searched)",
                     "sensitivities": "  sensitivities tool"}[name]
            line(label, [r[name] for r in rows if r[name] == r[name]])
        per_request = [r["checks"] / r["sizing"] for r in rows]
        total = sum(r["checks"] for r in rows) / sum(r["sizing"] for r in rows)
        full = [(r["engine_out"] + r["sensitivities"]) / r["sizing"] for r in rows
                if r["engine_out"] == r["engine_out"] and r["sensitivities"] == r["sensitivities"]]
        print(f"  checks / sizing: median {statistics.median(per_request):6.1%}   of the totals {total:6.1%}   "
              f"worst {max(per_request):6.1%}   target ≤ {CHECKS_SHARE_TARGET:.0%}  "
              f"{'MET' if statistics.median(per_request) <= CHECKS_SHARE_TARGET else 'NOT MET'}")
        if full:
            print(f"  (the two tools from nothing, as their endpoints answer on first read: median "
                  f"{statistics.median(full):6.1%} of the sizing)")

    if remote is None:
        return
    print("\n3. Over HTTP: python -m app, 1 solver worker, SQLite, loopback, one client, "
          + ("an engineer key on every request" if with_key else "running open (no key exists)"))
    for name in CLIENTS:
        paired, posted = local["paired"][name], remote[name]
        print(f"  with {name}" + (" (a lean client: the standard library's, on one kept-alive connection)"
                                  if name != "httpx" else ""))
        line("  POST /api/v1/designs", posted)
        line("    feasible", [t for t, f in zip(posted, feasible) if f])
        line("    infeasible", [t for t, f in zip(posted, feasible) if not f])
        line("    inside the server (Server-Timing total)", local["in_server"][name])
        ratio = statistics.median(posted) / statistics.median(paired)
        per_request = statistics.median([h / t for h, t in zip(posted, paired)])
        outside = statistics.median([h - t for h, t in zip(posted, local["in_server"][name])])
        print(f"    HTTP p50 / in-process p50 = {ratio:.3f}×   (median per-request ratio {per_request:.2f}×, "
              f"+{1e3 * (statistics.median(posted) - statistics.median(paired)):.1f} ms; in-process p50 "
              f"{1e3 * statistics.median(paired):.1f} ms in this pass; outside the server {1e3 * outside:.2f} ms)   "
              f"target ≤ {HTTP_RATIO_TARGET}×  {'MET' if ratio <= HTTP_RATIO_TARGET else 'NOT MET'}")

    if parts is None:
        return
    print("\n4. Where the HTTP extra goes, as httpx sees it (median per request; the service's own functions, a "
          "database like the server's)")
    posted, paired = remote["httpx"], local["paired"]["httpx"]
    extra = statistics.median([h - t for h, t in zip(posted, paired)])
    accounted = 0.0
    for name, samples in parts["steps"].items():
        value = statistics.median(samples)
        if name not in ("pickle job arguments", "pickle answer"):   # the round trip includes both
            accounted += value
        print(f"  {name:<40} {ms(value)}")
    sizes = parts["sizes"]
    print(f"  {'(job arguments pickled)':<40} {statistics.median(sizes['arguments_bytes']) / 1024:8.1f} kB   "
          f"(answer {statistics.median(sizes['answer_bytes']) / 1024:.1f} kB)")
    print(f"  {'HTTP − in-process (median)':<40} {ms(extra)}")
    print(f"  {'rest: HTTP, event loop, threads':<40} {ms(extra - accounted)}")
    outside = statistics.median([h - t for h, t in zip(posted, local["in_server"]["httpx"])])
    print(f"  {'  of it outside the server (httpx, TCP)':<40} {ms(outside)}")
    accounts = [a for a in local["server_phases"] if a]
    if accounts:
        print("  The server's own account (its Server-Timing phases, median per request):")
        for label, _ in SERVER_ACCOUNT:
            values = [a[label] for a in accounts if label in a]
            if values:
                print(f"    {label:<76} {ms(statistics.median(values))}")
        print(f"    {'outside the server: the client, TCP':<76} {ms(outside)}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3, help="timings per request (median kept)")
    parser.add_argument("--requests", type=int, default=request_family.FAMILY_SIZE,
                        help="requests of the family used (default all)")
    parser.add_argument("--no-http", action="store_true", help="in-process figures only")
    parser.add_argument("--with-key", action="store_true",
                        help="a server with an API key, sent on every request (default: running open)")
    args = parser.parse_args()
    rounds = max(1, min(args.rounds, 20))
    bodies = request_family.family()[:max(1, args.requests)]
    load = os.getloadavg()
    print(f"family: {len(bodies)} requests over six synthetic user cords (bench/request_family.py); "
          f"{rounds} timings each; {os.cpu_count()} CPUs; load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    prepared = prepared_family(bodies, request_family.catalog_with())
    warm(prepared)
    shares = checks_share(prepared, rounds)
    local = side_by_side(bodies, prepared, rounds, http=not args.no_http, with_key=args.with_key)
    remote, parts = local["remote"], None
    if not args.no_http:
        parts = breakdown(bodies, local["answers"], rounds)
    report(local, shares, remote, parts, args.with_key)


if __name__ == "__main__":
    main()
