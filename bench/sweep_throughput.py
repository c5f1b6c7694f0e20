"""Sweep throughput end to end through the API: cases per second from POST /api/v1/sweeps to the last point.

Run: .venv/bin/python bench/sweep_throughput.py [--workers W] [--save-docs]

Starts the real server (``python -m app``, W solver workers, a temporary
SQLite database, loopback only), waits until it is warm, then posts the
paper's rail over the whole catalogue (the OpenAPI example without
``search.cord_ids``, no alternatives) over UAV mass 40 … 94 kg step 6 ×
stall speed 15 … 24.5 m/s step 0.5 (10 × 20 = 200 design cases, the high
stall speeds infeasible), polls the sweep until every point is done, and
prints the throughput (points / wall time from the POST to the last point)
beside the target, the status counts, and the time to fetch the CSV and the
map. ``--save-docs``
writes the map to docs/img/sweep-map.svg and the CSV to
docs/img/sweep-results.csv.
"""

from __future__ import annotations

import argparse
import copy
import os
import sys
import tempfile
import time
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from app.schemas.examples import DESIGN_EXAMPLE  # noqa: E402
from http_latency import server  # noqa: E402

AXES = [{"path": "uav.mass_kg", "start": 40, "stop": 94, "step": 6},
        {"path": "uav.stall_speed_m_s", "start": 15, "stop": 24.5, "step": 0.5}]
#: End-to-end sweep throughput the service aims for on 2 cores [cases/s].
TARGET_CASES_PER_S = 50.0
WARM_DESIGNS = 2


def run_sweep(base_url: str, save_docs: bool) -> dict[str, float]:
    base = copy.deepcopy(DESIGN_EXAMPLE)
    base["search"]["alternatives"] = 0
    del base["search"]["cord_ids"]              # the whole catalogue
    with httpx.Client(base_url=base_url, timeout=300) as http:
        deadline = time.monotonic() + 600              # every solver process warm (a reserve warms after /health)
        while any(w.get("state") == "starting" for w in http.get("/health").json()["solver"].get("worker_memory", [])):
            if time.monotonic() > deadline:
                raise SystemExit("the solver workers did not warm up within 600 s")
            time.sleep(1.0)
        for _ in range(WARM_DESIGNS):          # the workers' first designs build nothing the sweep then pays for
            http.post("/api/v1/designs", json=base).raise_for_status()
        started = time.perf_counter()
        response = http.post("/api/v1/sweeps", json={"name": "paper rail, whole catalogue: mass × stall speed",
                                                     "base": base, "axes": AXES})
        response.raise_for_status()
        location = response.headers["location"]
        accepted_s = time.perf_counter() - started
        while True:
            status = http.get(location)
            body = status.json()
            if body["done"] == body["total"]:
                break
            time.sleep(min(float(status.headers.get("retry-after", 1)), 0.5))
        wall_s = time.perf_counter() - started
        t0 = time.perf_counter()
        csv_text = http.get(f"{location}/results?format=csv").text
        csv_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        svg = http.get(body["links"]["map"]).content
        map_s = time.perf_counter() - t0
    if save_docs:
        folder = ROOT / "docs" / "img"
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "sweep-map.svg").write_bytes(svg)
        (folder / "sweep-results.csv").write_text(csv_text)
        print(f"wrote {folder / 'sweep-map.svg'} and {folder / 'sweep-results.csv'}")
    total = body["total"]
    print(f"sweep {total} points (10 × 20, whole catalogue): accepted in {accepted_s * 1e3:.0f} ms, all done in "
          f"{wall_s:.1f} s  -> {total / wall_s:.2f} cases/s end to end (target >= {TARGET_CASES_PER_S:g})  "
          f"({body['succeeded']} succeeded, {body['failed']} failed); "
          f"CSV {csv_s * 1e3:.0f} ms, map {map_s * 1e3:.0f} ms")
    return {"cases_per_s": total / wall_s, "wall_s": wall_s}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2, help="solver processes of the server")
    parser.add_argument("--save-docs", action="store_true", help="write the map and the CSV to docs/img/")
    args = parser.parse_args()
    print(f"{os.cpu_count()} CPUs (server, {args.workers} workers and the client share them)")
    with tempfile.TemporaryDirectory(prefix="catapult-sweep-bench-") as folder, \
            server(Path(folder), args.workers) as (base_url, _headers):
        run_sweep(base_url, args.save_docs)                # the server answers /health once its workers are warm

if __name__ == "__main__":
    main()
