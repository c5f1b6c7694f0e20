"""The length range of a cord when the window and the path leave exactly one length."""

import math

import pytest

from catalog.cord import Cord
from catalog.curves import ForceCurve
from solver.domain import Rail, Thrust, Vehicle
from solver.sizing import DesignProblem, Requirements, size_catapult
from solver.sizing.space import build_space

CORD = Cord("line-18", ForceCurve.from_points([0.2, 0.5, 0.8], [526.0, 820.0, 1114.0]), mass_kg_per_m=0.29)


@pytest.mark.parametrize("stroke_m", [3.0, 4.4, 5.0, 5.5, 6.1, 7.3])
def test_a_single_feasible_length_gives_an_ordered_range_and_an_answer(stroke_m):
    lo, hi, travel = 0.2, 0.8, 0.5
    only_length = stroke_m / (hi - lo)                        # the window's least length ...
    path = (1 + lo) * only_length + stroke_m - 2 * travel     # ... is also the path's greatest
    rail = Rail(stroke_m=stroke_m, elevation_rad=math.radians(15), cord_path_length_m=path, roller_travel_m=travel)
    space = build_space(CORD, rail, Requirements(), None, None, 1.0, 20.0, True)
    assert space.feasible
    b_lo, b_hi = space.length_range_m
    assert b_lo <= b_hi
    assert b_lo == pytest.approx(only_length, rel=1e-12)
    vehicle = Vehicle(uav_mass_kg=40, cradle_mass_kg=5, friction_coefficient=0.1, thrust=Thrust(100))
    outcome = size_catapult(DesignProblem(vehicle, rail, 15.0, (CORD,), max_cords=8))
    assert outcome.status in ("optimal", "infeasible")
    if outcome.success:
        assert outcome.best.design.cord_length_m == pytest.approx(only_length, rel=1e-6)
