"""Field tools over HTTP: setting chart (JSON, CSV, SVG), sensitivities, engine-out, robust sizing.

Robust designs are re-simulated here with launches built from solver.domain
directly (not through solver.field), at each scenario's answered setting.
"""

from __future__ import annotations

import copy
import csv
import io
import math
import xml.etree.ElementTree as ET

import pytest
from sqlalchemy import func, select, update

from app.models import DesignCase, FieldResult
from app.schemas.examples import DESIGN_EXAMPLE
from catalog import builtin_catalog
from solver.domain import CordSet, Launch, Rail, Thrust, Vehicle
from solver.simulate import simulate
from tests.app.helpers import assert_problem, error_fields, loop_reader_turns

URL = "/api/v1/designs"
ROBUST_URL = f"{URL}/robust"
#: The paper's rail, 5 × sandow-18 cut to 9 m: the 20–80 % window leaves 0.65–0.85 m of roller to adjust.
CORD_LENGTH_M = 9.0
MISSING = "00000000-0000-0000-0000-000000000000"


def paper_body(**search) -> dict:
    body = copy.deepcopy(DESIGN_EXAMPLE)
    body["search"].update({"cord_length_m": CORD_LENGTH_M, "alternatives": 0, **search})
    return body


def created(client, body: dict, url: str = URL) -> dict:
    response = client.post(url, json=body)
    assert response.status_code == 201, response.text
    assert response.headers["location"] == response.json()["links"]["self"]
    return response.json()


@pytest.fixture(scope="module")
def paper(client) -> dict:
    """65 kg on the paper's rail: the window's floor sets the roller (0.65 m)."""
    return created(client, paper_body())


@pytest.fixture(scope="module")
def heavy(client) -> dict:
    """80 kg, at most 5 cords: the required speed sets the roller, inside the window."""
    body = paper_body(max_cords=5)
    body["uav"]["mass_kg"] = 80
    return created(client, body)


@pytest.fixture(scope="module")
def infeasible(client) -> dict:
    body = paper_body()
    body["uav"]["stall_speed_m_s"] = 60
    design = created(client, body)
    assert design["status"] == "infeasible"
    return design


CHART = {"uav_mass_min_kg": 50, "uav_mass_max_kg": 95, "mass_steps": 10}


@pytest.fixture(scope="module")
def chart(client, paper) -> dict:
    response = client.get(paper["links"]["setting_chart"], params=CHART)
    assert response.status_code == 200, response.text
    return response.json()


# -- engine-out and sensitivities in every design -----------------------------------------------------------------
def test_new_design_reports_engine_out(client, paper):
    check = paper["engine_out"]
    assert check["uav_mass_kg"] == 65 and check["roller_displacement_m"] == paper["design"]["roller_displacement_m"]
    assert check["nominal_exit_speed_m_s"] == pytest.approx(paper["performance"]["exit_speed_m_s"], rel=1e-9)
    assert 0 < check["exit_speed_m_s"] < check["nominal_exit_speed_m_s"]       # 250 N of thrust lost
    assert check["stall_speed_m_s"] == 18.7 and check["below_stall"] is False


def test_the_engine_out_setting_is_searched_on_the_tools_first_read_and_stored(client, paper):
    """The design answers the safety verdict; the setting search is left to the tool, which then agrees with it."""
    check = paper["engine_out"]
    assert check["setting_for_required_speed"] is None
    full = client.get(paper["links"]["engine_out"]).json()
    # The tool simulates the nominal launch afresh, so that figure agrees to rounding, not bit for bit.
    rounded = {"setting_for_required_speed", "nominal_exit_speed_m_s", "speed_loss_m_s"}
    assert {k: v for k, v in full.items() if k not in rounded} == {k: v for k, v in check.items() if k not in rounded}
    assert full["nominal_exit_speed_m_s"] == pytest.approx(check["nominal_exit_speed_m_s"], rel=1e-12)
    setting = full["setting_for_required_speed"]
    assert setting["feasible"] and setting["thrust_lost"] and setting["required_speed_m_s"] == 21.505
    # 22.45 m/s with no thrust at the design's setting, above the required 21.505: a gentler setting does it.
    assert setting["roller_displacement_m"] < check["roller_displacement_m"]
    assert setting["exit_speed_m_s"] >= setting["required_speed_m_s"]
    assert client.get(paper["links"]["engine_out"]).json() == full              # stored on that first read


