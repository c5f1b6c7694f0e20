"""Every error is an application/problem+json document: 404, 405, 413, strict JSON, 500."""

from __future__ import annotations

import json

import pytest
from fastapi.testclient import TestClient

from app.main import create_app
from tests.app.helpers import assert_problem, make_settings, sqlite_url


def test_unknown_route_is_a_404_problem(client):
    document = assert_problem(client.get("/api/v1/nothing-here"), 404)
    assert document["instance"] == "/api/v1/nothing-here"


def test_method_not_allowed(client):
    response = client.put("/api/v1/designs")
    document = assert_problem(response, 405)
    assert "PUT" in document["detail"]
    assert set(response.headers["allow"].replace(" ", "").split(",")) == {"GET", "HEAD", "POST"}


@pytest.mark.parametrize("document", [
    b'{"uav": {"mass_kg": NaN}}',
    b'{"uav": {"mass_kg": Infinity}}',
    b'{"uav": {"mass_kg": -Infinity}}',
    b'{"uav": {"mass_kg": 1e400}}',
])
def test_non_finite_numbers_are_refused(client, document):
    response = client.post("/api/v1/simulations", content=document, headers={"content-type": "application/json"})
    problem = assert_problem(response, 422)
    assert problem["errors"][0]["type"] == "json_invalid"
    assert "finite" in problem["errors"][0]["reason"]


def test_malformed_json_is_a_422_problem(client):
    response = client.post("/api/v1/designs", content=b'{"uav": ', headers={"content-type": "application/json"})
    assert assert_problem(response, 422)["errors"][0]["field"] == "body"


def test_body_over_the_limit_is_413(client, settings):
    too_big = b"[" + b" " * settings.max_body_bytes + b"]"
    document = assert_problem(client.post("/api/v1/designs", content=too_big,
                                          headers={"content-type": "application/json"}), 413)
    assert document["limit_bytes"] == settings.max_body_bytes


def test_streamed_body_over_the_limit_is_413(client, settings):
    def chunks():
        for _ in range(settings.max_body_bytes // 65536 + 2):
            yield b" " * 65536

    response = client.post("/api/v1/simulations", content=chunks(), headers={"content-type": "application/json"})
    assert_problem(response, 413)


def test_limits_and_gravity_are_documented_in_openapi(client, settings):
    schema = client.get("/openapi.json").json()
    description = schema["info"]["description"]
    assert str(settings.max_body_bytes) in description and str(settings.max_batch_cases) in description
    assert "9.81 m/s²" in description
    example = schema["components"]["schemas"]["DesignRequest"]["examples"][0]
    assert example["search"]["cord_ids"] == ["sandow-18"] and example["uav"]["stall_speed_m_s"] == 18.7
    elevation = schema["components"]["schemas"]["RailGeometry"]["properties"]["elevation_deg"]
    assert elevation["maximum"] == 45 and elevation["x-unit"] == "deg" and "[deg]" in elevation["description"]


def test_unhandled_errors_are_a_500_problem_without_traceback(tmp_path, caplog):
    app = create_app(make_settings(sqlite_url(tmp_path / "boom.sqlite3"), warm_up_solver=False))

    @app.get("/boom")
    def boom():
        raise RuntimeError("secret internals")

    with TestClient(app, raise_server_exceptions=False) as client:
        response = client.get("/boom")
    document = assert_problem(response, 500)
    assert "secret" not in json.dumps(document) and "Traceback" not in response.text
    assert any("secret internals" in (r.exc_text or "") or r.exc_info for r in caplog.records)


def test_a_problem_is_whole_across_a_pickle():
    """As a problem raised in a solver worker reaches the server (a batch refused there)."""
    import pickle

    from app.core.errors import Problem

    raised = Problem(422, "2 problem(s)", slug="validation-error", title="The request is not valid",
                     errors=[{"field": "cases.0.uav.mass_kg", "reason": "too small"}], headers={"Retry-After": "1"},
                     reason="invalid_input")
    received = pickle.loads(pickle.dumps(raised))
    assert type(received) is Problem
    assert received.document("/api/v1/batches") == raised.document("/api/v1/batches")
    assert (received.status, received.headers, str(received)) == (422, {"Retry-After": "1"}, "2 problem(s)")
