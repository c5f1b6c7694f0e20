"""The HTML pages with TestClient: the list, reports of feasible and infeasible cases, the form and its errors.

Every figure a page shows is checked against the stored case's JSON
(``data-value`` carries the stored number, the text its rounding).
"""

from __future__ import annotations

import copy
import dataclasses
import html
import re
import xml.etree.ElementTree as ET

import pytest

from app.schemas.examples import DESIGN_EXAMPLE
from app.schemas.inputs import LinearCord
from app.services.solver_inputs import inline_cord
from app.api.routes import design_plots
from app.web import forms, plots, views
from catalog.loader import Catalog
from tests.app.helpers import assert_read_again_without_drawing

API = "/api/v1/designs"
ROW = re.compile(r'<tr data-design-id="([0-9a-f-]+)"')


def post_design(client, body: dict) -> dict:
    response = client.post(API, json=body)
    assert response.status_code == 201, response.text
    return response.json()


def page(client, path: str, status: int = 200) -> str:
    response = client.get(path)
    assert response.status_code == status, response.text
    assert response.headers["content-type"].startswith("text/html")
    return response.text


def by_testid(text: str, name: str) -> tuple[str, str]:
    """(data-value, inner text) of the element with ``data-testid=name``."""
    match = re.search(rf'data-testid="{name}"(?: data-value="([^"]*)")?[^>]*>(.*?)</', text, re.S)
    assert match, f"no {name} on the page"
    return match.group(1), " ".join(re.sub(r"<[^>]+>", "", match.group(2)).split())


def field_block(text: str, path: str) -> str:
    """The form field's block (label, input, errors, help)."""
    start = text.index(f'id="{forms.FIELDS[path].input_id}-field"')
    return text[start:text.index("</small>", start)]


def form_data(**changes: str | list[str]) -> dict:
    values = forms.initial_values()
    values.update(changes)
    return values


@pytest.fixture(scope="module")
def feasible(client) -> dict:
    return post_design(client, DESIGN_EXAMPLE)


@pytest.fixture(scope="module")
def infeasible(client) -> dict:
    body = copy.deepcopy(DESIGN_EXAMPLE)
    body["name"], body["uav"]["stall_speed_m_s"] = "stall 60 m/s", 60
    return post_design(client, body)


def test_list_is_newest_first_paginated_and_links_reports(client, design_body):
    older = post_design(client, {**design_body, "name": "web list older"})
    newer = post_design(client, {**design_body, "name": "web list newer"})
    first = page(client, "/?limit=1")
    assert ROW.findall(first) == [newer["id"]]
    assert f'href="/designs/{newer["id"]}"' in first and 'rel="next" href="/?limit=1&amp;offset=1"' in first
    assert 'rel="prev"' not in first
    second = page(client, "/?limit=1&offset=1")
    assert ROW.findall(second) == [older["id"]] and 'rel="prev" href="/?limit=1&amp;offset=0"' in second
    listed = ROW.findall(page(client, "/?limit=200"))
    assert listed.index(newer["id"]) < listed.index(older["id"])


def test_report_of_a_feasible_case_shows_the_stored_figures(client, feasible):
    text = page(client, f"/designs/{feasible['id']}")
    design, performance = feasible["design"], feasible["performance"]
    value, shown = by_testid(text, "exit-speed")
    assert float(value) == performance["exit_speed_m_s"] and shown == f"{performance['exit_speed_m_s']:.3f} m/s"
    value, shown = by_testid(text, "required-speed")
    assert float(value) == pytest.approx(1.15 * 18.7) and "required 21.505 m/s" in shown
    value, shown = by_testid(text, "peak-acceleration")
    assert float(value) == performance["peak_acceleration_g"] and shown == f"{performance['peak_acceleration_g']:.2f} g"
    assert by_testid(text, "key-count")[1] == str(design["count"]) and by_testid(text, "key-cord-id")[1] == "sandow-18"
    for margin in feasible["margins"]:                                  # every constraint, binding flagged
        row = re.search(rf'<tr class="([^"]*)" data-constraint="{margin["name"]}">', text)
        assert row and ("binding" in row.group(1)) == margin["binding"]
    for key, stored in performance["energy"].items():                   # every energy term, to 0.1 J
        assert f'data-energy="{key}"' in text
        if key != "relative_residual":
            assert f"{stored:,.1f}".replace(",", "\u2009") in text
    for alternative in feasible["alternatives"]:
        assert f"{alternative['performance']['exit_speed_m_s']:.3f}" in text
    for link in (f'href="{API}/{feasible["id"]}"', f'href="{API}/{feasible["id"]}/trajectory?format=csv"',
                 f'href="{API}/{feasible["id"]}/plot.svg"', f'src="{API}/{feasible["id"]}/plot.svg"',
                 f'src="/designs/{feasible["id"]}/cord.svg"'):
        assert link in text
    assert "g = 9.81 m/s²" in text
    for warning in feasible["warnings"]:
        assert warning in html.unescape(text)
    assert 'id="diagnosis"' not in text