def test_a_stored_tool_result_is_read_back_without_rebuilding_the_design(client, paper, monkeypatch):
    """Once stored, a tool's result is read back as it is: the design is not rebuilt from its request and
    cords, nor the catalogue read. That holds read on the event loop and through a thread alike."""
    from app.api.routes import field as field_routes
    from app.services import field as field_service

    query = {"mass_steps": 3}
    first = {link: client.get(paper["links"][link], params=query if link == "setting_chart" else None).json()
             for link in ("engine_out", "setting_chart")}

    def not_wanted(*_args, **_kwargs):
        raise AssertionError("a stored result was computed again")

    monkeypatch.setattr(field_service, "field_design", not_wanted)
    monkeypatch.setattr(field_routes, "catalog_now", not_wanted)
    with loop_reader_turns(client.app) as turns:
        for stand_in in turns:
            for link, answer in first.items():
                again = client.get(paper["links"][link], params=query if link == "setting_chart" else None)
                assert again.status_code == 200 and again.json() == answer
            assert stand_in is None or (stand_in.asked and all(p[0] == paper["id"] for p in stand_in.asked))


def test_the_checks_nominal_launch_is_the_designs_own(client, paper):
    """One launch, one figure: the engine-out check's nominal exit speed and the sensitivities' exit speed are the
    design's performance itself (the sizing's verification, not a second simulation), and an independent
    simulation of the design from solver.domain gives it."""
    assert paper["engine_out"]["nominal_exit_speed_m_s"] == paper["performance"]["exit_speed_m_s"]
    assert paper["sensitivities"]["exit_speed_m_s"] == paper["performance"]["exit_speed_m_s"]
    cord = builtin_catalog().get(paper["design"]["cord_id"])
    vehicle = Vehicle(65.0, 5.0, 0.1, Thrust(250.0))
    cords = CordSet(cord.launch_curve(), paper["design"]["count"], paper["design"]["cord_length_m"],
                    mass_kg_per_m=cord.mass_kg_per_m or 0.0)
    rail = Rail(5.0, math.radians(15.0), 14.5, 1.0)              # the example's rail (app/schemas/examples.py)
    ref = simulate(Launch(vehicle, rail, cords, paper["design"]["roller_displacement_m"]),
                   compare_without_cord_mass=False)
    assert paper["engine_out"]["nominal_exit_speed_m_s"] == pytest.approx(ref.exit_speed_m_s, rel=1e-12)


def test_engine_out_below_stall_where_the_speed_needs_the_thrust(client):
    body = paper_body()
    del body["search"]["cord_length_m"]                 # the length left free
    body["uav"]["thrust"]["thrust_n"] = 1000
    body["requirements"]["speed_margin"] = 0.0
    design = created(client, body)
    check = design["engine_out"]
    assert design["performance"]["exit_speed_m_s"] >= 18.7
    assert check["below_stall"] is True and check["below_required"] is True
    assert check["exit_speed_m_s"] < check["stall_speed_m_s"]
    assert "cannot fly" in check["message"] and "links.engine_out" in check["message"]
    full = client.get(design["links"]["engine_out"]).json()
    assert full["below_stall"] is True and full["setting_for_required_speed"] is not None
    assert "without thrust (" in full["message"] or "would reach it without thrust" in full["message"]


