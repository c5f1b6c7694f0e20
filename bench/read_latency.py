"""Reads of stored cases and of the catalogue over HTTP: a case stored in the current served form against one
stored earlier, side by side.

Run: .venv/bin/python bench/read_latency.py [--samples 100]

The real server (``python -m app``, one solver worker, a temporary SQLite
database, loopback) stores the first 20 requests of ``bench/request_family.py``
over its six cords. Then 20 more copies of those cases are made as an
earlier version stored them: the same answers without the fingerprint of
the response model they were stored under (``designs.served_form`` NULL),
so that they are read through the model, stored an hour later, so that
they fill the listing's first page. One client then reads, in turn,
each sample after 25 ms idle (as a design tool's reads come):

- one case in the current form, and one stored earlier;
- a page of 20 cases in the current form, and a page of 20 stored earlier;
- one case's ``plot.svg``, drawn by a worker on its first read (before the
  timing) and stored; its trajectory (JSON and CSV); its engine-out check and
  setting chart, computed on their first read (before the timing) and stored;
  its sensitivities (a block of its answer);
- ``GET /api/v1/cords`` (the six cords and the built-in catalogue);
- ``GET /health``;
- the plots drawn on read from stored documents, each read once before the
  timing: the case's ``cord.svg``, a calibration's plot (the API's example),
  a cord test's (three cycles of a synthetic cord), a trade study's chart
  (the example) and a finished 2 × 2 sweep's map. The first read of each,
  the one before the timing, is printed apart: it draws.

Each line gives the client's p50 and the server's own (its ``Server-Timing``
total), and the pairs their ratio.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

import request_family  # noqa: E402
from http_latency import server, server_total_s  # noqa: E402

CASES = 20
IDLE_S = 0.025
#: A cord test's body: three triangle cycles 0 → 0.9 → 0 in strain of a made-up rubber cord (a cubic in strain,
#: the unloading branch 20 % below), no noise. Only its plot is timed, so its figures need no source.
_STRAINS = [0.9 * i / 60 for i in range(61)]
CORD_TEST = {"cord": {"id": "read-bench-tested", "name": "read bench tested cord", "diameter_mm": 16.0},
             "specimen": {"gauge_length_m": 0.5, "temperature_c": 20.0}, "discard_first_cycle": False,
             "samples": [{"strain": e, "force_n": factor * (900 * e - 700 * e ** 2 + 450 * e ** 3), "cycle": c,
                          "direction": direction}
                         for c in (1, 2, 3)
                         for direction, factor, strains in (("load", 1.0, _STRAINS), ("unload", 0.8, _STRAINS[::-1]))
                         for e in strains]}


def store_earlier_copies(database: Path) -> list[str]:
    """A copy of every stored case as an earlier version wrote it, without its served form, stored an hour later
    (so that they fill the listing's first page); their ids."""
    from datetime import timedelta

    from sqlalchemy import insert, select

    from app.core.db import create_db_engine
    from app.models import DesignCase, new_id

    engine = create_db_engine(f"sqlite:///{database}")
    ids = []
    try:
        with engine.begin() as connection:
            for row in connection.execute(select(DesignCase)).mappings().all():
                copy, case_id = dict(row), new_id()
                links = {name: link and link.replace(row["id"], case_id)
                         for name, link in row["response"]["links"].items()}
                copy.update(id=case_id, created_at=row["created_at"] + timedelta(hours=1), served_form=None,
                            response={**row["response"], "id": case_id, "links": links})
                connection.execute(insert(DesignCase).values(**copy))
                ids.append(case_id)
    finally:
        engine.dispose()
    return ids


def timed_reads(client: httpx.Client, path: str, samples: int, params: dict | None = None) -> tuple[list, list, int]:
    """(client seconds, server seconds, bytes of the last answer) of ``samples`` GETs, each after :data:`IDLE_S`."""
    client_s, server_s, size = [], [], 0
    for _ in range(samples):
        time.sleep(IDLE_S)
        t0 = time.perf_counter()
        response = client.get(path, params=params)
        client_s.append(time.perf_counter() - t0)
        assert response.status_code == 200, response.text
        server_s.append(server_total_s(response.headers.get("server-timing")))
        size = len(response.content)
    return client_s, server_s, size


def drawn_on_read(client: httpx.Client, case: str) -> dict[str, str]:
    """The plots drawn on read from stored documents: the cord curve of the ``case`` (its path), and those of a
    calibration, a cord test, a trade study and a finished sweep stored here (label: path)."""
    from app.schemas.examples import CALIBRATION_EXAMPLE, DESIGN_EXAMPLE
    from app.schemas.trade_studies import TRADE_STUDY_EXAMPLE

    made = {}
    for label, path, body, link in (("a calibration's plot", "/api/v1/calibrations", CALIBRATION_EXAMPLE, "plot"),
                                    ("a cord test's plot", "/api/v1/cord-tests", CORD_TEST, "plot"),
                                    ("a trade study's chart", "/api/v1/trade-studies", TRADE_STUDY_EXAMPLE, "chart")):
        response = client.post(path, json=body)
        assert response.status_code == 201, response.text
        made[label] = response.json()["links"][link]
    base = {**DESIGN_EXAMPLE, "search": {**DESIGN_EXAMPLE["search"], "alternatives": 0}}
    response = client.post("/api/v1/sweeps", json={"base": base, "axes": [
        {"path": "uav.mass_kg", "values": [60, 70]}, {"path": "uav.stall_speed_m_s", "values": [17, 18]}]})
    assert response.status_code == 202, response.text
    deadline = time.monotonic() + 120
    while (status := client.get(response.headers["location"]).json())["done"] < status["total"]:
        assert time.monotonic() < deadline, status
        time.sleep(0.1)
    return {"a case's cord.svg": f"{case}/cord.svg", **made,
            "a sweep's map": f"{response.headers['location']}/map.svg"}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=100, help="reads of each kind")
    args = parser.parse_args()
    samples = max(5, args.samples)
    bodies = [{**body, "name": f"read bench {i}"} for i, body in enumerate(request_family.family()[:CASES])]
    with tempfile.TemporaryDirectory(prefix="catapult-bench-") as folder:
        with server(Path(folder)) as (base_url, headers), \
                httpx.Client(base_url=base_url, headers=headers, timeout=120) as client:
            for cord in request_family.family_cords():
                assert client.post("/api/v1/cords", json=cord).status_code == 201
            posted = [client.post("/api/v1/designs", json=body).json() for body in bodies]
            current = [document["id"] for document in posted]
            links = next(document["links"] for document in posted if "plot" in document["links"])
            plot = links["plot"]
            for first in (plot, links["engine_out"], links["setting_chart"]):
                assert client.get(first).status_code == 200     # computed once by a worker and stored
            earlier = store_earlier_copies(Path(folder) / "bench.sqlite3")
            newest = [item["id"] for item in client.get("/api/v1/designs", params={"limit": CASES}).json()["items"]]
            assert set(newest) == set(earlier) and len(earlier) == CASES       # the first page: the earlier copies
            kinds = {
                "one case, current form": (f"/api/v1/designs/{current[0]}", None),
                "one case, stored earlier": (f"/api/v1/designs/{earlier[0]}", None),
                "page of 20, current form": ("/api/v1/designs", {"limit": CASES, "offset": CASES}),
                "page of 20, stored earlier": ("/api/v1/designs", {"limit": CASES, "offset": 0}),
                "one case's plot.svg, stored": (plot, None),
                "its trajectory": (links["trajectory"], None),
                "its trajectory as CSV": (f"{links['trajectory']}.csv", None),
                "its engine-out, stored": (links["engine_out"], None),
                "its sensitivities": (links["sensitivities"], None),
                "its setting chart, stored": (links["setting_chart"], None),
                "GET /api/v1/cords": ("/api/v1/cords", None),
                "GET /health": ("/health", None),
            }
            first_reads = {}
            for name, path in drawn_on_read(client, links["self"]).items():
                first_reads[name] = timed_reads(client, path, 1)        # draws
                kinds[f"{name}, again"] = (path, None)
            figures = {name: timed_reads(client, path, samples, params) for name, (path, params) in kinds.items()}
    print(f"reads over HTTP: python -m app, SQLite, loopback; {samples} reads each, {1e3 * IDLE_S:.0f} ms idle "
          f"before each")
    for name, (client_s, server_s, size) in figures.items():
        print(f"  {name:<28} {size / 1024:7.1f} kB   client p50 {1e3 * statistics.median(client_s):6.2f} ms   "
              f"in the server p50 {1e3 * statistics.median(server_s):6.2f} ms")
    print("  the first read of each plot drawn on read (the one before the timing):")
    for name, ([client_s], [server_s], _) in first_reads.items():
        print(f"    {name:<26} client {1e3 * client_s:7.1f} ms   in the server {1e3 * server_s:7.1f} ms")
    for what in ("one case", "page of 20"):
        now, then = figures[f"{what}, current form"], figures[f"{what}, stored earlier"]
        print(f"  {what}: stored earlier / current form, in the server "
              f"{statistics.median(then[1]) / statistics.median(now[1]):.2f}×, at the client "
              f"{statistics.median(then[0]) / statistics.median(now[0]):.2f}×")


if __name__ == "__main__":
    main()
