"""The edges of the (b, d) plane where the sizing NLP's vertices lie (solver/sizing/vertex.py), in closed form."""

from __future__ import annotations

import pytest

from solver.sizing.vertex import edges, lengths_along, meeting_point

#: Window (lo, hi) [-], stroke L, cord path P0 and roller travel d_max [m].
WINDOW, STROKE_M, PATH_M, TRAVEL_M = (0.2, 0.8), 4.0, 11.0, 1.0


def _strains(b, d):
    start = (PATH_M + 2 * d - b) / b
    return start, start - STROKE_M / b


def test_the_window_edges_meet_where_the_stroke_spans_the_window():
    plane = edges(WINDOW, STROKE_M, PATH_M, TRAVEL_M)
    b, d = meeting_point(plane["start_elongation"], plane["end_elongation"], plane, (5.0, 9.0))
    assert b == pytest.approx(STROKE_M / (WINDOW[1] - WINDOW[0]), rel=1e-12)        # L/(hi − lo) = 6.667 m
    assert d == pytest.approx(((1 + WINDOW[1]) * b - PATH_M) / 2, rel=1e-12)       # 0.5 m
    assert _strains(b, d) == pytest.approx(WINDOW[::-1], rel=1e-12)


def test_a_roller_edge_fixes_the_roller_at_its_bound_exactly():
    plane = edges(WINDOW, STROKE_M, PATH_M, TRAVEL_M)
    b, d = meeting_point(plane["roller_travel"], plane["start_elongation"], plane, (5.0, 9.0))
    assert d == TRAVEL_M
    assert b == pytest.approx((PATH_M + 2 * TRAVEL_M) / (1 + WINDOW[1]), rel=1e-12)
    # With the roller home the start strain cannot reach the top inside the length range: no such vertex.
    assert meeting_point(plane["roller_home"], plane["start_elongation"], plane, (7.0, 9.0)) is None
    assert meeting_point(plane["roller_home"], plane["roller_travel"], plane, (5.0, 9.0)) is None


def test_the_admissible_part_of_an_edge_stops_at_the_window():
    plane = edges(WINDOW, STROKE_M, PATH_M, TRAVEL_M)
    # At the full travel: from the start strain's top, (P0 + 2·d_max)/(1 + hi), to the end strain's floor,
    # (P0 + 2·d_max − L)/(1 + lo).
    lo, hi = lengths_along(plane["roller_travel"], plane, (5.0, 9.0))
    assert lo == pytest.approx((PATH_M + 2 * TRAVEL_M) / (1 + WINDOW[1]), rel=1e-12)
    assert hi == pytest.approx((PATH_M + 2 * TRAVEL_M - STROKE_M) / (1 + WINDOW[0]), rel=1e-12)
    # The length range cuts it too.
    assert lengths_along(plane["roller_travel"], plane, (7.3, 7.4)) == (7.3, 7.4)
    assert lengths_along(plane["roller_travel"], plane, (8.0, 9.0)) is None
    # Along the start strain's top every point keeps its start strain at hi and its end strain above lo.
    lo, hi = lengths_along(plane["start_elongation"], plane, (5.0, 9.0))
    for b in (lo, 0.5 * (lo + hi), hi):
        d = plane["start_elongation"].roller_at(b)
        assert -1e-12 <= d <= TRAVEL_M + 1e-12
        start, end = _strains(b, d)
        assert start == pytest.approx(WINDOW[1], rel=1e-12)
        assert end >= WINDOW[0] - 1e-12
