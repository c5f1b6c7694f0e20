"""POST/GET /api/v1/sweeps: a 21 × 12 grid through the API, its CSV and its map; bad axes."""

from __future__ import annotations

import copy
import csv
import io
import itertools
import json
import re

import pytest

from app.services import sweep_map
from app.services.sweeps import expand_axes
from tests.app.api.routes.test_batches import pool_jobs, wait_finished
from tests.app.helpers import assert_problem, assert_read_again_without_drawing

URL = "/api/v1/sweeps"
MASSES_KG = [40.0 + 3.0 * i for i in range(21)]            # 40 … 100 kg step 3: 21 values
STALL_SPEEDS_M_S = [15.0 + i for i in range(12)]            # 15 … 26 m/s step 1: 12 values
AXES = [{"path": "uav.mass_kg", "start": 40, "stop": 100, "step": 3},
        {"path": "uav.stall_speed_m_s", "start": 15, "stop": 26, "step": 1}]


@pytest.fixture(scope="module")
def sweep(client):
    """The paper's rail and Ø18 cord over UAV mass × stall speed: 252 design cases, run to the end."""
    from app.schemas.examples import DESIGN_EXAMPLE

    base = copy.deepcopy(DESIGN_EXAMPLE)
    base["search"]["alternatives"] = 0
    response = client.post(URL, json={"name": "mass × stall", "base": base, "axes": AXES})
    assert response.status_code == 202, response.text
    accepted = response.json()
    assert response.headers["location"] == f"{URL}/{accepted['id']}"
    assert accepted["total"] == 21 * 12 and accepted["status"] == "queued" and accepted["done"] == 0
    final, seen = wait_finished(client, response.headers["location"], timeout_s=900)
    return {"accepted": accepted, "final": final, "seen": seen, "base": base}


def test_the_grid_runs_to_the_end_with_progress(sweep):
    final = sweep["final"]
    assert {k: final[k] for k in ("status", "done", "total", "succeeded", "failed")} == {
        "status": "succeeded", "done": 252, "total": 252, "succeeded": 252, "failed": 0}
    assert final["eta_s"] is None                                   # nothing left
    assert sweep["seen"] == sorted(sweep["seen"])
    assert [a["values"] for a in final["axes"]] == [MASSES_KG, STALL_SPEEDS_M_S]


def test_results_have_one_row_per_point_axes_first(client, sweep):
    sweep_id = sweep["accepted"]["id"]
    table = client.get(f"{URL}/{sweep_id}/results").json()
    rows = table["rows"]
    assert table["columns"][:2] == ["uav.mass_kg", "uav.stall_speed_m_s"]
    # Grid order: the first axis varies slowest.
    assert [(r["uav.mass_kg"], r["uav.stall_speed_m_s"]) for r in rows] == list(
        itertools.product(MASSES_KG, STALL_SPEEDS_M_S))
    for row in rows:
        # Inputs carried through, and the required speed by hand: (1 + 0.15) × stall speed.
        assert row["rail.stroke_m"] == 5.0 and row["cradle.mass_kg"] == 5.0
        assert row["required_speed_m_s"] == pytest.approx(1.15 * row["uav.stall_speed_m_s"], rel=1e-12)
        if row["success"]:
            assert row["exit_speed_m_s"] >= row["required_speed_m_s"] * (1 - 1e-4)
            assert row["peak_acceleration_g"] <= 10.0 * (1 + 1e-4)
            assert row["binding"] is None and row["design_id"]
        else:
            assert row["status"] == "infeasible" and row["binding"] and row["cord_id"] is None
    feasible = {(r["uav.mass_kg"], r["uav.stall_speed_m_s"]) for r in rows if r["success"]}
    assert 0 < len(feasible) < len(rows), "the grid should cross the feasibility boundary"
    # Physics, not the code: a design that works at one stall speed works at any lower one (same launch, lower
    # required speed), so the feasible set is closed towards slower stall at every mass.
    for mass, stall in feasible:
        assert all((mass, v) in feasible for v in STALL_SPEEDS_M_S if v <= stall), (mass, stall)
    # One point, asked on its own, is the same stored case.
    row = next(r for r in rows if r["success"])
    stored = client.get(f"/api/v1/designs/{row['design_id']}").json()
    assert stored["request"]["uav"]["mass_kg"] == row["uav.mass_kg"]
    assert stored["performance"]["peak_acceleration_g"] == row["peak_acceleration_g"]


