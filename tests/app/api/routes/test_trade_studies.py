"""Trade studies over HTTP: a round trip with a score computed from a stored design, CSV, SVG, template, the
report page, and 422s naming the field. Totals are checked against sums written out in the test."""

from __future__ import annotations

import copy
import csv
import io
import xml.etree.ElementTree as ET

import pytest
from sqlalchemy import func, select

from app.models import TradeStudy
from app.schemas.examples import DESIGN_EXAMPLE
from app.api.routes import trade_studies as trade_study_routes
from tests.app.helpers import assert_problem, assert_read_again_without_drawing, error_fields

URL = "/api/v1/trade-studies"
MISSING = "00000000-0000-0000-0000-000000000000"
SPEED = "Final Launch Velocity"
MASS = "LD Mass"
SETUP = "Set Up Time < 15 minutes"
#: Speed steps [m/s] on a 0…10 scale: the paper's design needs 21.505 m/s (1.15 × 18.7).
SPEED_STEPS = [{"at_least": 24, "score": 10}, {"at_least": 21.505, "score": 7}, {"at_least": 18.7, "score": 3}]
#: Cord mass steps [kg], lower is better.
CORD_MASS_STEPS = [{"at_most": 5, "score": 9}, {"at_most": 15, "score": 6}, {"at_most": 30, "score": 2}]


def study_body(design_id: str) -> dict:
    return {
        "name": "three concepts",
        "scale": {"min": 0, "max": 10},
        "requirements": [{"name": SPEED, "weight": 5}, {"name": MASS, "weight": 3}, {"name": SETUP, "weight": 4}],
        "concepts": [
            {"name": "Pneumatic", "scores": {SPEED: 9, MASS: 4, SETUP: 5}},
            {"name": "Bungee cord", "scores": {SETUP: 8}},
            {"name": "RATO", "scores": {SPEED: 10, MASS: 7, SETUP: 3}},
        ],
        "computed": [
            {"concept": "Bungee cord", "requirement": SPEED, "design_id": design_id, "figure": "final_speed_m_s",
             "thresholds": copy.deepcopy(SPEED_STEPS)},
            {"concept": "Bungee cord", "requirement": MASS, "design_id": design_id, "figure": "cord_mass_kg",
             "thresholds": copy.deepcopy(CORD_MASS_STEPS)},
        ],
    }


def step_score(value: float, steps: list[dict]) -> float:
    """The first step met, written again for the test."""
    for step in steps:
        if ("at_least" in step and value >= step["at_least"]) or ("at_most" in step and value <= step["at_most"]):
            return step["score"]
    return 0.0


@pytest.fixture(scope="module")
def design(client) -> dict:
    body = copy.deepcopy(DESIGN_EXAMPLE)
    body["search"]["alternatives"] = 0
    response = client.post("/api/v1/designs", json=body)
    assert response.status_code == 201, response.text
    return response.json()


@pytest.fixture(scope="module")
def infeasible_design(client) -> dict:
    body = copy.deepcopy(DESIGN_EXAMPLE)
    body["search"].update({"alternatives": 0, "max_cords": 1})
    response = client.post("/api/v1/designs", json=body)
    assert response.status_code == 201 and response.json()["status"] == "infeasible", response.text
    return response.json()


@pytest.fixture(scope="module")
def study(client, design) -> dict:
    response = client.post(URL, json=study_body(design["id"]))
    assert response.status_code == 201, response.text
    assert response.headers["location"] == response.json()["links"]["self"]
    return response.json()