def test_sensitivities_are_in_the_design_and_at_other_masses(client, paper):
    report = paper["sensitivities"]
    names = {s["name"] for s in report["inputs"]}
    assert {"mass_kg", "elevation_deg", "friction_coefficient", "thrust_static_n", "drag_coefficient",
            "force_scale", "roller_displacement_m"} <= names
    assert report["exit_speed_m_s"] == pytest.approx(paper["performance"]["exit_speed_m_s"], rel=1e-9)
    by_name = {s["name"]: s for s in report["inputs"]}
    assert by_name["mass_kg"]["exit_speed_per_unit"] < 0 < by_name["roller_displacement_m"]["exit_speed_per_unit"]
    assert client.get(paper["links"]["sensitivities"]).json() == report
    heavier = client.get(paper["links"]["sensitivities"], params={"uav_mass_kg": 75})
    assert heavier.status_code == 200
    assert heavier.json()["exit_speed_m_s"] < report["exit_speed_m_s"]


def test_a_case_stored_before_the_checks_still_renders_and_computes_them(client, design_body):
    design = created(client, paper_body())
    with client.app.state.sessions() as session, session.begin():
        stored = session.get(DesignCase, design["id"])
        old = {k: v for k, v in stored.response.items() if k not in ("engine_out", "sensitivities")}
        # Stored then, it has no served form either (the column came later too).
        session.execute(update(DesignCase).where(DesignCase.id == design["id"]).values(response=old, served_form=None))
    again = client.get(design["links"]["self"])
    assert again.status_code == 200 and again.json()["engine_out"] is None
    computed = client.get(design["links"]["engine_out"])
    assert computed.status_code == 200
    assert computed.json()["exit_speed_m_s"] == pytest.approx(design["engine_out"]["exit_speed_m_s"], rel=1e-12)
    assert client.get(design["links"]["engine_out"]).json() == computed.json()      # stored


# -- the setting chart --------------------------------------------------------------------------------------------
def test_chart_at_the_design_mass_is_the_design_setting(client, heavy):
    design = heavy["design"]
    assert design["count"] == 5
    response = client.get(heavy["links"]["setting_chart"], params={"uav_mass_min_kg": 70, "uav_mass_max_kg": 90,
                                                                   "mass_steps": 5})
    assert response.status_code == 200, response.text
    cell = next(c for c in response.json()["cells"] if c["uav_mass_kg"] == 80)
    assert cell["feasible"] and cell["set_by"] == "exit_speed"
    # The NLP aims 2e-5 (relative) above the speed on its coarse grid; the chart hits it on the fine grid.
    assert cell["roller_displacement_m"] == pytest.approx(design["roller_displacement_m"], abs=1e-3)
    assert cell["roller_displacement_m"] <= design["roller_displacement_m"] + 1e-9
    assert cell["exit_speed_m_s"] == pytest.approx(heavy["performance"]["exit_speed_m_s"], rel=1e-4)
    assert cell["peak_acceleration_g"] == pytest.approx(heavy["performance"]["peak_acceleration_g"], rel=1e-4)


def test_chart_default_grid_is_centred_on_the_design(client, paper):
    body = client.get(paper["links"]["setting_chart"]).json()
    masses = body["uav_masses_kg"]
    assert len(masses) == 9 and masses[4] == 65 and masses[0] == 52 and masses[-1] == 78
    assert body["temperatures_c"] == [None]
    cell = next(c for c in body["cells"] if c["uav_mass_kg"] == 65)
    assert cell["roller_displacement_m"] == pytest.approx(paper["design"]["roller_displacement_m"], abs=1e-5)
    assert cell["set_by"] == "end_elongation"


def test_chart_shape_and_impossible_cases_named(chart, paper):
    assert chart["design_id"] == paper["id"] and chart["count"] == 5 and chart["cord_length_m"] == CORD_LENGTH_M
    assert chart["uav_masses_kg"] == [50, 55, 60, 65, 70, 75, 80, 85, 90, 95]
    assert len(chart["cells"]) == 10
    rng = chart["roller_range_m"]
    assert rng["floor_m"] == pytest.approx(0.65) and rng["ceiling_m"] == pytest.approx(0.85)
    settings = [c["roller_displacement_m"] for c in chart["cells"] if c["feasible"]]
    assert settings == sorted(settings) and settings[0] == pytest.approx(0.65)
    heaviest = chart["cells"][-1]
    assert not heaviest["feasible"] and heaviest["roller_displacement_m"] is None
    assert heaviest["limit"] == "exit_speed" and heaviest["violations"][0]["excess"] > 0
    assert "short" in heaviest["message"]


