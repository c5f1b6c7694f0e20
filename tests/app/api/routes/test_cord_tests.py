"""POST/GET /api/v1/cord-tests, data quality on cords, and estimated cords kept out of designs unless asked."""

from __future__ import annotations

import copy
import uuid

import numpy as np
import pytest

from app.services import cord_tests
from catalog.quality import ESTIMATE_FORCE_BAND, TYPICAL_HYSTERESIS_LOSS
from tests.app.helpers import assert_problem, assert_read_again_without_drawing
from tests.catalog import tensile_data as data

GAUGE_M = 0.5


def _form(cord_id: str, temperature_c: float = 20.0, **extra: str) -> dict[str, str]:
    return {"cord.id": cord_id, "cord.name": f"Tested cord {cord_id}", "cord.diameter_mm": "16",
            "specimen.gauge_length_m": str(GAUGE_M), "specimen.temperature_c": str(temperature_c),
            "specimen.mass_kg": "0.046", "specimen.length_m": "0.2", **extra}


def _upload(client, cord_id: str, text: str, temperature_c: float = 20.0, **extra: str):
    return client.post("/api/v1/cord-tests", data=_form(cord_id, temperature_c, **extra),
                       files={"file": ("test.csv", text.encode(), "text/csv")})


def _new_id() -> str:
    return f"tested-{uuid.uuid4().hex[:10]}"


@pytest.fixture(scope="module")
def tested(client):
    """A CSV upload of the generated test (extension in mm, cycle and direction inferred)."""
    cord_id = _new_id()
    response = _upload(client, cord_id, data.csv_text(data.samples(), GAUGE_M))
    assert response.status_code == 201, response.text
    return response


def test_upload_answers_the_entry_and_the_fit(client, tested):
    body = tested.json()
    assert tested.headers["location"] == f"/api/v1/cord-tests/{body['id']}"
    cord = body["cord"]
    assert cord == client.get(f"/api/v1/cords/{body['cord_id']}").json()
    assert cord["data_quality"] == "measured" and cord["force_uncertainty"] is None
    assert cord["sources"]["force_n"]["status"] == "measured"
    assert body["id"] in cord["sources"]["force_n"]["source"]
    for key in ("elongation", "force_n", "unloading_elongation", "unloading_force_n"):
        assert len(cord[key]) == 9
    assert cord["mass_kg_per_m"] == pytest.approx(0.23)
    # The entry's curve against the generating one, at its knots (tolerance as in tests/catalog/test_tensile.py).
    assert np.max(np.abs(np.array(cord["force_n"]) - data.loading_n(np.array(cord["elongation"])))) < 4.0
    assert np.max(np.abs(np.array(cord["unloading_force_n"]) - data.unloading_n(np.array(cord["elongation"])))) < 4.0
    fit = body["fit"]
    assert fit["cycles_used"] == [2, 3, 4, 5]
    assert fit["hysteresis_loss"] == pytest.approx(data.true_hysteresis_loss(), abs=0.003)
    assert fit["cycle_scatter_n"] == pytest.approx(data.true_cycle_scatter_n(), rel=0.15)
    assert 4.0 < fit["loading_rms_n"] < 7.0 and 4.0 < fit["unloading_rms_n"] < 7.0


def test_the_raw_test_and_its_plot_are_kept(client, tested):
    body = tested.json()
    again = client.get(body["links"]["self"])
    assert again.status_code == 200
    assert again.json()["fit"] == body["fit"]
    assert len(again.json()["request"]["samples"]) == len(data.samples())
    plot = client.get(body["links"]["plot"])
    assert plot.status_code == 200 and plot.headers["content-type"].startswith("image/svg+xml")
    assert b"<svg" in plot.content and b"unloading fit" in plot.content
    assert client.get(f"/api/v1/cord-tests/{uuid.uuid4()}").status_code == 404


def test_the_plot_is_drawn_once(client, tested, monkeypatch):
    assert_read_again_without_drawing(client, tested.json()["links"]["plot"], monkeypatch, cord_tests, "plot_svg")


def test_json_body_with_strain_samples(client):
    cord_id = _new_id()
    body = {"cord": {"id": cord_id, "name": "JSON-tested cord", "diameter_mm": 16.0},
            "specimen": {"gauge_length_m": GAUGE_M, "temperature_c": 20.0},
            "samples": data.samples(cycles=3, with_columns=True), "discard_first_cycle": False}
    response = client.post("/api/v1/cord-tests", json=body)
    assert response.status_code == 201, response.text
    assert response.json()["fit"]["cycles_used"] == [1, 2, 3]
    assert response.json()["cord"]["mass_kg_per_m"] is None