def test_csv_is_the_same_table_with_units_in_the_header(client, sweep):
    sweep_id = sweep["accepted"]["id"]
    response = client.get(f"{URL}/{sweep_id}/results?format=csv")
    assert response.status_code == 200 and response.headers["content-type"].startswith("text/csv")
    reader = list(csv.reader(io.StringIO(response.text)))
    header, body = reader[0], reader[1:]
    table = client.get(f"{URL}/{sweep_id}/results").json()
    assert header == table["columns"] and len(body) == 252
    for name in ("uav.mass_kg", "uav.stall_speed_m_s", "exit_speed_m_s", "peak_acceleration_g", "stored_energy_j",
                 "cord_length_m", "roller_displacement_m", "rail.elevation_deg"):
        assert name in header
    for line, row in zip(body, table["rows"]):
        for column, cell in zip(header, line):
            value = row[column]
            if value is None:
                assert cell == ""
            elif isinstance(value, float):
                assert float(cell) == value
            elif isinstance(value, bool):
                assert cell == str(value).lower()
            else:
                assert cell == str(value)


def test_map_shows_contours_and_labels_the_infeasible_region(client, sweep):
    sweep_id = sweep["accepted"]["id"]
    rows = client.get(f"{URL}/{sweep_id}/results").json()["rows"]
    response = client.get(f"{URL}/{sweep_id}/map.svg?x=uav.mass_kg&y=uav.stall_speed_m_s")
    assert response.status_code == 200 and response.headers["content-type"] == "image/svg+xml"
    svg = response.text
    assert svg.lstrip().startswith("<?xml") and "</svg>" in svg
    assert "uav.mass [kg]" in svg and "uav.stall_speed [m/s]" in svg and "peak acceleration [g]" in svg
    # Each region without a design is labelled with what binds there and its number of points.
    infeasible = {}
    for row in rows:
        if not row["success"]:
            label = "infeasible: " + row["binding"].replace(";", " + ").replace("_", " ")
            infeasible[label] = infeasible.get(label, 0) + 1
    labels = dict(re.findall(r"(infeasible[^<(]*?)\s*\((\d+) points\)", svg.replace("\n", " ")))
    assert {k.strip(): int(v) for k, v in labels.items()} == infeasible
    assert f"design found ({sum(r['success'] for r in rows)})" in svg
    # The axes may be swapped; an axis that is not the sweep's is a 422 naming it.
    assert client.get(f"{URL}/{sweep_id}/map.svg?x=uav.stall_speed_m_s&y=uav.mass_kg").status_code == 200
    problem = assert_problem(client.get(f"{URL}/{sweep_id}/map.svg?x=uav.mass_kg&y=rail.stroke_m"), 422)
    assert problem["errors"][0]["field"] == "y"


def test_a_finished_sweeps_results_csv_and_map_read_again_from_its_kept_table(client, sweep, monkeypatch):
    """The table of a finished sweep is built once: its results, its CSV and its map (whose key is the table) read
    it again without decoding its cases (app.services.sweep_store.results)."""
    from app.services import sweeps

    sweep_id = sweep["accepted"]["id"]
    paths = [f"{URL}/{sweep_id}/results", f"{URL}/{sweep_id}/results?format=csv"]
    first = {path: client.get(path).content for path in paths}

    def refuse(*args, **kwargs):
        raise AssertionError("the finished sweep's table was built again")

    monkeypatch.setattr(sweeps, "sweep_rows", refuse)
    for path, content in first.items():
        again = client.get(path)
        assert again.status_code == 200 and again.content == content
    found = sum(row["success"] for row in json.loads(first[paths[0]])["rows"])
    drawn = client.get(f"{URL}/{sweep_id}/map.svg?x=uav.stall_speed_m_s&y=uav.mass_kg")
    assert drawn.status_code == 200 and f"design found ({found})".encode() in drawn.content


def test_the_map_is_drawn_once_and_again_when_its_table_changes(client, monkeypatch):
    """Kept under its table's content: a case of the sweep deleted leaves the table, so the map is drawn anew."""
    base = base_design()
    base["search"]["alternatives"] = 0
    response = client.post(URL, json={"base": base, "axes": [{"path": "uav.mass_kg", "values": [60, 70]},
                                                             {"path": "uav.stall_speed_m_s", "values": [17, 18]}]})
    assert response.status_code == 202, response.text
    wait_finished(client, response.headers["location"])
    sweep_id = response.json()["id"]
    url = f"{URL}/{sweep_id}/map.svg"
    draw = sweep_map.sweep_map_svg
    first = assert_read_again_without_drawing(client, url, monkeypatch, sweep_map, "sweep_map_svg")
    assert b"design found (4)" in first
    monkeypatch.setattr(sweep_map, "sweep_map_svg", draw)
    swapped = client.get(f"{url}?x=uav.stall_speed_m_s&y=uav.mass_kg")          # other axes: another map
    assert swapped.status_code == 200 and swapped.content != first
    case_id = client.get(f"{URL}/{sweep_id}/results").json()["rows"][0]["design_id"]
    assert client.delete(f"/api/v1/designs/{case_id}").status_code == 204
    again = client.get(url)
    assert again.status_code == 200 and again.content != first and b"design found (3)" in again.content


