"""Fair use over HTTP: a full solver queue is a 503 problem with Retry-After, and a request's deadline counts the
time it waited in the queue (a 504 problem)."""

from __future__ import annotations

import copy
import functools
import threading

import pytest
from fastapi.testclient import TestClient

from app.main import create_app
from app.schemas.examples import DESIGN_EXAMPLE
from tests.app.helpers import assert_problem, make_settings, sqlite_url


class Gate:
    def __init__(self):
        self.opened = threading.Event()
        self.entered = threading.Event()

    def hold(self) -> None:
        self.entered.set()
        assert self.opened.wait(60), "the test never opened the gate"


@pytest.fixture
def held_app(tmp_path):
    """A server whose one solver thread the test holds busy, with a queue of one and a 0.5 s deadline."""
    settings = make_settings(sqlite_url(tmp_path / "admission.sqlite3"), warm_up_solver=False, solver_queue_limit=1,
                             solver_time_limit_s=0.5, solver_grace_s=0.0)
    gate = Gate()
    with TestClient(create_app(settings)) as client:
        pool = client.app.state.pool
        held = client.portal.start_task_soon(functools.partial(pool.run, gate.hold, timeout_s=None, caller="holder"))
        assert gate.entered.wait(30)
        try:
            yield client, pool, gate
        finally:
            gate.opened.set()
            held.result(30)


def test_a_full_queue_answers_503_with_retry_after(held_app):
    client, pool, gate = held_app
    waiting = client.portal.start_task_soon(functools.partial(pool.run, gate.hold, timeout_s=None, caller="waiter"))
    try:
        response = client.post("/api/v1/designs", json=copy.deepcopy(DESIGN_EXAMPLE))
        problem = assert_problem(response, 503)
        assert "queue" in problem["detail"] and int(response.headers["retry-after"]) >= 1
        assert client.get("/health").json()["solver"]["refused"] == 1
    finally:
        gate.opened.set()
        waiting.result(30)


def test_the_deadline_counts_the_time_spent_waiting(held_app):
    client, pool, _ = held_app
    response = client.post("/api/v1/designs", json=copy.deepcopy(DESIGN_EXAMPLE))
    problem = assert_problem(response, 504)                # it never reached a worker: the queue used its 0.5 s
    assert "in the queue" in problem["detail"]
    solver = client.get("/health").json()["solver"]
    assert solver["timed_out"] == 1 and solver["queued"]["interactive"] == 0
    assert all("pid" not in worker for worker in solver["worker_memory"])


def test_a_response_says_where_its_time_went_in_server_timing(tmp_path):
    """Server-Timing names each phase of a design (in the server, in the queue, in the worker, its CPU time, where
    it ran, storing the case) and the total, and the phases in sequence add up to no more than the total. The
    instants the body was in and the route began come in order before the queue."""
    settings = make_settings(sqlite_url(tmp_path / "timing.sqlite3"), warm_up_solver=False)
    with TestClient(create_app(settings)) as client:
        body = copy.deepcopy(DESIGN_EXAMPLE)
        body["search"]["alternatives"] = 0
        response = client.post("/api/v1/designs", json=body)
        assert response.status_code == 201, response.text
        phases = {}
        for part in response.headers["server-timing"].split(","):
            name, _, duration = part.strip().partition(";dur=")
            phases[name] = float(duration)
        assert {"body-in", "route-start", "before-queue", "queue", "worker", "solve-cpu", "caller-mean-job",
                "general", "store", "total"} <= set(phases)
        assert all(value >= 0 for value in phases.values())
        assert phases["body-in"] <= phases["route-start"] <= phases["before-queue"]
        assert phases["before-queue"] + phases["queue"] + phases["worker"] + phases["store"] <= phases["total"]
        assert phases["solve-cpu"] > 0
        listed = client.get("/api/v1/designs")        # a request without the solver: the total alone
        assert listed.headers["server-timing"].startswith("total;dur=")