def test_a_second_temperature_gives_the_temperature_coefficient(client):
    cord_id = _new_id()
    assert _upload(client, cord_id, data.csv_text(data.samples(), GAUGE_M)).status_code == 201
    cold = _upload(client, cord_id, data.csv_text(data.samples(temperature_c=0.0, seed=7), GAUGE_M), 0.0)
    assert cold.status_code == 201, cold.text
    cord = cold.json()["cord"]
    assert cord["temperature_coefficient_per_k"] == pytest.approx(data.TRUE_COEFFICIENT_PER_K, abs=3e-4)
    assert cord["reference_temperature_c"] == 20.0
    assert cord["sources"]["temperature_coefficient_per_k"]["status"] == "measured"
    assert cold.json()["temperature_fit"]["temperatures_c"] == [20.0, 0.0]


def _bad(client, text: str) -> dict:
    document = assert_problem(_upload(client, _new_id(), text), 422)
    return document["errors"][0]


def test_bad_files_name_the_row_or_column(client):
    good = data.csv_text(data.samples(cycles=3), GAUGE_M).splitlines()

    lines = ["extension_mm,force_n,cycle,direction"]
    lines += [f"{r['strain'] * GAUGE_M * 1000:.5f},{r['force_n']:.4f},{r['cycle']},{r['direction']}"
              for r in data.samples(cycles=3, with_columns=True)]
    lines[30] = lines[28]                              # extension steps back within loading of cycle 1
    error = _bad(client, "\n".join(lines))
    assert (error["row"], error["column"]) == (30, "extension_mm")

    error = _bad(client, data.csv_text(data.samples(cycles=2, points=6), GAUGE_M))   # too few points
    assert error["column"] == "force_n" and "at least" in error["reason"]

    lines = list(good)
    lines[10] = lines[10].split(",")[0] + ",-12.5"
    error = _bad(client, "\n".join(lines))
    assert (error["row"], error["column"]) == (10, "force_n") and "negative" in error["reason"]

    lines = list(good)
    lines[11] = lines[11].split(",")[0] + ",NaN"
    assert (_bad(client, "\n".join(lines))["row"], _bad(client, "\n".join(lines))["column"]) == (11, "force_n")

    metres = ["extension_mm,force_n"] + [f"{r['strain'] * GAUGE_M:.6f},{r['force_n']:.3f}" for r in data.samples()]
    error = _bad(client, "\n".join(metres))            # extension in m under an mm header
    assert error["column"] == "extension_mm" and "gauge length" in error["reason"]

    lines = list(good)
    lines[0] = "extension_mm,force_n,temperature"
    lines[1:] = [line + ",20" for line in lines[1:]]
    assert _bad(client, "\n".join(lines))["column"] == "temperature"


def test_ids_of_other_entries_are_not_taken_over(client):
    response = _upload(client, "sandow-18", data.csv_text(data.samples(), GAUGE_M))
    assert_problem(response, 409)


def test_every_cord_states_its_data_quality(client):
    items = client.get("/api/v1/cords").json()["items"]
    builtin = {c["id"]: c for c in items if c["builtin"]}
    assert {c["data_quality"] for c in builtin.values()} == {"published", "estimated"}
    assert [i for i, c in builtin.items() if c["data_quality"] == "published"] == ["sandow-18"]
    for cord in builtin.values():
        if cord["data_quality"] == "estimated":
            assert (cord["force_uncertainty"]["low_factor"], cord["force_uncertainty"]["high_factor"]) == \
                ESTIMATE_FORCE_BAND


# -- designs -----------------------------------------------------------------------------------------------
def test_round_trip_upload_design_report(client, tested, design_body):
    cord_id = tested.json()["cord_id"]
    design_body["search"]["cord_ids"] = [cord_id]
    response = client.post("/api/v1/designs", json=design_body)
    assert response.status_code == 201, response.text
    body = response.json()
    assert body["success"] and body["design"]["cord_id"] == cord_id
    quality = [a for a in body["assumptions"] if a["field"] == "data_quality"]
    assert quality == [{"cord_id": cord_id, "field": "data_quality",
                        "text": f"measured curve: {tested.json()['cord']['sources']['force_n']['source']}"}]
    assert body["data_checks"] is None                 # measured, with its unloading branch: nothing to re-check
    page = client.get(f"/designs/{body['id']}")
    assert page.status_code == 200
    assert "measured curve" in page.text and tested.json()["id"] in page.text


def test_default_search_leaves_estimated_cords_out(client, design_body):
    design_body["search"].pop("cord_ids")
    response = client.post("/api/v1/designs", json=design_body)
    assert response.status_code == 201, response.text
    body = response.json()
    catalog = {c["id"]: c for c in client.get("/api/v1/cords").json()["items"]}
    searched = body["request"]["search"]["cord_ids"]
    assert all(catalog[i]["data_quality"] != "estimated" for i in searched)
    assert [i for i in searched if catalog[i]["builtin"]] == ["sandow-18"]
    assert body["success"]


def test_paper_case_answers_from_sandow_18_alone(client, design_body):
    design_body["search"]["cord_ids"] = ["sandow-18"]
    body = client.post("/api/v1/designs", json=design_body).json()
    assert body["design"]["cord_id"] == "sandow-18"
    texts = {a["field"]: a["text"] for a in body["assumptions"]}
    assert texts["data_quality"].startswith("published curve")
    assert "Assumption 13" in texts["unloading"]       # Ø18: hysteresis neglected, as the paper does
    assert "estimated mass per metre" in texts["mass_kg_per_m"]


