"""The real server: ``python -m app`` in its own process, a process pool of solver workers, HTTP over loopback.

Restart tests: a stopped server's cases are there when it starts again on the
same database; a batch whose server was killed mid-way is finished by the next.
"""

from __future__ import annotations

import copy
import sqlite3
import time
from pathlib import Path

import httpx
from numpy.testing import assert_allclose

from app.schemas.examples import DESIGN_EXAMPLE, SIMULATION_EXAMPLE
from app.services.solver_pool import FORKSERVER, INHERITED
from tests.app.helpers import COLD, child_pids, live_server, parent_pid, sqlite_url


def sweep(count: int, alternatives: int = 3) -> dict:
    cases = []
    for i in range(count):
        case = copy.deepcopy(DESIGN_EXAMPLE)
        case["uav"]["stall_speed_m_s"] = 15.0 + 5.0 * i / count
        case["search"]["alternatives"] = alternatives
        cases.append(case)
    return {"cases": cases}


def wait_done(http: httpx.Client, location: str, timeout_s: float = 120.0) -> dict:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        body = http.get(location).json()
        if body["done"] == body["total"]:
            return body
        time.sleep(0.1)
    raise TimeoutError(body)


def wait_gone(pids: list[int], timeout_s: float = 10.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if not any(Path(f"/proc/{pid}").exists() for pid in pids):
            return True
        time.sleep(0.1)
    return False


def test_server_process_pool_and_restart(tmp_path):
    url, log = sqlite_url(tmp_path / "served.sqlite3"), tmp_path / "server.log"
    with live_server(url, log, workers=2) as (base, process):
        with httpx.Client(base_url=base, timeout=60) as http:
            health = http.get("/health").json()
            solver = health["solver"]
            assert (solver["mode"], solver["workers"], solver["ready"]) == ("process", 2, True)
            pids = solver["worker_pids"]
            assert len(pids) == 2 + solver["reserve_workers"] and process.pid not in pids

            simulation = http.post("/api/v1/simulations", json=SIMULATION_EXAMPLE)
            assert simulation.status_code == 201, simulation.text
            assert_allclose(simulation.json()["performance"]["exit_speed_m_s"], 21.848, rtol=1e-3)

            design = http.post("/api/v1/designs", json=DESIGN_EXAMPLE)
            assert design.status_code == 201 and design.json()["status"] == "optimal"
            batch = http.post("/api/v1/batches", json=sweep(10))
            assert batch.status_code == 202
            finished = wait_done(http, batch.headers["location"])
            assert finished["status"] == "succeeded"
            plot = http.get(f"{design.headers['location']}/plot.svg")
            assert plot.headers["content-type"].startswith("image/svg+xml")

    # Same database, a new process; it only reads what the first stored, so its solver is built on first use.
    with live_server(url, log, workers=1, **COLD) as (base, _):
        with httpx.Client(base_url=base, timeout=60) as http:
            assert http.get(design.headers["location"]).json() == design.json()
            assert http.get(f"/api/v1/simulations/{simulation.json()['id']}").json() == simulation.json()
            assert http.get(batch.headers["location"]).json() == finished
            listed = [item["id"] for item in http.get("/api/v1/designs", params={"limit": 200}).json()["items"]]
            assert design.json()["id"] in listed


def test_batch_of_a_killed_server_is_finished_by_the_next(tmp_path):
    url, log = sqlite_url(tmp_path / "killed.sqlite3"), tmp_path / "server.log"
    with live_server(url, log, workers=1) as (base, process):
        with httpx.Client(base_url=base, timeout=60) as http:
            batch = http.post("/api/v1/batches", json=sweep(60, alternatives=5))
            assert batch.status_code == 202
            location = batch.headers["location"]
            solver = http.get("/health").json()["solver"]
            workers = solver["worker_pids"]
            parents = {parent_pid(pid) for pid in workers}
            if solver["start_method"] == FORKSERVER:        # forked from the warm fork server, the server's child
                (fork_server,) = parents
                assert fork_server != process.pid and fork_server in child_pids(process.pid)
                assert [w["warmed"] for w in solver["worker_memory"] if not w["reserve"]] == [INHERITED]
            else:
                assert parents == {process.pid}
            deadline = time.monotonic() + 60
            while (state := http.get(location).json())["done"] == 0 and time.monotonic() < deadline:
                time.sleep(0.05)
            process.kill()                                  # no shutdown: its running item stays 'running'
            process.wait()
    assert 0 < state["done"] < state["total"]
    assert wait_gone(workers), "the killed server's solver workers must exit, not linger as orphans"
    assert wait_gone(list(parents)), "the killed server's fork server must exit too"
    # What the kill interrupted, read from the database itself: an item the last poll listed as
    # running may have finished before the kill landed. A claimed item counts a run once a worker took it.
    with sqlite3.connect(tmp_path / "killed.sqlite3") as db:
        interrupted = dict(db.execute("SELECT position, attempts FROM batch_items WHERE status = 'running'"))
    with live_server(url, log, workers=1) as (base, _):
        with httpx.Client(base_url=base, timeout=60) as http:
            finished = wait_done(http, location)
    assert finished["status"] == "succeeded" and finished["succeeded"] == 60
    assert interrupted, "nothing was in flight at the kill"
    for position, runs in interrupted.items():          # re-queued on start (its server's process is gone), run again
        assert finished["items"][position]["attempts"] == runs + 1