def test_chart_is_stored_and_read_back(client, paper, chart):
    again = client.get(paper["links"]["setting_chart"], params=CHART)
    assert again.json() == chart
    with client.app.state.sessions() as session, session.begin():
        rows = session.scalar(select(func.count()).select_from(FieldResult).where(
            FieldResult.design_id == paper["id"], FieldResult.kind == "setting_chart"))
    assert rows >= 1


def test_chart_csv(client, chart):
    response = client.get(chart["links"]["csv"])
    assert response.status_code == 200
    assert response.headers["content-type"].startswith("text/csv")
    rows = list(csv.DictReader(io.StringIO(response.text)))
    assert [float(r["uav_mass_kg"]) for r in rows] == chart["uav_masses_kg"]
    assert rows[-1]["roller_displacement_m"] == "" and rows[-1]["limit"] == "exit_speed"
    # The lightest UAV (50 kg) peaks just over 10 g at release (over UAV + cradle alone): compare a feasible row.
    first = next(i for i, c in enumerate(chart["cells"]) if c["feasible"])
    assert float(rows[first]["roller_displacement_m"]) == pytest.approx(chart["cells"][first]["roller_displacement_m"],
                                                                        abs=1e-4)


def test_chart_svg_is_printable(client, chart):
    response = client.get(chart["links"]["svg"])
    assert response.status_code == 200
    assert response.headers["content-type"].startswith("image/svg+xml")
    root = ET.fromstring(response.content)
    assert root.tag.endswith("svg")
    assert "UAV mass [kg]" in response.text and "rear-roller setting" in response.text


def test_chart_temperatures_one_line_each(client, paper):
    response = client.get(paper["links"]["setting_chart"], params=[
        ("uav_mass_min_kg", 60), ("uav_mass_max_kg", 70), ("mass_steps", 3), ("temperature_c", 30),
        ("temperature_c", -10)])
    body = response.json()
    assert body["temperatures_c"] == [-10, 30] and len(body["cells"]) == 6
    assert any("temperature coefficient" in note for note in body["notes"])     # the built-in cord has none


@pytest.mark.parametrize("params, field", [
    ({"uav_mass_min_kg": 90, "uav_mass_max_kg": 50}, "uav_mass_min_kg"),
    ({"uav_mass_min_kg": 90}, "uav_mass_min_kg"),                 # above the default maximum (78 kg)
    ({"uav_mass_min_kg": -1}, "uav_mass_min_kg"),
    ({"mass_steps": 0}, "mass_steps"),
    ({"mass_steps": 51}, "mass_steps"),
    ({"mass_steps": 1}, "mass_steps"),                            # one step, two different masses
    ({"temperature_c": 100}, "temperature_c.0"),
])
def test_chart_bad_ranges_are_422(client, paper, params, field):
    document = assert_problem(client.get(paper["links"]["setting_chart"], params=params), 422)
    assert field in error_fields(document)


def test_one_mass_chart(client, paper):
    body = client.get(paper["links"]["setting_chart"], params={"uav_mass_min_kg": 65, "uav_mass_max_kg": 65,
                                                               "mass_steps": 1}).json()
    assert body["uav_masses_kg"] == [65]


@pytest.mark.parametrize("tool", ["setting-chart", "setting-chart.svg", "sensitivities", "engine-out"])
def test_unknown_design_is_404_and_infeasible_is_409(client, infeasible, tool):
    assert_problem(client.get(f"{URL}/{MISSING}/{tool}"), 404)
    document = assert_problem(client.get(f"{URL}/{infeasible['id']}/{tool}"), 409)
    assert "infeasible" in document["detail"]
    assert infeasible["engine_out"] is None and infeasible["sensitivities"] is None