def test_round_trip_with_scores_computed_from_a_stored_design(client, design, study):
    stored = client.get(f"/api/v1/designs/{design['id']}").json()
    speed = stored["performance"]["exit_speed_m_s"]
    cord_mass = stored["performance"]["cords_mass_kg"]
    speed_score, mass_score = step_score(speed, SPEED_STEPS), step_score(cord_mass, CORD_MASS_STEPS)
    computed = {c["requirement"]: c for c in study["computed_scores"]}
    assert computed[SPEED]["value"] == speed and computed[SPEED]["score"] == speed_score
    assert computed[MASS]["value"] == cord_mass and computed[MASS]["score"] == mass_score
    assert computed[SPEED]["unit"] == "m/s" and computed[MASS]["unit"] == "kg"
    assert {c["design_id"] for c in study["computed_scores"]} == {design["id"]}

    expected = {"Pneumatic": 5 * 9 + 3 * 4 + 4 * 5,                               # 77
                "Bungee cord": 5 * speed_score + 3 * mass_score + 4 * 8,
                "RATO": 5 * 10 + 3 * 7 + 4 * 3}                                   # 83
    ranked = sorted(expected, key=lambda name: -expected[name])
    assert [t["concept"] for t in study["totals"]] == ranked
    assert {t["concept"]: t["score"] for t in study["totals"]} == pytest.approx(expected, rel=1e-15)
    assert study["max_score"] == (5 + 3 + 4) * 10
    assert [t["share"] for t in study["totals"]] == pytest.approx([expected[n] / 120 for n in ranked])
    assert study["scores"]["Bungee cord"] == {SPEED: speed_score, MASS: mass_score, SETUP: 8}

    again = client.get(study["links"]["self"])
    assert again.status_code == 200 and again.json() == study


def test_a_weight_change_past_the_margin_swaps_the_first_two_over_http(client, design, study):
    robustness = study["robustness"]
    first, second = study["totals"][0]["concept"], study["totals"][1]["concept"]
    assert (robustness["first"], robustness["second"]) == (first, second)
    for factor, swapped in ((1 + 1e-6, True), (1 - 1e-6, False)):
        body = study_body(design["id"])
        changed = next(r for r in body["requirements"] if r["name"] == robustness["requirement"])
        changed["weight"] += factor * robustness["swap_weight_change"]
        totals = {t["concept"]: t["score"] for t in client.post(URL, json=body).json()["totals"]}
        assert (totals[second] > totals[first]) is swapped
    drops = {d["requirement"]: d["ranking"] for d in robustness["drop_one"]}
    assert set(drops) == {SPEED, MASS, SETUP}


def test_the_chart_is_drawn_once(client, study, monkeypatch):
    assert_read_again_without_drawing(client, study["links"]["chart"], monkeypatch, trade_study_routes, "study_svg")


def test_csv_and_chart(client, study):
    response = client.get(study["links"]["csv"])
    assert response.status_code == 200 and response.headers["content-type"].startswith("text/csv")
    rows = list(csv.reader(io.StringIO(response.text)))
    order = [t["concept"] for t in study["totals"]]
    assert rows[0] == ["requirement", "weight", *order]
    assert [r[0] for r in rows[1:4]] == [SPEED, MASS, SETUP]
    total_row = next(r for r in rows if r and r[0] == "total")
    assert [float(x) for x in total_row[2:]] == [t["score"] for t in study["totals"]]

    svg = client.get(study["links"]["chart"])
    assert svg.status_code == 200 and svg.headers["content-type"] == "image/svg+xml"
    root = ET.fromstring(svg.content)
    assert root.tag.endswith("svg")
    text = svg.text
    for concept in order:
        assert concept in text


def test_the_report_page(client, study):
    page = client.get(study["links"]["report"])
    assert page.status_code == 200
    for t in study["totals"]:
        assert f'data-concept="{t["concept"]}"' in page.text
    assert study["links"]["chart"] in page.text
    assert "Scores computed from designs" in page.text and 'class="num computed"' in page.text
    assert client.get(f"/trade-studies/{MISSING}").status_code == 404