def test_cord_plot_marks_the_window_and_the_operating_span(client, feasible):
    response = client.get(f"/designs/{feasible['id']}/cord.svg")
    assert response.status_code == 200 and response.headers["content-type"].startswith("image/svg+xml")
    ET.fromstring(response.content)
    svg = response.text
    performance = feasible["performance"]
    assert "working window 20% … 80%" in svg
    assert f"operating span ε {performance['end_elongation']:.3f} … {performance['start_elongation']:.3f}" in svg
    assert f"F = {performance['max_cord_force_n']:.0f} N" in svg
    assert f"F = {feasible['design']['preload_force_n'] / feasible['design']['count']:.0f} N" in svg


def test_the_cord_plot_is_drawn_once_per_cord_entry(client, feasible, monkeypatch):
    """Both routes are one drawing; a catalogue whose entry for the cord differs draws it anew."""
    page_url, api_url = f"/designs/{feasible['id']}/cord.svg", f"{API}/{feasible['id']}/cord.svg"
    draw = views.cord_force_svg
    first = assert_read_again_without_drawing(client, page_url, monkeypatch, views, "cord_force_svg")
    assert client.get(api_url).content == first
    monkeypatch.setattr(views, "cord_force_svg", draw)
    cord_id = feasible["design"]["cord_id"]

    async def renamed_catalog(session, base, reader):
        return Catalog([dataclasses.replace(c, name="renamed cord") if c.id == cord_id else c for c in base.all()])

    monkeypatch.setattr(design_plots, "catalog_now", renamed_catalog)     # the page's route answers the API's
    for url in (page_url, api_url):
        renamed = client.get(url)
        assert renamed.status_code == 200 and b"renamed cord" in renamed.content and b"renamed cord" not in first


def test_cord_plot_draws_an_inline_cord():
    cord = inline_cord(LinearCord(kind="linear", force_at_zero_n=330, force_per_unit_strain_n=979.2))
    span = plots.OperatingSpan(count=4, start_elongation=0.8125, end_elongation=0.1875, start_force_n=1125.6,
                               end_force_n=513.6, window=(0.0, 1.0))
    svg = plots.cord_force_svg(cord, span, "paper's real cord").decode()
    ET.fromstring(svg)
    assert "operating span ε 0.188 … 0.812" in svg and "force of the set of 4 [N]" in svg


def test_report_of_an_infeasible_case_puts_the_diagnosis_first(client, infeasible):
    text = page(client, f"/designs/{infeasible['id']}")
    diagnosis = infeasible["diagnosis"]
    assert 'id="diagnosis"' in text and text.index('id="diagnosis"') < text.index("Inputs")
    assert diagnosis["message"] in html.unescape(text)
    for suggestion in diagnosis["suggestions"]:
        assert f"<li>{suggestion}</li>" in html.unescape(text)
    for key, value in diagnosis["quantities"].items():
        assert key.removesuffix("_m_s").removesuffix("_m").replace("_", " ") in text and f"{value:.5g}" in text
    for name in diagnosis["binding"]:
        assert f'<span class="chip">{name.replace("_", " ")}</span>' in text
    assert "plot.svg" not in text and "cord.svg" not in text and "format=csv" not in text
    assert client.get(f"/designs/{infeasible['id']}/cord.svg").status_code == 404


def test_infeasible_fixed_length_shows_the_free_length_design(client, design_body):
    design_body["search"]["cord_length_m"] = 4
    case = post_design(client, design_body)
    assert case["status"] == "infeasible" and case["free_length_alternative"]
    text = page(client, f"/designs/{case['id']}")
    alternative = case["free_length_alternative"]
    assert "With the cord length left free" in text
    assert f"b = {alternative['design']['cord_length_m']:.3f} m" in text