def test_deleting_a_design_deletes_its_field_results(client):
    design = created(client, paper_body())
    assert client.get(design["links"]["setting_chart"], params={"mass_steps": 3}).status_code == 200
    assert client.delete(design["links"]["self"]).status_code == 204
    with client.app.state.sessions() as session, session.begin():
        rows = session.scalar(select(func.count()).select_from(FieldResult).where(
            FieldResult.design_id == design["id"]))
    assert rows == 0
    assert_problem(client.get(design["links"]["setting_chart"]), 404)


def test_a_stored_result_of_a_deleted_case_is_not_answered(client):
    """A case's results are deleted with it; one left behind (here the case marked deleted under them) is not
    answered either: the stored read asks for a case that is there, on the loop and through a thread."""
    design = created(client, paper_body())
    links = design["links"]
    assert client.get(links["engine_out"]).status_code == 200 and client.get(links["plot"]).status_code == 200
    with client.app.state.sessions() as session, session.begin():
        session.execute(update(DesignCase).where(DesignCase.id == design["id"]).values(deleted_at=func.now()))
    with loop_reader_turns(client.app) as turns:
        for _ in turns:
            for link in ("engine_out", "plot"):
                assert_problem(client.get(links[link]), 404)


# -- robust sizing ------------------------------------------------------------------------------------------------
SCENARIOS = {"uav_mass_kg": [55, 75], "temperature_c": [-10, 30]}


@pytest.fixture(scope="module")
def robust(client) -> dict:
    body = {**copy.deepcopy(DESIGN_EXAMPLE), "scenarios": SCENARIOS}
    body["search"]["alternatives"] = 0
    return created(client, body, ROBUST_URL)


def reference_launch(scenario: dict, count: int, cord_length_m: float, roller_m: float, force_scale: float) -> Launch:
    """The paper's rail and vehicle from solver.domain, at a scenario's mass and thrust."""
    cord = builtin_catalog().get("sandow-18")
    thrust = Thrust() if scenario["thrust_lost"] else Thrust(250.0)
    vehicle = Vehicle(scenario["uav_mass_kg"], 5.0, 0.1, thrust)
    rail = Rail(stroke_m=5.0, elevation_rad=math.radians(15.0), cord_path_length_m=14.5, roller_travel_m=1.0)
    cords = CordSet(cord.launch_curve(), count, cord_length_m, mass_kg_per_m=cord.mass_kg_per_m or 0.0,
                    force_scale=force_scale)
    return Launch(vehicle, rail, cords, roller_m)


def test_robust_design_is_stored(client, robust):
    assert robust["kind"] == "robust_design" and robust["status"] == "optimal" and robust["success"]
    assert client.get(robust["links"]["self"]).json() == robust
    assert robust["request"]["scenarios"]["temperature_c"] == [-10, 30]
    assert len(robust["scenarios"]) == 4
    assert {(s["uav_mass_kg"], s["temperature_c"]) for s in robust["scenarios"]} == {
        (m, t) for m in (55, 75) for t in (-10, 30)}


def test_every_robust_scenario_resimulated_meets_every_constraint(robust):
    best = robust["best"]
    assert [s["scenario"] for s in best["settings"]] == robust["scenarios"]
    for setting in best["settings"]:
        d = setting["roller_displacement_m"]
        assert 0.0 <= d <= 1.0
        result = simulate(reference_launch(setting["scenario"], best["count"], best["cord_length_m"], d,
                                           setting["force_scale"]), compare_without_cord_mass=False)
        assert result.exit_speed_m_s >= 1.15 * 18.7 * (1 - 1e-9), setting["scenario"]["label"]
        assert result.peak_acceleration_g <= 10.0
        assert result.end_elongation >= 0.2 - 1e-9 and result.start_elongation <= 0.8 + 1e-9
        assert result.exit_speed_m_s == pytest.approx(setting["exit_speed_m_s"], rel=1e-9)
    assert best["worst_peak_acceleration_g"] == pytest.approx(
        max(s["peak_acceleration_g"] for s in best["settings"]), rel=1e-12)


