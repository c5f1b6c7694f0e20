"""A replaced solver worker: from its predecessor's crash to its first design answered, forked warm vs spawned.

Run: .venv/bin/python bench/worker_replacement.py [--runs 3] [--request 9]

For each start method (``forkserver``: forked from the warm fork server; ``spawn``: each worker warms itself)
a one-worker pool (no reserve) is started and warmed, answers one design of the shared request family
(``bench/request_family.py``), then its worker is crashed (``os._exit``) and the same design is sent at once:
the figure is the time from the crash to that answer (the replacement's start and warm-up, then the solve), next
to the solve alone on a warm worker. Runs alternate between the methods; the load average is printed.
"""

from __future__ import annotations

import argparse
import asyncio
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from app.core.errors import Problem  # noqa: E402
from app.services import jobs  # noqa: E402
from app.services.solver_pool import FORKSERVER, SPAWN, SolverPool  # noqa: E402
from bench.request_family import problems  # noqa: E402
from bench.startup_time import alternate, load_average, seconds  # noqa: E402


async def one_run(start_method: str, problem) -> dict:
    pool = SolverPool(1, warm_up=True, reserve_workers=0, start_method=start_method)
    await pool.start()
    try:
        assert await pool.wait_ready(600)
        sent = time.monotonic()
        await pool.run(jobs.run_design, problem, timeout_s=120)
        warm_s = time.monotonic() - sent
        crashed = time.monotonic()
        try:
            await pool.run(os._exit, 3, timeout_s=60)
        except Problem:
            pass
        await pool.run(jobs.run_design, problem, timeout_s=600)
        replaced_s = time.monotonic() - crashed
        warmed = [w["warmed"] for w in pool.describe()["worker_memory"]]
    finally:
        await pool.close()
    return {"warm_design_s": warm_s, "crash_to_design_s": replaced_s, "warmed": warmed}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--request", type=int, default=9, help="which request of the family (default 9, a small one)")
    arguments = parser.parse_args()
    problem = problems()[arguments.request]
    print(f"load average before: {load_average()}")
    results = alternate([FORKSERVER, SPAWN], arguments.runs, lambda method: asyncio.run(one_run(method, problem)))
    for method, runs in results.items():
        print(f"{method}: crash to the replacement's first design {seconds(runs, 'crash_to_design_s')}; the design "
              f"on a warm worker {seconds(runs, 'warm_design_s')}; replacement warmed {runs[-1]['warmed']}")
    print(f"load average after: {load_average()}")


if __name__ == "__main__":
    main()
