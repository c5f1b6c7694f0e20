"""POST /api/v1/designs with a requirements sheet: sized whole, answered as a compliance matrix, shown on the report."""

from __future__ import annotations

from tests.app.helpers import assert_problem

URL = "/api/v1/designs"
#: The Ø18 line (the paper's eq. 25) as a user cord with a stiffness coefficient (+0.2 %/K, inside natural
#: rubber's +1.7…3.4 % per 10 °C) and the cord-data mass estimate.
CORD = {"id": "o18-with-coefficient", "name": "Ø18 line with a temperature coefficient", "diameter_mm": 18,
        "elongation": [0.2, 0.5, 0.8], "force_n": [526, 820, 1114], "mass_kg_per_m": 0.29,
        "temperature_coefficient_per_k": 0.002, "reference_temperature_c": 20}
SHEET = {"launch_angle_range_deg": [5, 15], "take_off_mass_range_kg": [60, 80], "temperature_range_c": [-20, 40],
         "max_acceleration_g": 10, "max_envelope_length_m": 7.0, "front_overhang_m": 0.5, "rear_overhang_m": 1.0,
         "crew": 2, "winch_mechanical_advantage": 8, "max_winch_force_per_person_n": 450, "max_cord_mass_kg": 20}


def _body(design_body, **sheet):
    body = dict(design_body)
    body["rail"] = {**body["rail"], "roller_travel_m": 1.5}
    body["search"] = {**body["search"], "cord_ids": [CORD["id"]], "max_cords": 8}
    body["requirements_sheet"] = {**SHEET, **sheet}
    return body


def _ensure_cord(client):
    if client.get(f"/api/v1/cords/{CORD['id']}").status_code != 200:
        assert client.post("/api/v1/cords", json=CORD).status_code == 201


def test_a_sheet_is_sized_whole_and_answered_row_by_row(client, design_body):
    _ensure_cord(client)
    response = client.post(URL, json=_body(design_body))
    assert response.status_code == 201, response.text
    document = response.json()
    assert document["success"], document["message"]
    statuses = {row["requirement"]: row["status"] for row in document["compliance"]}
    assert statuses == dict.fromkeys(["final_launch_velocity", "launch_angle_range", "take_off_mass_range",
                                      "temperature_range", "max_envelope_length", "max_acceleration", "max_cord_mass",
                                      "max_winch_force_per_person"], "met")
    assert len(document["settings"]) == 8
    assert set(document["settings"][0]) == {"elevation_deg", "uav_mass_kg", "temperature_c", "roller_displacement_m",
                                            "exit_speed_m_s", "peak_acceleration_g"}
    performance = document["performance"]
    assert performance["peak_acceleration_g"] >= performance["release_acceleration_g"]
    assert performance["rear_carriage_load_n"] == 2 * performance["lock_tension_total_n"]
    # The report shows the matrix first.
    page = client.get(f"/designs/{document['id']}").text
    assert page.index('data-testid="compliance"') < page.index("Exit speed")


def test_an_unmeetable_sheet_says_which_row_and_by_how_much(client, design_body):
    _ensure_cord(client)
    document = client.post(URL, json=_body(design_body, max_envelope_length_m=6.0)).json()
    assert not document["success"] and document["status"] == "infeasible"
    row = next(r for r in document["compliance"] if r["requirement"] == "max_envelope_length")
    assert row["status"] == "not_met" and abs(row["margin"] + 0.5) < 1e-9
    assert "max_envelope_length by 0.5 m" in document["message"]
    assert document["diagnosis"]["binding"] == ["max_envelope_length"]


def test_a_reversed_range_is_a_422_naming_the_field(client, design_body):
    document = assert_problem(client.post(URL, json=_body(design_body, launch_angle_range_deg=[15, 5])), 422)
    assert "launch_angle_range_deg" in str(document)


def test_a_sheet_temperature_the_cord_cannot_take_is_a_422_naming_the_sheet_field(client, design_body):
    # A coefficient of +2 %/K about 20 °C takes the force to zero at 20 - 1/0.02 = -30 °C: a sheet reaching
    # -40 °C asks for a launch the cord cannot give, and the request said so in requirements_sheet.
    steep = {**CORD, "id": "o18-steep-coefficient", "temperature_coefficient_per_k": 0.02}
    if client.get(f"/api/v1/cords/{steep['id']}").status_code != 200:
        assert client.post("/api/v1/cords", json=steep).status_code == 201
    body = _body(design_body, temperature_range_c=[-40, 40])
    body["search"] = {**body["search"], "cord_ids": [steep["id"]]}
    document = assert_problem(client.post(URL, json=body), 422)
    assert document["details"]["field"] == "requirements_sheet.temperature_range_c", document
    [error] = document["errors"]
    assert error["field"] == "requirements_sheet.temperature_range_c"
    assert error["location"] == ["body", "requirements_sheet", "temperature_range_c"]
    assert document["detail"].startswith("requirements_sheet.temperature_range_c: ")
    assert "-40" in document["detail"] and "scenarios" not in str(document), document