def test_unknown_case_is_an_html_404(client):
    assert "no design case with id" in page(client, "/designs/no-such-case", 404)


def test_form_is_prefilled_with_the_papers_case(client):
    text = page(client, "/designs/new")
    for path, value in {"uav.mass_kg": "65", "uav.stall_speed_m_s": "18.7", "uav.thrust.thrust_n": "250",
                        "cradle.mass_kg": "5", "cradle.friction_coefficient": "0.1", "rail.stroke_m": "5",
                        "rail.elevation_deg": "15", "rail.cord_path_length_m": "14.5", "rail.roller_travel_m": "1"}.items():
        assert f'name="{path}" value="{value}"' in text, path
    assert re.search(r'<option value="sandow-18" selected>', text)
    assert re.search(r'<option value="constant" selected>', text)
    assert re.search(r'<option value="min_peak_acceleration" selected>', text)


def test_form_errors_are_shown_next_to_their_fields(client):
    data = form_data(**{"uav.mass_kg": "heavy", "rail.elevation_deg": "60", "rail.cord_path_length_m": "4",
                        "uav.thrust.thrust_n": "-1", "requirements.max_elongation": ""})
    response = client.post("/designs/new", data=data)
    assert response.status_code == 422 and response.headers["content-type"].startswith("text/html")
    text = response.text
    assert "valid number" in field_block(text, "uav.mass_kg")
    assert "less than or equal to 45" in field_block(text, "rail.elevation_deg")
    assert "must exceed stroke_m (5 m)" in field_block(text, "rail.cord_path_length_m")
    assert "greater than or equal to 0" in field_block(text, "uav.thrust.thrust_n")      # tag of the union dropped
    assert 'class="error"' not in field_block(text, "uav.stall_speed_m_s")
    assert 'name="uav.mass_kg" value="heavy"' in text and "4 invalid fields" in text
    # an emptied field with a default takes the default (as the API does), so it is no error
    assert 'class="error"' not in field_block(text, "requirements.max_elongation")


def test_form_shows_the_services_problems_too(client):
    response = client.post("/designs/new", data=form_data(**{forms.CORD_IDS: ["no-such-cord"]}))
    assert response.status_code == 422
    assert "no cord with id 'no-such-cord'" in html.unescape(field_block(response.text, forms.CORD_IDS))


def test_form_submission_is_the_api_request_and_redirects_to_its_report(client, feasible):
    response = client.post("/designs/new", data=form_data(), follow_redirects=False)
    assert response.status_code == 303
    location = response.headers["location"]
    assert re.fullmatch(r"/designs/[0-9a-f-]{36}", location)
    stored = client.get(f"/api/v1{location}").json()
    assert stored["request"] == feasible["request"]          # the form's case is the API's, defaults and all
    assert stored["design"] == feasible["design"]
    assert by_testid(page(client, location), "key-count")[1] == str(feasible["design"]["count"])


def test_form_values_become_the_api_body():
    whole = forms.request_body(form_data(cord_scope="all", **{"uav.thrust.kind": "none"}))
    assert "cord_ids" not in whole["search"] and "thrust" not in whole["uav"]
    linear = forms.request_body(form_data(**{"uav.thrust.kind": "linear", "uav.thrust.static_thrust_n": "300",
                                             "uav.thrust.zero_thrust_speed_m_s": "45"}))
    assert linear["uav"]["thrust"] == {"kind": "linear", "static_thrust_n": 300, "zero_thrust_speed_m_s": 45}
    typed = forms.request_body(form_data(**{"uav.mass_kg": "6.5e1", "search.include_cord_mass": "false",
                                            "uav.stall_speed_m_s": "fast"}))
    assert (typed["uav"]["mass_kg"], typed["search"]["include_cord_mass"], typed["uav"]["stall_speed_m_s"]) \
        == (65.0, False, "fast")
    assert forms.errors_by_field([{"field": "uav.thrust.linear.static_thrust_n", "reason": "r1"},
                                  {"field": "search.cord_ids.0", "reason": "r2"},
                                  {"field": "uav.thrust", "reason": "r3"}, {"field": "body", "reason": "r4"}]) \
        == {"uav.thrust.static_thrust_n": ["r1"], "search.cord_ids": ["r2"], "uav.thrust.kind": ["r3"], "": ["r4"]}