def test_sweep_points_are_the_batch_items_and_the_designs_filter(client, sweep):
    sweep_id = sweep["accepted"]["id"]
    batch = client.get(f"/api/v1/batches/{sweep_id}").json()
    assert batch["total"] == 252 and [i["position"] for i in batch["items"]] == list(range(252))
    infeasible = client.get(f"/api/v1/designs?batch_id={sweep_id}&status=infeasible&limit=200").json()
    rows = client.get(f"{URL}/{sweep_id}/results").json()["rows"]
    assert infeasible["total"] == sum(not r["success"] for r in rows)
    assert {d["id"] for d in infeasible["items"]} <= {r["design_id"] for r in rows if not r["success"]}


def base_design() -> dict:
    from app.schemas.examples import DESIGN_EXAMPLE

    return copy.deepcopy(DESIGN_EXAMPLE)


@pytest.mark.parametrize("axis, field, words", [
    ({"path": "uav.wingspan_m", "values": [1.0]}, "axes.0.path", "no field 'wingspan_m'"),
    ({"path": "uav", "values": [1.0]}, "axes.0.path", "is a block"),
    ({"path": "search.cord_ids", "values": ["sandow-18"]}, "axes.0.path", "is a list"),
    ({"path": "uav.mass_kg", "values": []}, "axes.0.values", "at least 1"),
    ({"path": "uav.mass_kg", "start": 50, "stop": 40, "step": 1}, "axes.0.stop", "the range is empty"),
    ({"path": "uav.mass_kg", "start": 40, "stop": 50}, "axes.0.step", "missing"),
    ({"path": "uav.mass_kg", "values": [1.0], "start": 40, "stop": 50, "step": 1}, "axes.0.values", "not both"),
    ({"path": "uav.mass_kg", "start": 1, "stop": 20000, "step": 1}, "axes.0.step", "more than the 10000"),
    ({"path": "uav.mass_kg", "values": [-5.0]}, "axes.0.values", "greater than or equal to 0.001"),
])
def test_bad_axis_is_a_422_naming_it(client, axis, field, words):
    response = client.post(URL, json={"base": base_design(), "axes": [axis]})
    problem = assert_problem(response, 422)
    fields = [e["field"] for e in problem["errors"]]
    assert field in fields or any(f.startswith(field) for f in fields), problem
    assert words in problem["detail"] or any(words in e["reason"] for e in problem["errors"]), problem


def test_grid_over_the_limit_is_a_422(client):
    axes = [{"path": "uav.mass_kg", "start": 40, "stop": 140, "step": 1},        # 101 values
            {"path": "uav.stall_speed_m_s", "start": 10, "stop": 19.9, "step": 0.1}]  # 100 values
    problem = assert_problem(client.post(URL, json={"base": base_design(), "axes": axes}), 422)
    assert "101 × 100 = 10100 points" in problem["detail"]
    assert problem["errors"][0]["limit"] == {"max_length": 10_000}
    problem = assert_problem(client.post(URL, json={"base": base_design(), "axes": [axes[0], axes[0]]}), 422)
    assert problem["errors"][0]["field"] == "axes.1.path"


def test_a_sweep_is_validated_in_the_solver_pool_never_on_the_reserve(client, design_body, monkeypatch):
    from app.services import sweep_store

    jobs = pool_jobs(client, monkeypatch)
    axes = [{"path": "uav.mass_kg", "values": [60, 65]}]
    accepted = client.post(URL, json={"base": design_body, "axes": axes})
    assert accepted.status_code == 202, accepted.text
    assert accepted.json()["total"] == 2 and client.get(accepted.headers["location"]).json()["axes"] == \
        [{"path": "uav.mass_kg", "values": [60.0, 65.0]}]
    assert_problem(client.post(URL, json={"base": design_body, "axes": [{"path": "uav.mass_kg", "values": [-1]}]}),
                   422)
    assert [job for job in jobs if job[0] is sweep_store.accept] == [(sweep_store.accept, False)] * 2


def test_unknown_sweep_is_a_404(client):
    for suffix in ("", "/results", "/map.svg"):
        assert_problem(client.get(f"{URL}/no-such-sweep{suffix}"), 404)


def test_expand_axes_is_a_pure_function():
    base = base_design()
    points = expand_axes(base, [{"path": "requirements.max_acceleration_g", "values": [8, 12]},
                                {"path": "uav.thrust.thrust_n", "start": 0, "stop": 0.3, "step": 0.1}])
    assert [(p["requirements"]["max_acceleration_g"], p["uav"]["thrust"]["thrust_n"]) for p in points] == [
        (8, 0.0), (8, 0.1), (8, 0.2), (8, 0.3), (12, 0.0), (12, 0.1), (12, 0.2), (12, 0.3)]
    assert base == base_design(), "the base is not modified"
    assert points[0]["rail"] == base["rail"] and points[0]["name"].endswith("uav.thrust.thrust_n=0.0")
