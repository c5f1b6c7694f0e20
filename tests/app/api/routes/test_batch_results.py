"""Batches in bulk: the list, the results table (JSON and CSV), the designs filter, the ETA, and cancel."""

from __future__ import annotations

import csv
import io
import time

from app.services.batches import retry_after_s
from tests.app.api.routes.test_batches import stall_sweep, wait_finished
from tests.app.helpers import assert_problem

URL = "/api/v1/batches"
STALLS_M_S = (16.0, 18.7, 40.0)          # 40 m/s is out of reach of the paper's rail: an infeasible answer


def finished_batch(client, design_body, name: str) -> dict:
    design_body["search"]["alternatives"] = 0
    response = client.post(URL, json={"name": name, "cases": stall_sweep(design_body, STALLS_M_S)})
    assert response.status_code == 202, response.text
    final, _ = wait_finished(client, response.headers["location"])
    return final


def test_batches_are_listed_newest_first_with_progress(client, design_body):
    older = finished_batch(client, design_body, "older")
    newer = finished_batch(client, design_body, "newer")
    page = client.get(f"{URL}?limit=2").json()
    assert [b["id"] for b in page["items"]] == [newer["id"], older["id"]]
    first = page["items"][0]
    assert {k: first[k] for k in ("kind", "name", "status", "done", "total", "succeeded", "failed")} == {
        "kind": "batch", "name": "newer", "status": "succeeded", "done": 3, "total": 3, "succeeded": 3, "failed": 0}
    assert "items" not in first and first["links"]["results"] == f"{URL}/{newer['id']}/results"
    assert page["total"] >= 2 and (page["next"] is None) == (page["total"] <= 2)
    assert_problem(client.get(f"{URL}?limit=0"), 422)


def test_results_table_has_every_case_inputs_first(client, design_body):
    batch = finished_batch(client, design_body, "table")
    table = client.get(f"{URL}/{batch['id']}/results").json()
    rows = table["rows"]
    assert [r["position"] for r in rows] == [0, 1, 2]
    assert [r["uav.stall_speed_m_s"] for r in rows] == list(STALLS_M_S)
    assert table["columns"][0] == "position" and table["columns"].index("uav.mass_kg") < table["columns"].index(
        "exit_speed_m_s")
    for row, item in zip(rows, batch["items"]):
        assert row["design_id"] == item["design_id"]
        stored = client.get(f"/api/v1/designs/{item['design_id']}").json()
        assert row["status"] == stored["status"] and row["objective_value"] == stored["objective_value"]
        # The required speed by hand: (1 + 0.15) × stall.
        assert abs(row["required_speed_m_s"] - 1.15 * row["uav.stall_speed_m_s"]) < 1e-9
    assert [r["success"] for r in rows] == [True, True, False]
    assert rows[2]["binding"] and rows[2]["exit_speed_m_s"] is None

    response = client.get(f"{URL}/{batch['id']}/results?format=csv")
    assert response.headers["content-type"].startswith("text/csv")
    assert 'filename="batch-' in response.headers["content-disposition"]
    lines = list(csv.reader(io.StringIO(response.text)))
    assert lines[0] == table["columns"] and len(lines) == 4
    assert float(lines[1][lines[0].index("peak_acceleration_g")]) == rows[0]["peak_acceleration_g"]
    assert_problem(client.get(f"{URL}/no-such-batch/results"), 404)
    assert_problem(client.get(f"{URL}/{batch['id']}/results?format=xml"), 422)


def test_designs_filter_by_batch_and_status(client, design_body):
    batch = finished_batch(client, design_body, "filter")
    ids = {item["design_id"] for item in batch["items"]}
    mine = client.get(f"/api/v1/designs?batch_id={batch['id']}").json()
    assert mine["total"] == 3 and {d["id"] for d in mine["items"]} == ids
    infeasible = client.get(f"/api/v1/designs?batch_id={batch['id']}&status=infeasible").json()
    assert infeasible["total"] == 1 and infeasible["items"][0]["request"]["uav"]["stall_speed_m_s"] == 40.0
    everywhere = client.get("/api/v1/designs?status=optimal&limit=200").json()
    assert everywhere["items"] and all(d["status"] == "optimal" for d in everywhere["items"])
    assert client.get("/api/v1/designs?batch_id=no-such-batch").json()["total"] == 0
    page = client.get(f"/api/v1/designs?batch_id={batch['id']}&limit=1").json()
    assert page["next"] == f"/api/v1/designs?limit=1&offset=1&batch_id={batch['id']}"
    assert_problem(client.get("/api/v1/designs?status=done"), 422)


def test_cancel_leaves_the_cases_not_started_cancelled(client, design_body):
    design_body["search"]["alternatives"] = 0
    response = client.post(URL, json={"name": "to cancel", "cases": stall_sweep(design_body, [15.0 + 0.1 * i
                                                                                              for i in range(40)])})
    location = response.headers["location"]
    cancelled = client.post(f"{location}/cancel")
    assert cancelled.status_code == 202, cancelled.text
    final, _ = wait_finished(client, location)
    statuses = [item["status"] for item in final["items"]]
    assert final["status"] == "cancelled" and final["done"] == final["total"] == 40
    assert final["cancelled"] == statuses.count("cancelled") >= 30, statuses
    assert set(statuses) <= {"succeeded", "cancelled"}
    # The cancelled cases never ran: no design, no attempt; the ones that had started kept their answers.
    for item in final["items"]:
        if item["status"] == "cancelled":
            assert item["design_id"] is None and item["attempts"] == 0
        else:
            assert item["design_id"] is not None
    time.sleep(0.3)                                   # a few dispatcher ticks: nothing cancelled is picked up
    assert client.get(location).json()["items"] == final["items"]
    assert client.post(f"{location}/cancel").status_code == 202          # again: nothing left to cancel
    assert_problem(client.post(f"{URL}/no-such-batch/cancel"), 404)


def test_running_batch_has_eta_and_retry_after(client, design_body):
    design_body["search"]["alternatives"] = 0
    response = client.post(URL, json={"cases": stall_sweep(design_body, [16.0 + 0.1 * i for i in range(12)])})
    location = response.headers["location"]
    seen_eta = None
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        status = client.get(location)
        body = status.json()
        if body["done"] == body["total"]:
            assert "retry-after" not in status.headers and body["eta_s"] is None
            break
        assert 1 <= int(status.headers["retry-after"]) <= 60
        if body["eta_s"] is not None:
            seen_eta = body["eta_s"]
            assert seen_eta >= 0
        time.sleep(0.02)
    assert seen_eta is not None, "an ETA once some cases finished"
    client.post(f"{location}/cancel")


def test_retry_after_follows_the_eta():
    assert retry_after_s({"status": "running", "eta_s": 12.2}, 1.0) == 13
    assert retry_after_s({"status": "running", "eta_s": None}, 1.0) == 1
    assert retry_after_s({"status": "queued", "eta_s": 900.0}, 1.0) == 60
    assert retry_after_s({"status": "succeeded", "eta_s": None}, 1.0) is None
