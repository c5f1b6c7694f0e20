"""POST/GET /api/v1/simulations."""

from __future__ import annotations

from numpy.testing import assert_allclose

from tests.app.helpers import assert_problem, error_fields

URL = "/api/v1/simulations"


def test_paper_real_cord_launch_over_http(client, simulation_body):
    """4 × Ø18 (330 N + 979.2 N per unit strain), 8 m, 0.175 rad: the brief's recomputed figures.

    The physics brief's table gives 21.848 m/s, 0.4116 s, 6.648 g, 3.083 g; rounded to 21.85, 0.412, 6.65,
    3.08 the last is 1.03e-3 off its own unrounded value, so the table's figures are the reference.
    """
    response = client.post(URL, json=simulation_body)
    assert response.status_code == 201, response.text
    body = response.json()
    performance = body["performance"]
    assert_allclose(performance["exit_speed_m_s"], 21.848, rtol=1e-3)
    assert_allclose(performance["launch_time_s"], 0.4116, rtol=1e-3)
    assert_allclose(performance["initial_acceleration_g"], 6.648, rtol=1e-3)
    assert_allclose(performance["final_acceleration_g"], 3.083, rtol=1e-3)
    assert_allclose(performance["peak_acceleration_g"], 6.648, rtol=1e-3)
    assert_allclose(performance["stored_energy_j"], 16392.0, rtol=1e-9)   # 4 × 4098 J (eq. 28)
    assert performance["energy"]["relative_residual"] < 1e-9
    assert performance["lift_off_before_rail_end"] is False
    # The paper's cords run 18.75 % … 81.25 %: outside the 20–80 % window, and the answer says so.
    assert any("working window" in w for w in body["warnings"])
    assert body["kind"] == "simulation"
    assert response.headers["location"] == f"{URL}/{body['id']}"
    assert client.get(response.headers["location"]).json() == body


def test_defaults_are_filled_in_the_stored_request(client, simulation_body):
    body = client.post(URL, json=simulation_body).json()
    assert body["request"]["environment"]["air_density_kg_m3"] == 1.225
    assert body["request"]["configuration"]["include_cord_mass"] is True


def test_catalogue_cord_by_id(client, simulation_body):
    # sandow-18's data span 20 … 80 %: 9 m cords with the roller 0.7 m back run 76.7 % → 21.1 %.
    simulation_body["rail"]["roller_travel_m"] = 1.0
    simulation_body["configuration"].update(cord={"id": "sandow-18"}, cord_length_m=9.0, roller_displacement_m=0.7)
    response = client.post(URL, json=simulation_body)
    assert response.status_code == 201, response.text
    body = response.json()
    assert body["cord_id"] == "sandow-18"
    # sandow-18 has a mass per metre: the cords' mass is carried, and the massless figure reported beside it.
    performance = body["performance"]
    assert performance["cord_mass_included"] is True
    assert performance["exit_speed_without_cord_mass_m_s"] > performance["exit_speed_m_s"]


def test_tabulated_inline_cord_and_linear_thrust(client, simulation_body):
    simulation_body["configuration"]["cord"] = {
        "kind": "points", "elongation": [0.15, 0.5, 0.85], "force_n": [480, 820, 1160], "mass_kg_per_m": 0.29}
    simulation_body["uav"]["thrust"] = {"kind": "linear", "static_thrust_n": 300, "zero_thrust_speed_m_s": 45}
    response = client.post(URL, json=simulation_body)
    assert response.status_code == 201, response.text
    assert response.json()["performance"]["energy"]["thrust_work_j"] > 0


def test_degrees_at_the_api(client, simulation_body):
    """10.0268° must give the 0.175 rad figures; 15° gives the brief's 15° row (21.661 m/s)."""
    simulation_body["rail"]["elevation_deg"] = 15
    performance = client.post(URL, json=simulation_body).json()["performance"]
    assert_allclose(performance["exit_speed_m_s"], 21.661, rtol=1e-4)


