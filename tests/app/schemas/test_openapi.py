"""The request schemas document themselves: every field has a description, every number a range."""

from __future__ import annotations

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
