"""What it takes to accept one batch of worst-case designs, phase by phase, in process.

Run: .venv/bin/python bench/batch_acceptance.py [--batches 30] [--cases 200]

POST /api/v1/batches parses the body on the server's event loop (FastAPI's
own parse, so that a malformed body gets its 422) and reads the caller's
catalogue; a solver worker then accepts it (``batches.accept``: the request
model's validation, every case's checks and preparation, the rows' INSERT
statements); the server writes those in one transaction
(``batches.store_accepted``, in a thread). This times each phase on a scratch
SQLite database, for ``--batches`` batches of ``--cases`` of bench/load.py's
worst designs (the first two are a warm-up), and prints the median per phase
[ms] and per case [µs]; the server's own share (parse, catalogue, write) is
what every other request waits behind. Compare two trees by running it in
each, alternately, on a quiet machine.
"""

from __future__ import annotations

import argparse
import json
import random
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from load import worst_design  # noqa: E402

from app.core.db import create_db_engine, session_factory  # noqa: E402
from app.core.migrate import upgrade  # noqa: E402
from app.core.strict_json import loads_strict  # noqa: E402
from app.services import batches  # noqa: E402
from app.services.cords import catalog_for  # noqa: E402
from catalog.loader import load_catalog  # noqa: E402

WARM_UP_BATCHES = 2
PHASES = ("parse (server, loop)", "catalogue (server)", "accept (worker)", "write (server, thread)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batches", type=int, default=30, help="timed batches (after two warm-up ones)")
    parser.add_argument("--cases", type=int, default=200, help="cases per batch")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="catapult-accept-") as scratch:
        url = f"sqlite:///{scratch}/bench.sqlite3"
        upgrade(url)
        engine = create_db_engine(url)
        sessions = session_factory(engine)
        base = load_catalog()
        rng = random.Random(1)
        bodies = [json.dumps({"name": "worst batch", "cases": [worst_design(rng) for _ in range(args.cases)]}).encode()
                  for _ in range(WARM_UP_BATCHES + args.batches)]
        times: dict[str, list[float]] = {phase: [] for phase in PHASES}
        for number, body in enumerate(bodies):
            t0 = time.perf_counter()
            loads_strict(body)
            t1 = time.perf_counter()
            with sessions() as session:
                catalog = catalog_for(session, base)
                t2 = time.perf_counter()
                accepted = batches.accept(body, True, catalog, args.cases, 30.0, "bench", engine.url.drivername)
                t3 = time.perf_counter()
                batches.store_accepted(session, accepted)
            t4 = time.perf_counter()
            if number >= WARM_UP_BATCHES:
                for phase, start, end in zip(PHASES, (t0, t1, t2, t3), (t1, t2, t3, t4)):
                    times[phase].append((end - start) * 1e3)
        engine.dispose()
    print(f"accepting a batch of {args.cases} worst designs, median of {args.batches} batches:")
    total = 0.0
    for phase in PHASES:
        median = statistics.median(times[phase])
        total += median
        print(f"  {phase:26s} {median:7.2f} ms   {median / args.cases * 1e3:6.1f} µs per case")
    print(f"  {'total':26s} {total:7.2f} ms   {total / args.cases * 1e3:6.1f} µs per case")
    server = sum(statistics.median(times[phase]) for phase in PHASES if "server" in phase)
    print(f"  {'of it in the server':26s} {server:7.2f} ms   (what its other requests wait behind)")


if __name__ == "__main__":
    main()