def test_cords_that_cannot_start_the_cradle_are_a_422_saying_by_how_much(client, simulation_body):
    del simulation_body["uav"]["thrust"]
    simulation_body["configuration"]["cord"] = {"kind": "linear", "force_at_zero_n": 5,
                                                "force_per_unit_strain_n": 10}
    document = assert_problem(client.post(URL, json=simulation_body), 422)
    assert document["reason"] == "cannot_start"
    assert document["details"]["net_force_n"] < 0
    assert "N" in document["detail"]


def test_elongation_past_the_limit_is_a_422(client, simulation_body):
    simulation_body["configuration"]["cord_length_m"] = 7.0      # start strain 107 %
    document = assert_problem(client.post(URL, json=simulation_body), 422)
    assert document["reason"] == "elongation_out_of_range"
    assert document["details"]["start_elongation"] > 1.0


def test_cradle_stopping_on_the_rail_is_a_422(client, simulation_body):
    del simulation_body["uav"]["thrust"]
    simulation_body["configuration"].update(
        cord={"kind": "linear", "force_at_zero_n": 0, "force_per_unit_strain_n": 900}, count=1)
    simulation_body["rail"].update(cord_path_length_m=13.0, elevation_deg=30)
    document = assert_problem(client.post(URL, json=simulation_body), 422)
    assert document["reason"] in {"stops_on_rail", "cannot_start"}


def test_validation_names_every_bad_field_and_its_limit(client, simulation_body):
    simulation_body["rail"]["elevation_deg"] = 60
    simulation_body["uav"]["mass_kg"] = -1
    simulation_body["configuration"]["count"] = 0
    document = assert_problem(client.post(URL, json=simulation_body), 422)
    assert error_fields(document) == {"rail.elevation_deg", "uav.mass_kg", "configuration.count"}
    elevation = next(e for e in document["errors"] if e["field"] == "rail.elevation_deg")
    assert elevation["limit"] == {"le": 45.0}
    assert elevation["location"] == ["body", "rail", "elevation_deg"]


def test_cross_field_rules_name_the_field(client, simulation_body):
    simulation_body["rail"]["cord_path_length_m"] = 4.0          # shorter than the 5 m stroke
    document = assert_problem(client.post(URL, json=simulation_body), 422)
    assert error_fields(document) == {"rail.cord_path_length_m"}

    simulation_body["rail"]["cord_path_length_m"] = 14.5
    simulation_body["configuration"]["roller_displacement_m"] = 0.5   # the rail's roller travel is 0
    document = assert_problem(client.post(URL, json=simulation_body), 422)
    assert error_fields(document) == {"configuration.roller_displacement_m"}


def test_unknown_fields_and_cords_are_refused(client, simulation_body):
    simulation_body["rail"]["elevation_rad"] = 0.175
    assert "rail.elevation_rad" in error_fields(assert_problem(client.post(URL, json=simulation_body), 422))

    del simulation_body["rail"]["elevation_rad"]
    simulation_body["configuration"]["cord"] = {"id": "no-such-cord"}
    document = assert_problem(client.post(URL, json=simulation_body), 422)
    assert error_fields(document) == {"configuration.cord.id"}
    assert "sandow-18" in document["detail"]                     # the known ids are listed


def test_bad_cord_tables_are_refused(client, simulation_body):
    simulation_body["configuration"]["cord"] = {"kind": "points", "elongation": [0.2, 0.5, 0.4],
                                                "force_n": [1, 2, 3]}
    assert error_fields(assert_problem(client.post(URL, json=simulation_body), 422)) == {
        "configuration.cord.points.elongation"}
    simulation_body["configuration"]["cord"] = {"kind": "springy"}
    assert error_fields(assert_problem(client.post(URL, json=simulation_body), 422)) == {"configuration.cord"}


def test_unknown_simulation_is_404(client):
    assert_problem(client.get(f"{URL}/00000000-0000-0000-0000-000000000000"), 404)
