"""search.objective pareto through the API: the pareto_front, its SVG; and the cord plot under the API."""

from __future__ import annotations

import pytest

from tests.app.helpers import assert_problem

URL = "/api/v1/designs"
OBJECTIVES = ("peak_acceleration_g", "cord_count", "cord_mass_kg", "stored_energy_j")


@pytest.fixture(scope="module")
def pareto_case(client):
    from app.schemas.examples import DESIGN_EXAMPLE

    body = {**DESIGN_EXAMPLE, "name": "paper rail, pareto",
            "search": {"cord_ids": ["sandow-18", "mil-c-5651-1-2in-derived"], "max_cords": 12, "objective": "pareto",
                       "allow_estimated_cords": True}}
    response = client.post(URL, json=body)
    assert response.status_code == 201, response.text
    return response.json()


def test_the_answer_has_a_front_of_verified_non_dominated_designs(client, pareto_case):
    case = pareto_case
    front = case["pareto_front"]
    assert case["status"] == "optimal" and case["objective"] == "pareto" and len(front) >= 2
    assert case["design"] == front[0]["design"]                       # the gentlest launch is the design
    sandow = client.get("/api/v1/cords/sandow-18").json()
    for member in front:
        d, perf, o = member["design"], member["performance"], member["objectives"]
        assert set(o) == set(OBJECTIVES)
        assert o["peak_acceleration_g"] == perf["peak_acceleration_g"] and o["cord_count"] == d["count"]
        assert all(m["margin"] >= -1e-4 * abs(m["limit"]) or m["unit"] == "-" for m in member["margins"])
        if d["cord_id"] == "sandow-18":
            # By hand for the paper's line F = 330 N + 980 N·ε: E = n·b·[330·Δε + 490·(ε0² − εL²)].
            e0, e1 = perf["start_elongation"], perf["end_elongation"]
            energy = d["count"] * d["cord_length_m"] * (330.0 * (e0 - e1) + 490.0 * (e0**2 - e1**2))
            assert o["stored_energy_j"] == pytest.approx(energy, rel=1e-6)
            assert o["cord_mass_kg"] == pytest.approx(d["count"] * d["cord_length_m"] * sandow["mass_kg_per_m"],
                                                      rel=1e-9)
    for a in front:
        for b in front:
            assert not (all(a["objectives"][k] <= b["objectives"][k] for k in OBJECTIVES)
                        and any(a["objectives"][k] < b["objectives"][k] for k in OBJECTIVES)), (a, b)
    peaks = [m["objectives"]["peak_acceleration_g"] for m in front]
    assert peaks == sorted(peaks)


def test_the_front_as_svg(client, pareto_case):
    response = client.get(pareto_case["links"]["pareto"])
    assert response.status_code == 200 and response.headers["content-type"] == "image/svg+xml"
    svg = response.text
    assert "stored energy [J]" in svg and "cord count [-]" in svg
    assert f"{len(pareto_case['pareto_front'])} non-dominated designs" in svg
    first = pareto_case["pareto_front"][0]
    assert f"{first['design']['count']} × {first['design']['cord_id']}" in svg


def test_a_single_objective_case_has_no_front(client, design_body):
    case = client.post(URL, json=design_body).json()
    assert case["pareto_front"] is None and case["links"].get("pareto") is None
    problem = assert_problem(client.get(f"{URL}/{case['id']}/pareto.svg"), 404)
    assert "search.objective pareto" in problem["detail"]


def test_the_cord_plot_is_served_by_the_api(client, design_body):
    case = client.post(URL, json=design_body).json()
    assert case["links"]["cord"] == f"{URL}/{case['id']}/cord.svg"
    response = client.get(case["links"]["cord"])
    assert response.status_code == 200 and response.headers["content-type"] == "image/svg+xml"
    page = client.get(f"/designs/{case['id']}/cord.svg")          # the page route draws the same plot (its ids
    assert page.status_code == 200 and abs(len(page.content) - len(response.content)) < 200   # are random)
    design_body["uav"]["stall_speed_m_s"] = 40.0                                     # out of the rail's reach
    infeasible = client.post(URL, json=design_body).json()
    assert infeasible["status"] == "infeasible" and infeasible["links"].get("cord") is None
    assert_problem(client.get(f"{URL}/{infeasible['id']}/cord.svg"), 404)
    assert_problem(client.get(f"{URL}/no-such-case/cord.svg"), 404)