def test_robust_design_reports_engine_out_per_scenario(robust):
    checks = robust["engine_out"]
    assert [c["scenario"] for c in checks] == robust["scenarios"]           # none of them loses thrust
    for check, setting in zip(checks, robust["best"]["settings"]):
        assert check["roller_displacement_m"] == setting["roller_displacement_m"]
        assert check["exit_speed_m_s"] < setting["exit_speed_m_s"]


def test_impossible_robust_scenario_is_named(client):
    body = {**copy.deepcopy(DESIGN_EXAMPLE), "scenarios": {"uav_mass_kg": [65, 400]}}
    body["search"]["alternatives"] = 0
    answer = created(client, body, ROBUST_URL)
    assert answer["status"] == "infeasible" and answer["best"] is None and answer["engine_out"] is None
    blamed = answer["impossible_scenarios"]
    assert blamed and blamed[0]["scenario"]["uav_mass_kg"] == 400
    assert answer["request"]["scenarios"]["temperature_c"] == [20.0]            # the default, filled in


@pytest.mark.parametrize("change, field", [
    (lambda b: b["scenarios"].update(uav_mass_kg=[]), "scenarios.uav_mass_kg"),
    (lambda b: b["scenarios"].update(uav_mass_kg=[-5]), "scenarios.uav_mass_kg.0"),
    (lambda b: b["scenarios"].update(temperature_c=[90]), "scenarios.temperature_c.0"),
    (lambda b: b["scenarios"].update(uav_mass_kg=[50, 55, 60, 65, 70, 75, 80, 85],
                                     temperature_c=[-10, 0, 10, 20, 30]), "scenarios"),
    (lambda b: (b["scenarios"].update(thrust_lost=True), b["uav"].pop("thrust")), "scenarios.thrust_lost"),
    (lambda b: b.pop("scenarios"), "scenarios"),
])
def test_robust_validation(client, change, field):
    body = {**copy.deepcopy(DESIGN_EXAMPLE), "scenarios": copy.deepcopy(SCENARIOS)}
    change(body)
    assert field in error_fields(assert_problem(client.post(ROBUST_URL, json=body), 422))


def test_unknown_robust_case_is_404(client):
    assert_problem(client.get(f"{ROBUST_URL}/{MISSING}"), 404)


# -- the OpenAPI page -------------------------------------------------------------------------------------------
def test_field_tools_are_documented(client):
    spec = client.get("/openapi.json").json()
    paths = spec["paths"]
    for path in ("/api/v1/designs/robust", "/api/v1/designs/robust/{robust_id}",
                 "/api/v1/designs/{design_id}/setting-chart", "/api/v1/designs/{design_id}/setting-chart.svg",
                 "/api/v1/designs/{design_id}/sensitivities", "/api/v1/designs/{design_id}/engine-out"):
        assert path in paths, path
    chart = paths["/api/v1/designs/{design_id}/setting-chart"]["get"]
    assert {"text/csv", "application/json"} <= set(chart["responses"]["200"]["content"])
    assert "409" in chart["responses"] and "422" in chart["responses"]
    assert {p["name"] for p in chart["parameters"]} >= {"uav_mass_min_kg", "uav_mass_max_kg", "mass_steps",
                                                        "temperature_c", "format"}
    components = spec["components"]["schemas"]
    assert {"engine_out", "sensitivities"} <= set(components["DesignResponse"]["properties"])
    # Every field of RobustDesignRequest described and bounded: tests/app/schemas/test_openapi.py.
    assert components["Scenarios"]["properties"]["uav_mass_kg"]["x-unit"] == "kg"
