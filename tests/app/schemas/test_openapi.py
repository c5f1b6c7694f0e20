"""The request schemas document themselves: every field has a description, every number a range."""

from __future__ import annotations

import re
from collections.abc import Iterator
from typing import Any

import pytest

REQUEST_SCHEMAS = ("SimulationRequest", "DesignRequest", "BatchRequest", "CordCreate", "RobustDesignRequest")
BOUNDS = {"minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"}


def references(node: Any) -> Iterator[str]:
    if isinstance(node, dict):
        if "$ref" in node:
            yield node["$ref"].rsplit("/", 1)[-1]
        for value in node.values():
            yield from references(value)
    elif isinstance(node, list):
        for value in node:
            yield from references(value)


def reachable(components: dict, roots) -> set[str]:
    seen, todo = set(), list(roots)
    while todo:
        name = todo.pop()
        if name not in seen:
            seen.add(name)
            todo.extend(references(components[name]))
    return seen


def variants(prop: dict) -> list[dict]:
    options = prop.get("anyOf", [prop])
    return [option for option in options if option.get("type") != "null"]


def is_number(option: dict) -> bool:
    return option.get("type") in ("number", "integer") or option.get("items", {}).get("type") in ("number", "integer")


def is_bounded(option: dict) -> bool:
    return bool(BOUNDS & set(option)) or bool(BOUNDS & set(option.get("items", {})))


@pytest.fixture(scope="module")
def components(client) -> dict:
    return client.get("/openapi.json").json()["components"]["schemas"]


def test_every_request_field_is_described_and_every_number_bounded(components):
    problems = []
    for model in sorted(reachable(components, REQUEST_SCHEMAS)):
        for name, prop in components[model].get("properties", {}).items():
            if "description" not in prop and "$ref" not in prop and name != "kind":
                problems.append(f"{model}.{name}: no description")
            if any(is_number(v) and not is_bounded(v) for v in variants(prop)):
                problems.append(f"{model}.{name}: no range")
    assert problems == []


def test_units_are_in_the_schema(components):
    assert components["RailGeometry"]["properties"]["stroke_m"]["x-unit"] == "m"
    assert components["Requirements"]["properties"]["max_acceleration_g"]["x-unit"] == "g"


def test_paper_case_is_the_example(components):
    example = components["SimulationRequest"]["examples"][0]
    assert example["configuration"]["cord"] == {"kind": "linear", "force_at_zero_n": 330,
                                                "force_per_unit_strain_n": 979.2}
    assert example["rail"]["elevation_deg"] == pytest.approx(10.0268)


def test_operation_ids_are_the_route_names(client):
    """operationId = the route function's name: readable, unique, stable for generated clients."""
    paths = client.get("/openapi.json").json()["paths"]
    ids = [operation["operationId"] for operations in paths.values() for operation in operations.values()]
    assert len(ids) == len(set(ids))
    assert all(re.fullmatch(r"(get|list|create|add|delete|update|cancel|approve|revoke)_[a-z0-9_]+", i) for i in ids), ids
    assert paths["/api/v1/designs"]["post"]["operationId"] == "create_design"
    assert paths["/api/v1/designs/{design_id}/trajectory"]["get"]["operationId"] == "get_trajectory"


def test_text_bodies_are_declared_as_strings(client):
    paths = client.get("/openapi.json").json()["paths"]
    for path, media in (("/api/v1/designs/{design_id}/plot.svg", "image/svg+xml"),
                        ("/api/v1/designs/{design_id}/trajectory.csv", "text/csv"),
                        ("/api/v1/designs/{design_id}/trajectory", "text/csv"),
                        ("/api/v1/designs/{design_id}/setting-chart.csv", "text/csv")):
        assert paths[path]["get"]["responses"]["200"]["content"][media]["schema"] == {"type": "string"}, path


def test_null_only_where_a_value_can_be_absent(components):
    """Request members that may be left out are optional, not nullable; response members are always sent."""
    for model in sorted(reachable(components, REQUEST_SCHEMAS)):
        for name, prop in components[model].get("properties", {}).items():
            assert {"type": "null"} not in prop.get("anyOf", []), f"{model}.{name}"
    for model in ("DesignResponse", "BatchResponse", "SimulationResponse", "Trajectory"):
        schema = components[model]
        assert set(schema["required"]) == set(schema["properties"]), model
    problem = components["ProblemDocument"]
    assert set(problem["required"]) == {"type", "title", "status", "detail"}
    assert "anyOf" not in problem["properties"]["details"]


def test_stored_request_error_and_details_are_typed(components):
    assert components["DesignResponse"]["properties"]["request"]["$ref"].endswith("/DesignRequest")
    assert components["SimulationResponse"]["properties"]["request"]["$ref"].endswith("/SimulationRequest")
    error = components["BatchItem"]["properties"]["error"]["anyOf"]
    assert {"$ref": "#/components/schemas/ProblemDocument"} in error
    assert components["ProblemDocument"]["properties"]["details"]["$ref"].endswith("/LaunchDetails")


def test_explicit_null_for_an_optional_member_is_refused(client, design_body):
    design_body["search"]["cord_length_m"] = None
    response = client.post("/api/v1/designs", json=design_body)
    assert response.status_code == 422
    (error,) = response.json()["errors"]
    assert error["field"] == "search.cord_length_m" and error["type"] == "null_not_allowed"
