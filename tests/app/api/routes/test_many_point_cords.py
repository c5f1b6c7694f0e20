"""Curves of up to 1000 points over HTTP: accepted, fitted onto a slot, and the fit error in the answer."""

from __future__ import annotations

import numpy as np
from numpy.testing import assert_allclose

from tests.app.helpers import assert_problem

URL = "/api/v1/simulations"


def test_a_1000_point_inline_cord_gives_the_papers_figures_and_states_its_fit(client, simulation_body):
    """The paper's Ø18 line (330 N + 979.2 N per unit strain) tabulated at 1000 points: 21.848 m/s, 6.648 g
    (the physics brief's table), and the fit onto eight segments of a straight line is exact."""
    strain = np.linspace(0.1, 0.9, 1000)
    simulation_body["configuration"]["cord"] = {
        "kind": "points", "elongation": [float(s) for s in strain],
        "force_n": [float(330.0 + 979.2 * s) for s in strain]}
    response = client.post(URL, json=simulation_body)
    assert response.status_code == 201, response.text
    body = response.json()
    assert_allclose(body["performance"]["exit_speed_m_s"], 21.848, rtol=1e-3)
    assert_allclose(body["performance"]["peak_acceleration_g"], 6.648, rtol=1e-3)
    fits = [a for a in body["assumptions"] if a["field"] == "curve_fit"]
    assert len(fits) == 1 and "1000 points" in fits[0]["text"] and "8 cubic segments" in fits[0]["text"]


def test_more_than_1000_points_is_a_422_naming_the_limit(client, simulation_body):
    strain = np.linspace(0.1, 0.9, 1001)
    simulation_body["configuration"]["cord"] = {
        "kind": "points", "elongation": [float(s) for s in strain], "force_n": [float(100 + 1000 * s) for s in strain]}
    document = assert_problem(client.post(URL, json=simulation_body), 422)
    assert "1000" in str(document)