def test_template_is_table_1_with_blank_scores(client):
    template = client.get(f"{URL}/template").json()
    assert len(template["requirements"]) == 12
    assert [c["name"] for c in template["concepts"]] == ["Pneumatic", "Hydraulic", "Bungee cord", "Kinetic energy",
                                                         "RATO"]
    assert all(r["weight"] is None for r in template["requirements"])
    assert all(score is None for c in template["concepts"] for score in c["scores"].values())
    assert {t["concept"]: t["score"] for t in template["paper_totals"]} == {"Bungee cord": 326.8, "Pneumatic": 320,
                                                                            "RATO": 279}
    names = {r["name"] for r in template["requirements"]}
    assert {r["figure"] for r in template["requirements"] if r["figure"]} == {
        "final_speed_m_s", "take_off_mass_kg", "acceleration_g", "cord_mass_kg", "envelope_length_m"}
    assert all(set(c["scores"]) == names for c in template["concepts"])


def test_the_template_as_posted_names_the_first_blank(client):
    template = client.get(f"{URL}/template").json()
    body = {"scale": {"min": 0, "max": 10},
            "requirements": [{"name": r["name"], "weight": 1} for r in template["requirements"]],
            "concepts": [{"name": c["name"], "scores": c["scores"]} for c in template["concepts"]]}
    problem = assert_problem(client.post(URL, json=body), 422)
    assert error_fields(problem) == {f"concepts.0.scores.{template['requirements'][0]['name']}"}
    assert "missing score" in problem["errors"][0]["reason"]


def _mutated(design_id: str, change) -> dict:
    body = study_body(design_id)
    change(body)
    return body


@pytest.mark.parametrize("change, field", [
    (lambda b: b["concepts"][0]["scores"].update({MASS: 10.5}), f"concepts.0.scores.{MASS}"),
    (lambda b: b["concepts"][2]["scores"].pop(SETUP), f"concepts.2.scores.{SETUP}"),
    (lambda b: b["requirements"][1].update(weight=-1), "requirements.1.weight"),
    (lambda b: b["requirements"][2].update(name=MASS.upper()), "requirements.2.name"),
    (lambda b: b["concepts"][2].update(name="pneumatic"), "concepts.2.name"),
    (lambda b: b["computed"][0].update(design_id=MISSING), "computed.0.design_id"),
    (lambda b: b["computed"][1].update(figure="wing_span_m"), "computed.1.figure"),
    (lambda b: b["computed"][0].update(concept="Hydraulic"), "computed.0.concept"),
    (lambda b: b["computed"][0].update(requirement=SETUP), "computed.0.requirement"),
    (lambda b: b["computed"][1]["thresholds"][0].update(score=11), "computed.1.thresholds.0.score"),
    (lambda b: b["computed"][0]["thresholds"].reverse(), "computed.0.thresholds.1.at_least"),
    (lambda b: b["scale"].update(max=0), "scale.max"),
    (lambda b: b["scale"].update(min=-1), "scale.min"),
    (lambda b: b["scale"].update(min=10), "scale.max"),
    (lambda b: b["concepts"][0]["scores"].update({SPEED: "9"}), f"concepts.0.scores.{SPEED}"),
])
def test_bad_input_is_a_422_naming_the_field(client, design, change, field):
    problem = assert_problem(client.post(URL, json=_mutated(design["id"], change)), 422)
    assert field in error_fields(problem), problem


def test_a_design_without_a_design_cannot_score(client, design, infeasible_design):
    body = _mutated(design["id"], lambda b: b["computed"][0].update(design_id=infeasible_design["id"]))
    problem = assert_problem(client.post(URL, json=body), 422)
    assert error_fields(problem) == {"computed.0.design_id"}
    assert "infeasible" in problem["errors"][0]["reason"]


def test_bad_input_stores_nothing_and_unknown_studies_are_404(client, design):
    def stored() -> int:
        with client.app.state.sessions() as session, session.begin():
            return session.scalar(select(func.count()).select_from(TradeStudy))
    before = stored()
    body = _mutated(design["id"], lambda b: b["computed"][1].update(design_id=MISSING))
    assert_problem(client.post(URL, json=body), 422)
    assert stored() == before
    assert_problem(client.get(f"{URL}/{MISSING}"), 404)
    assert_problem(client.get(f"{URL}/{MISSING}/chart.svg"), 404)