def test_an_estimated_cord_needs_the_flag(client, design_body):
    design_body["search"]["cord_ids"] = ["sandow-18", "shock-cord-20mm-derived"]
    document = assert_problem(client.post("/api/v1/designs", json=design_body), 422)
    assert document["errors"][0]["field"] == "search.cord_ids.1"
    assert "allow_estimated_cords" in document["errors"][0]["reason"]


def test_with_the_flag_an_estimated_cord_is_rechecked_across_its_band(client, design_body):
    design_body["search"]["cord_ids"] = ["shock-cord-20mm-derived"]
    design_body["search"]["allow_estimated_cords"] = True
    response = client.post("/api/v1/designs", json=design_body)
    assert response.status_code == 201, response.text
    body = response.json()
    assert body["success"]
    design, checks = body["design"], body["data_checks"]
    band = checks["force_band"]
    assert (band["low_factor"], band["high_factor"]) == ESTIMATE_FORCE_BAND
    # Independent hand check of the direction: the design just meets the speed at × 1, so at × 0.51 it cannot.
    assert band["low"]["meets_speed"] is False and band["meets_limits"] is False
    assert band["high"]["peak_acceleration_g"] > body["performance"]["peak_acceleration_g"]
    assert band["message"] in body["warnings"]
    # Ø20 without an unloading branch: sized on loading × (1 − h), acceleration re-checked on the loading branch.
    loading = checks["loading_branch"]
    assert loading["peak_acceleration_g"] > body["performance"]["peak_acceleration_g"]
    fields = {a["field"] for a in body["assumptions"]}
    assert {"data_quality", "unloading", "mass_kg_per_m"} <= fields
    assert f"(1 − {TYPICAL_HYSTERESIS_LOSS:g})" in next(a["text"] for a in body["assumptions"]
                                                       if a["field"] == "unloading")

    # The low end re-simulated through the simulation endpoint: the 20 mm loading points × (1 − h), derated.
    cord = client.get("/api/v1/cords/shock-cord-20mm-derived").json()
    simulation = copy.deepcopy(design_body)
    for key in ("search", "requirements", "name"):
        simulation.pop(key, None)
    simulation["uav"].pop("stall_speed_m_s")
    simulation["configuration"] = {
        "cord": {"kind": "points", "elongation": cord["elongation"],
                 "force_n": [f * (1 - TYPICAL_HYSTERESIS_LOSS) for f in cord["force_n"]],
                 "mass_kg_per_m": cord["mass_kg_per_m"]},
        "count": design["count"], "cord_length_m": design["cord_length_m"],
        "roller_displacement_m": design["roller_displacement_m"], "derating": band["low_factor"]}
    simulated = client.post("/api/v1/simulations", json=simulation)
    if simulated.status_code == 201:
        assert simulated.json()["performance"]["exit_speed_m_s"] == pytest.approx(band["low"]["exit_speed_m_s"],
                                                                                    rel=1e-6)
    else:                                              # too weak to start: the band check says it cannot launch
        assert band["low"]["exit_speed_m_s"] is None
    page = client.get(f"/designs/{body['id']}")
    assert 'data-check="force_band"' in page.text and "does NOT meet it" in page.text


def test_simulations_list_their_assumptions(client, simulation_body):
    response = client.post("/api/v1/simulations", json=simulation_body)
    assert response.status_code == 201
    assumptions = response.json()["assumptions"]
    assert assumptions[0]["field"] == "data_quality" and assumptions[0]["cord_id"] == response.json()["cord_id"]


def test_the_whole_catalogue_with_the_flag_reports_the_band_of_an_estimate_it_picks(client, design_body):
    design_body["search"].pop("cord_ids")
    design_body["search"]["allow_estimated_cords"] = True
    body = client.post("/api/v1/designs", json=design_body).json()
    catalog = {c["id"]: c for c in client.get("/api/v1/cords").json()["items"]}
    searched = body["request"]["search"]["cord_ids"]
    assert "shock-cord-10mm-derived" in searched and "sandow-18" in searched
    chosen = catalog[body["design"]["cord_id"]]
    if chosen["data_quality"] == "estimated":
        assert body["data_checks"]["force_band"]["low_factor"] == ESTIMATE_FORCE_BAND[0]
    else:
        assert body["data_checks"] is None


def test_a_multipart_body_that_cannot_be_read_is_a_422_form_problem(client):
    boundary = "bf977679ac71b12b4d0543cf3033bc83"
    body = f"--{boundary}\r\n\u00d4--{boundary}--\r\n".encode()   # the contract fuzz's find: no part headers
    response = client.post("/api/v1/cord-tests", content=body,
                           headers={"Content-Type": f"multipart/form-data; boundary={boundary}"})
    assert response.status_code == 422, response.text
    assert response.headers["content-type"].startswith("application/problem+json")
    assert response.json()["errors"][0]["field"] == "file"
