"""Crash safety: the real server is killed with SIGKILL in the middle of a batch (while clients are also storing
designs), then started again on the same SQLite file.

After every kill: ``PRAGMA integrity_check`` is ``ok`` and every case the
server acknowledged (a 201 received, or a batch item seen succeeded) reads
back unchanged. After the last restart the batch finishes: with retries,
every item succeeds and the interrupted ones ran again; with
``CATAPULT_BATCH_MAX_ATTEMPTS=1``, the interrupted items are marked failed
("abandoned") and the rest succeed.
"""

from __future__ import annotations

import copy
import sqlite3
import threading
import time
from pathlib import Path

import httpx
import pytest

from app.schemas.examples import DESIGN_EXAMPLE
from tests.app.helpers import live_server, sqlite_url
from tests.app.test_server import sweep, wait_done, wait_gone
from tests.reliability.conftest import record


def integrity(path: Path) -> str:
    with sqlite3.connect(path) as connection:
        return connection.execute("PRAGMA integrity_check").fetchone()[0]


def left_running(path: Path, location: str) -> set[int]:
    """Positions the killed server left running in a worker (a run counted), read from the file itself."""
    with sqlite3.connect(path) as connection:
        rows = connection.execute("SELECT position FROM batch_items WHERE batch_id = ? AND status = 'running' "
                                  "AND attempts > 0", (location.rsplit("/", 1)[-1],)).fetchall()
    return {position for (position,) in rows}


class Writer(threading.Thread):
    """Stores designs one after another until stopped; keeps what the server acknowledged (201)."""

    def __init__(self, base: str):
        super().__init__(daemon=True)
        self.base = base
        self.acknowledged: dict[str, dict] = {}
        self.stop = threading.Event()

    def run(self) -> None:
        with httpx.Client(base_url=self.base, timeout=30) as http:
            i = 0
            while not self.stop.is_set() and i < 500:
                body = copy.deepcopy(DESIGN_EXAMPLE)
                body["name"] = f"acknowledged {i}"
                body["uav"]["stall_speed_m_s"] = 16.0 + (i % 40) / 10
                body["search"]["alternatives"] = 0
                i += 1
                try:
                    response = http.post("/api/v1/designs", json=body)
                except httpx.HTTPError:                      # the server died under this request
                    return
                if response.status_code == 201:
                    self.acknowledged[response.json()["id"]] = response.json()


def kill_mid_batch(database: Path, log: Path, location: str | None, cases: int, kill_after_done: int,
                   **env: str) -> tuple[str, dict, dict]:
    """Start the server, queue the batch (first run), kill it once ``kill_after_done`` items are done."""
    with live_server(sqlite_url(database), log, workers=2, **env) as (base, process):
        writer = Writer(base)
        writer.start()
        with httpx.Client(base_url=base, timeout=60) as http:
            if location is None:
                accepted = http.post("/api/v1/batches", json=sweep(cases, alternatives=5))
                assert accepted.status_code == 202, accepted.text
                location = accepted.headers["location"]
            workers = http.get("/health").json()["solver"]["worker_pids"]
            deadline = time.monotonic() + 120
            while (state := http.get(location).json())["done"] < kill_after_done:
                assert time.monotonic() < deadline, state
                time.sleep(0.02)
            process.kill()                                      # SIGKILL: no shutdown of any kind
            process.wait()
        writer.stop.set()
        writer.join(30)
    assert wait_gone(workers), "the killed server's solver workers must exit"
    assert state["done"] < state["total"], "the batch finished before the kill: make it longer"
    return location, state, writer.acknowledged


def check_acknowledged(http: httpx.Client, acknowledged: dict[str, dict], seen: list[dict]) -> int:
    """Every design answered 201, and every batch item seen succeeded before a kill, reads back."""
    for design_id, body in acknowledged.items():
        assert http.get(f"/api/v1/designs/{design_id}").json() == body
    succeeded = {item["design_id"] for state in seen for item in state["items"] if item["status"] == "succeeded"}
    for design_id in succeeded:
        assert http.get(f"/api/v1/designs/{design_id}").status_code == 200
    return len(acknowledged) + len(succeeded)


#: Batch items per kill: enough that a kill lands before the batch is done (an item takes ~20 ms).
CASES_PER_KILL = 40


def crash_runs(tmp_path, kills: int, cases: int, **env: str) -> dict:
    database, log = tmp_path / "crash.sqlite3", tmp_path / "server.log"
    location, acknowledged, seen = None, {}, []
    interrupted: set[int] = set()
    for k in range(kills):
        done_before = seen[-1]["done"] if seen else 0
        location, state, stored = kill_mid_batch(database, log, location, cases, done_before + 2, **env)
        acknowledged.update(stored)
        seen.append(state)
        assert integrity(database) == "ok"
        interrupted |= left_running(database, location)
        record("crash safety: SIGKILLs mid-batch", 1)
    with live_server(sqlite_url(database), log, workers=2, **env) as (base, _):
        with httpx.Client(base_url=base, timeout=60) as http:
            verified = check_acknowledged(http, acknowledged, seen)
            finished = wait_done(http, location, timeout_s=300)
            for item in finished["items"]:
                if item["status"] == "succeeded":
                    assert http.get(f"/api/v1/designs/{item['design_id']}").status_code == 200
    assert integrity(database) == "ok"
    record("crash safety: acknowledged cases verified after restarts", verified)
    assert finished["done"] == finished["total"] == cases
    return {"finished": finished, "interrupted": interrupted, "acknowledged": acknowledged}


@pytest.mark.slow            # make test keeps one kill (tests/app/test_server.py) and the no-retry case
def test_killed_twice_mid_batch_then_finished(tmp_path):
    outcome = crash_runs(tmp_path, kills=2, cases=CASES_PER_KILL * 2)
    finished, interrupted = outcome["finished"], outcome["interrupted"]
    assert interrupted, "no item was running at a kill"
    assert outcome["acknowledged"], "the writer stored nothing before the kills"
    assert finished["status"] == "succeeded" and finished["succeeded"] == CASES_PER_KILL * 2
    for position in interrupted:                              # re-queued after each kill, run again
        assert finished["items"][position]["attempts"] >= 2


def test_without_retries_interrupted_items_are_failed(tmp_path):
    outcome = crash_runs(tmp_path, kills=1, cases=CASES_PER_KILL, CATAPULT_BATCH_MAX_ATTEMPTS="1")
    finished, interrupted = outcome["finished"], outcome["interrupted"]
    assert interrupted
    for item in finished["items"]:
        if item["position"] in interrupted:
            assert item["status"] == "failed" and item["error"]["type"] == "/problems/abandoned", item
        else:
            assert item["status"] == "succeeded", item
    assert finished["status"] == "partial" and finished["failed"] == len(interrupted)


@pytest.mark.slow
def test_killed_five_times_mid_batch(tmp_path):
    # More runs allowed than kills: this is about losing nothing and doing nothing twice. Which item a kill
    # catches depends on the load (the first item on a slow worker can be caught again), and the attempt limit
    # has its own case above.
    finished = crash_runs(tmp_path, kills=5, cases=CASES_PER_KILL * 5, CATAPULT_BATCH_MAX_ATTEMPTS="6")["finished"]
    assert finished["status"] == "succeeded" and finished["succeeded"] == CASES_PER_KILL * 5
