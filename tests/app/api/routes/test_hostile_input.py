"""Regressions of what a hostile client found: each answer is the documented problem (or the resource), never a
500, a 400 ``about:blank``, a stored nonsense case or a link to nothing."""

from __future__ import annotations

import copy
import json

import pytest

from app.schemas.examples import DESIGN_EXAMPLE
from app.schemas.inputs import MIN_UAV_MASS_KG
from tests.app.helpers import assert_problem, error_fields

JSON = {"content-type": "application/json"}


def design(**changes) -> dict:
    body = copy.deepcopy(DESIGN_EXAMPLE)
    body["search"]["alternatives"] = 0
    for path, value in changes.items():
        block, field = path.split("__")
        body[block][field] = value
    return body


@pytest.mark.parametrize("raw", [
    b'{"name": "\\ud800"}',                                   # the hostile client's body: 500 before
    b'{"name": "ok", "uav": {"mass_kg": "\\udfff"}}',         # a lone low surrogate, where a number belongs
    b'{"\\ud83d": 1}',                                        # in a key
])
@pytest.mark.parametrize("url", ["/api/v1/designs", "/api/v1/simulations", "/api/v1/batches", "/api/v1/cords"])
def test_a_lone_surrogate_is_a_422_problem(client, raw, url):
    document = assert_problem(client.post(url, content=raw, headers=JSON), 422)
    assert document["errors"][0]["type"] == "json_invalid" and "surrogate" in document["detail"]


def test_a_paired_surrogate_escape_is_ordinary_text(client):
    body = design()
    body["name"] = "NAME"
    raw = json.dumps(body).replace('"NAME"', '"\\ud83d\\ude80 launch"').encode()      # escaped U+1F680
    response = client.post("/api/v1/designs", content=raw, headers=JSON)
    assert response.status_code == 201, response.text
    assert response.json()["name"] == "\U0001F680 launch"


@pytest.mark.parametrize("depth", [10_000, 100_000])
def test_nesting_deeper_than_the_parser_follows_is_a_422_problem(client, depth):
    raw = b'{"name": ' + b"[" * depth + b"]" * depth + b"}"
    document = assert_problem(client.post("/api/v1/designs", content=raw, headers=JSON), 422)
    assert document["type"] == "/problems/validation-error" and "nest" in document["detail"]


def test_nesting_the_parser_follows_is_an_ordinary_422(client):
    raw = b'{"name": ' + b"[" * 900 + b"]" * 900 + b"}"
    document = assert_problem(client.post("/api/v1/designs", content=raw, headers=JSON), 422)
    assert "name" in error_fields(document)


def test_an_integer_of_5000_digits_is_a_422_problem(client):
    raw = b'{"name": "x", "uav": {"mass_kg": ' + b"7" * 5000 + b"}}"
    document = assert_problem(client.post("/api/v1/designs", content=raw, headers=JSON), 422)
    assert document["type"] == "/problems/validation-error" and "digits" in document["detail"]


@pytest.mark.parametrize("path", ["/health", "/api/v1/cords", "/api/v1/designs", "/", "/static/report.css"])
def test_head_answers_as_get_without_a_body(client, path):
    get = client.get(path)
    head = client.head(path)
    assert (head.status_code, get.status_code) == (200, 200)
    assert head.content == b""
    assert head.headers["content-type"] == get.headers["content-type"]


def test_head_on_a_missing_resource_is_the_get_status(client):
    assert client.head("/api/v1/designs/no-such-case").status_code == 404


def test_allow_names_the_methods_of_the_path_itself(client):
    robust = client.options("/api/v1/designs/robust")
    assert robust.status_code == 405
    assert set(robust.headers["allow"].split(", ")) == {"POST"}             # not DELETE / GET of /designs/{id}
    case = client.options("/api/v1/designs/some-id")
    assert set(case.headers["allow"].split(", ")) == {"GET", "HEAD", "DELETE"}


def test_an_infeasible_case_links_only_to_itself(client):
    body = design(uav__stall_speed_m_s=60)
    answer = client.post("/api/v1/designs", json=body).json()
    assert answer["status"] == "infeasible"
    links = {name: url for name, url in answer["links"].items() if url}
    assert links == {"self": f"/api/v1/designs/{answer['id']}"}
    assert client.get(links["self"]).json()["links"] == answer["links"]


def test_a_feasible_case_links_resolve(client):
    answer = client.post("/api/v1/designs", json=design()).json()
    assert answer["status"] == "optimal"
    for name in ("self", "trajectory", "plot"):
        assert client.get(answer["links"][name]).status_code == 200, name


@pytest.mark.parametrize("mass_kg", [5e-324, 1e-300, MIN_UAV_MASS_KG / 2])
def test_a_vanishing_uav_mass_is_refused_not_stored(client, mass_kg):
    before = client.get("/api/v1/designs", params={"limit": 1}).json()["total"]
    document = assert_problem(client.post("/api/v1/designs", json=design(uav__mass_kg=mass_kg)), 422)
    assert error_fields(document) == {"uav.mass_kg"}
    assert document["errors"][0]["limit"] == {"ge": MIN_UAV_MASS_KG}
    assert client.get("/api/v1/designs", params={"limit": 1}).json()["total"] == before


@pytest.mark.parametrize("tool", ["engine-out", "sensitivities"])
def test_a_query_parameters_error_names_the_query_parameter(client, tool):
    answer = client.post("/api/v1/designs", json=design()).json()
    document = assert_problem(client.get(f"/api/v1/designs/{answer['id']}/{tool}", params={"uav_mass_kg": 1e-300}),
                              422)
    assert [e["location"] for e in document["errors"]] == [["query", "uav_mass_kg"]]


def test_a_tools_solver_input_error_is_moved_to_the_query_parameter_that_set_it():
    """Values the query accepts but the solver refuses (none known today: the query's own bounds come first) name
    the parameter, not a body the GET has none of."""
    from app.api.routes.field import _in_query
    from app.core.errors import launch_problem

    problem = _in_query(launch_problem("invalid_input", "uav.mass_kg: must be > 0", {"field": "uav.mass_kg"}))
    assert [(e["location"], e["field"]) for e in problem.errors] == [(["query", "uav_mass_kg"], "uav_mass_kg")]
    other = _in_query(launch_problem("invalid_input", "rail.stroke_m: too short", {"field": "rail.stroke_m"}))
    assert other.errors[0]["location"] == ["body", "rail", "stroke_m"]       # from the stored case: left as it is


def test_a_denormal_rail_is_an_answer_not_a_500(client):
    # Found by the contract fuzzing: with a 5e-324 m stroke the diagnosis's vertex start had a Jacobian of NaNs, and
    # the certificate's condition number raised instead of leaving the candidate to IPOPT.
    body = {"cradle": {"friction_coefficient": 0.5343995522307631, "mass_kg": 854.9135581826629},
            "rail": {"stroke_m": 5e-324, "cord_path_length_m": 3.0153391940307153e-109,
                     "elevation_deg": 33.396984646996025},
            "scenarios": {"uav_mass_kg": [1.5, 1289.6321506810043, 0.99999, 828.8925064152913, 4924.542180911283,
                                          2317.934259186556, 5000.0, 1475.0537700070802]},
            "uav": {"mass_kg": 1.1, "stall_speed_m_s": 17.757}, "requirements": {}}
    response = client.post("/api/v1/designs/robust", json=body)
    assert response.status_code in (201, 422), response.text
