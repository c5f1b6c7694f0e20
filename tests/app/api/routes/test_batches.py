"""POST/GET /api/v1/batches."""

from __future__ import annotations

import copy
import time
from collections import Counter

import pytest
from sqlalchemy import func, select

from app.models import Batch
from app.services.batches import status_of
from tests.app.helpers import assert_problem, error_fields

URL = "/api/v1/batches"


def stall_sweep(design_body: dict, speeds) -> list[dict]:
    cases = []
    for speed in speeds:
        case = copy.deepcopy(design_body)
        case["name"] = f"stall {speed:.2f} m/s"
        case["uav"]["stall_speed_m_s"] = speed
        cases.append(case)
    return cases


def wait_finished(client, location: str, timeout_s: float = 120.0) -> tuple[dict, list[int]]:
    """Poll until every item is finished; returns the last document and every `done` seen."""
    seen = []
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        body = client.get(location).json()
        seen.append(body["done"])
        if body["done"] == body["total"]:
            return body, seen
        # Not faster: each poll holds the in-process solver thread's interpreter for ~9 ms (a 252-item sweep).
        time.sleep(0.05)
    raise TimeoutError(f"batch {location} not finished: {body}")


def batch_count(client) -> int:
    with client.app.state.sessions() as session, session.begin():
        return session.scalar(select(func.count()).select_from(Batch))


def test_batch_of_50_completes_with_progress_visible(client, design_body):
    design_body["search"]["alternatives"] = 5
    cases = stall_sweep(design_body, [14.0 + 0.2 * i for i in range(50)])
    response = client.post(URL, json={"name": "sweep", "cases": cases})
    assert response.status_code == 202, response.text
    accepted = response.json()
    assert accepted["status"] == "queued" and accepted["total"] == 50 and accepted["done"] == 0
    location = response.headers["location"]
    assert location == f"{URL}/{accepted['id']}"

    final, seen = wait_finished(client, location)
    assert seen == sorted(seen), "done never goes back"
    assert any(0 < done < 50 for done in seen), f"no progress seen between 0 and 50: {sorted(set(seen))}"
    assert final["status"] == "succeeded" and final["succeeded"] == 50
    assert [item["position"] for item in final["items"]] == list(range(50))
    statuses = Counter(item["design_status"] for item in final["items"])
    assert set(statuses) <= {"optimal", "infeasible"}
    # Each item's design is a stored case like any other, with the batch's request in it.
    item = final["items"][7]
    design = client.get(f"/api/v1/designs/{item['design_id']}").json()
    assert design["request"]["uav"]["stall_speed_m_s"] == pytest.approx(15.4)


def test_infeasible_cases_are_answers(client, design_body):
    response = client.post(URL, json={"cases": stall_sweep(design_body, [18.7, 60.0])})
    final, _ = wait_finished(client, response.headers["location"])
    assert final["status"] == "succeeded"
    assert [item["design_status"] for item in final["items"]] == ["optimal", "infeasible"]


def test_every_case_is_validated_before_any_is_queued(client, design_body):
    cases = stall_sweep(design_body, [18.7, 19.0, 20.0])
    cases[1]["rail"]["elevation_deg"] = 90
    cases[2]["search"]["cord_ids"] = ["no-such-cord"]
    before = batch_count(client)
    document = assert_problem(client.post(URL, json={"cases": cases}), 422)
    assert error_fields(document) == {"cases.1.rail.elevation_deg"}
    cases[1]["rail"]["elevation_deg"] = 15
    document = assert_problem(client.post(URL, json={"cases": cases}), 422)
    assert error_fields(document) == {"cases.2.search.cord_ids.0"}
    assert batch_count(client) == before


def test_batch_size_limit(client, design_body, settings):
    cases = stall_sweep(design_body, [18.7] * (settings.max_batch_cases + 1))
    document = assert_problem(client.post(URL, json={"cases": cases}), 422)
    assert document["errors"][0]["field"] == "cases"
    assert document["errors"][0]["limit"] == {"max_length": settings.max_batch_cases}
    assert_problem(client.post(URL, json={"cases": []}), 422)


def pool_jobs(client, monkeypatch) -> list[tuple]:
    """Each job the app's solver pool is given from now on, as (function, whether the reserve may take it)."""
    pool, jobs = client.app.state.pool, []
    run = pool.run

    async def recorded(fn, *args, **kwargs):
        jobs.append((fn, kwargs.get("reserve", True)))
        return await run(fn, *args, **kwargs)

    monkeypatch.setattr(pool, "run", recorded)
    return jobs


def test_a_batch_is_validated_in_the_solver_pool_never_on_the_reserve(client, design_body, monkeypatch):
    from app.services import batches

    jobs = pool_jobs(client, monkeypatch)
    assert client.post(URL, json={"cases": stall_sweep(design_body, [18.7])}).status_code == 202
    assert_problem(client.post(URL, json={"cases": [{"uav": {}}]}), 422)
    assert [job for job in jobs if job[0] is batches.accept] == [(batches.accept, False)] * 2


@pytest.mark.parametrize("content, media_type", [(b"[1, 2]", "application/json"), (b'"a batch"', "application/json"),
                                                 (b"null", "application/json"),
                                                 (b"cases", "text/plain"), (b"", "application/json"),
                                                 (b"{}", None)])   # no media type: not read as JSON
def test_a_body_that_is_no_batch_is_refused_as_a_body_validated_by_the_route(client, content, media_type):
    """The batch's body is validated in a worker, a design's by FastAPI in its route: the same refusals."""
    headers = {"content-type": media_type} if media_type else {}
    batch = assert_problem(client.post(URL, content=content, headers=headers), 422)
    design = assert_problem(client.post("/api/v1/designs", content=content, headers=headers), 422)
    batch.pop("instance"), design.pop("instance")
    if media_type == "application/json" and content:     # a JSON value where an object belongs: the models' names
        design["detail"] = design["detail"].replace("DesignRequest", "BatchRequest")
        for error in design["errors"]:
            error["reason"] = error["reason"].replace("DesignRequest", "BatchRequest")
    assert batch == design


def test_unknown_batch_is_404(client):
    assert_problem(client.get(f"{URL}/nope"), 404)


@pytest.mark.parametrize(("counts", "status"), [
    ({"queued": 3}, "queued"),
    ({"queued": 2, "running": 1}, "running"),
    ({"queued": 1, "succeeded": 2}, "running"),
    ({"succeeded": 3}, "succeeded"),
    ({"failed": 3}, "failed"),
    ({"succeeded": 2, "failed": 1}, "partial"),
])
def test_batch_status(counts, status):
    assert status_of(Counter(counts), 3) == status
