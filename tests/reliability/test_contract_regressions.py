"""What the contract fuzzing found, pinned down: each case fixed in the app, checked directly."""

from __future__ import annotations

import copy
import math

import pytest
from fastapi.testclient import TestClient

from app.main import create_app
from app.schemas.examples import DESIGN_EXAMPLE, SIMULATION_EXAMPLE
from tests.app.helpers import assert_problem, make_settings, sqlite_url


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    url = sqlite_url(tmp_path_factory.mktemp("regressions") / "regressions.sqlite3")
    with TestClient(create_app(make_settings(url, warm_up_solver=False))) as test_client:
        yield test_client


@pytest.mark.parametrize(("block", "field", "value"), [
    ("configuration", "include_cord_mass", 0),         # a boolean is true or false, not 0/1 ...
    ("configuration", "include_cord_mass", "yes"),     # ... nor "yes"
    ("configuration", "roller_displacement_m", False),  # a number is not a boolean ...
    ("uav", "mass_kg", "65"),                          # ... nor a string
    ("configuration", "count", "4"),
])
def test_lax_conversions_are_refused_at_the_field(client, block, field, value):
    body = copy.deepcopy(SIMULATION_EXAMPLE)
    body[block][field] = value
    problem = assert_problem(client.post("/api/v1/simulations", json=body), 422)
    assert [e["field"] for e in problem["errors"]] == [f"{block}.{field}"]


def test_a_number_list_refuses_strings_at_the_element(client):
    body = copy.deepcopy(SIMULATION_EXAMPLE)
    body["configuration"]["cord"] = {"kind": "points", "elongation": [0.2, "0.5", 0.8], "force_n": [420, 650, 880]}
    problem = assert_problem(client.post("/api/v1/simulations", json=body), 422)
    assert "configuration.cord.points.elongation.1" in {e["field"] for e in problem["errors"]}


def test_a_body_that_is_not_utf8_is_a_422_problem(client):
    response = client.post("/api/v1/cords", content=b"\xff\xfe{}", headers={"content-type": "application/json"})
    problem = assert_problem(response, 422)
    assert problem["errors"][0]["type"] == "json_invalid" and "UTF-8" in problem["detail"]


def test_every_error_response_is_documented_as_a_problem_document(client):
    schema = client.get("/openapi.json").json()
    for path, operations in schema["paths"].items():
        for method, operation in operations.items():
            for status, response in operation["responses"].items():
                if status.startswith(("4", "5")) and response.get("content"):
                    assert set(response["content"]) == {"application/problem+json"}, (method, path, status)
                    assert response["content"]["application/problem+json"]["schema"] == {
                        "$ref": "#/components/schemas/ProblemDocument"}, (method, path, status)
    response = client.get("/api/v1/designs", params={"offset": -1})
    assert_problem(response, 422)


def test_a_diagnosis_has_only_finite_figures(client):
    body = copy.deepcopy(DESIGN_EXAMPLE)
    body["requirements"]["max_acceleration_g"] = 5e-324       # the stroke it needs overflows to infinity
    response = client.post("/api/v1/designs", json=body)
    assert response.status_code == 201, response.text
    diagnosis = response.json()["diagnosis"]
    assert diagnosis["binding"] and diagnosis["message"]
    assert all(isinstance(v, (int, float)) and math.isfinite(v) for v in diagnosis["quantities"].values())
