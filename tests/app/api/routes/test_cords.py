"""GET/POST /api/v1/cords."""

from __future__ import annotations

import copy
import json
import uuid

from fastapi.testclient import TestClient

from app.main import create_app
from app.schemas.examples import CORD_EXAMPLE
from tests.app.helpers import assert_problem, error_fields, make_settings, sqlite_url

URL = "/api/v1/cords"


def new_cord(**changes) -> dict:
    body = copy.deepcopy(CORD_EXAMPLE)
    body["id"] = f"acme-{uuid.uuid4().hex[:8]}"
    body.update(changes)
    return body


def test_catalogue_lists_the_builtin_cords(client):
    body = client.get(URL).json()
    ids = [cord["id"] for cord in body["items"]]
    assert "sandow-18" in ids and body["total"] == len(ids)
    assert all(cord["builtin"] for cord in body["items"] if cord["id"] == "sandow-18")


def test_one_cord_with_its_curve_and_sources(client):
    cord = client.get(f"{URL}/sandow-18").json()
    assert cord["elongation"] == [0.2, 0.5, 0.8]
    assert cord["force_n"] == [526.0, 820.0, 1114.0]
    assert cord["sources"]["force_n"]["status"] == "published"
    assert cord["builtin"] is True


def test_add_a_cord_then_use_it(client, simulation_body):
    body = new_cord()
    response = client.post(URL, json=body)
    assert response.status_code == 201, response.text
    assert response.headers["location"] == f"{URL}/{body['id']}"
    added = response.json()
    assert added["builtin"] is False
    assert added["sources"]["force_n"]["status"] == "user-supplied"   # no source given: said so
    assert client.get(f"{URL}/{body['id']}").json() == added
    assert body["id"] in [c["id"] for c in client.get(URL).json()["items"]]

    simulation_body["rail"]["roller_travel_m"] = 1.0
    simulation_body["configuration"].update(cord={"id": body["id"]}, cord_length_m=9.0, roller_displacement_m=0.7)
    assert client.post("/api/v1/simulations", json=simulation_body).status_code == 201


def test_ids_are_unique_against_builtin_and_stored_cords(client):
    document = assert_problem(client.post(URL, json=new_cord(id="sandow-18")), 409)
    assert "sandow-18" in document["detail"]
    body = new_cord()
    assert client.post(URL, json=body).status_code == 201
    assert_problem(client.post(URL, json=body), 409)


def test_invalid_cords_name_the_field(client):
    document = assert_problem(client.post(URL, json=new_cord(force_n=[650, 420, 880])), 422)
    assert error_fields(document) == {"force_n"}          # the catalogue's rule: force rises with strain
    document = assert_problem(client.post(URL, json=new_cord(diameter_mm=-3, id="Bad Id")), 422)
    assert error_fields(document) == {"diameter_mm", "id"}
    document = assert_problem(client.post(URL, json=new_cord(max_elongation=0.9)), 422)
    assert "max_elongation" in error_fields(document)     # above the data (curves are not extrapolated)


def test_unknown_cord_is_404(client):
    assert_problem(client.get(f"{URL}/no-such-cord"), 404)


def test_user_cord_file_from_catapult_user_cords(tmp_path, monkeypatch):
    entry = {"id": "yard-12", "name": "Yard 12 mm", "diameter_mm": 12.0,
             "loading": {"kind": "points", "strain": [0.2, 0.5, 0.8], "force_n": [230.0, 360.0, 490.0]},
             "sources": {"diameter_mm": {"status": "user-supplied", "source": "tape measure"},
                         "loading": {"status": "user-supplied", "source": "spring balance, 2024"}}}
    cord_file = tmp_path / "cords.json"
    cord_file.write_text(json.dumps([entry]))
    monkeypatch.setenv("CATAPULT_USER_CORDS", str(cord_file))
    settings = make_settings(sqlite_url(tmp_path / "cords.sqlite3"), warm_up_solver=False)
    assert settings.user_cords == str(cord_file)
    with TestClient(create_app(settings)) as client:
        cord = client.get(f"{URL}/yard-12").json()
        assert cord["builtin"] is False and cord["force_n"] == [230.0, 360.0, 490.0]
        assert str(cord_file) in cord["origin"]
        assert_problem(client.post(URL, json=new_cord(id="yard-12")), 409)
