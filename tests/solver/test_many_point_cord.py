"""A design with a 1000-point cord: a slot-sized NLP, and an answer true to the ORIGINAL curve.

The reference integrates the launch from scratch (scipy DOP853, rtol 1e-11)
on scipy's PchipInterpolator through all 1000 original points, not on the
fitted curve the solver uses. The design's exit speed and release
acceleration must agree with it to the sizing's verification tolerance plus
what the stated fit error can change: at most ``n·E`` of cord force
anywhere (E the fit's largest force error of one cord), so at most
``n·b·E·(ε0 − εL)`` of work over the stroke.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import PchipInterpolator

from catalog.cord import Cord
from catalog.curves import MAX_SEGMENTS, SEGMENT_SLOTS, ForceCurve
from solver.domain import Rail, Thrust, Vehicle
from solver.per_thread import _thread_cache
from solver.sizing import DesignProblem, size_catapult
from solver.sizing.nlp import segment_slots_for, sizing_nlp
from solver.sizing.search import VERIFY_RTOL

G_M_S2 = 9.81                 # the project's g (README)
CORD_MASS_FRACTION = 1 / 3    # m_eff = m + m_cords/3 (the paper's cord-mass correction, README)
UAV_KG, CRADLE_KG, FRICTION, THRUST_N = 55.0, 5.0, 0.1, 200.0
STROKE_M, ELEVATION_RAD, PATH_M, ROLLER_M = 5.0, math.radians(12.0), 14.5, 1.2
MASS_PER_M = 0.25


def dense_cord() -> tuple[np.ndarray, np.ndarray, Cord]:
    """1000 points of a rising S-shaped curve with a ripple (SYNTHETIC), as a dense tensile record."""
    strain = np.linspace(0.1, 0.9, 1000)
    force = (300.0 + 900.0 * strain + 40.0 * np.sin(math.pi * (strain - 0.5) / 0.35).clip(-1, 1)
             + 3.0 * np.sin(40.0 * strain))
    force = np.maximum.accumulate(force + np.arange(1000) * 1e-3)
    cord = Cord(id="dense-1000", loading=ForceCurve.from_points(strain, force), diameter_mm=16.0,
                mass_kg_per_m=MASS_PER_M)
    return strain, force, cord


def reference_launch(force: PchipInterpolator, n: int, b: float, d: float) -> tuple[float, float, float, float]:
    """(exit speed [m/s], release acceleration over UAV + cradle [g], ε0, εL) on the original curve."""
    m = UAV_KG + CRADLE_KG
    m_eff = m + CORD_MASS_FRACTION * n * b * MASS_PER_M
    resist = m * G_M_S2 * (math.sin(ELEVATION_RAD) + FRICTION * math.cos(ELEVATION_RAD)) - THRUST_N

    def strain(s):
        return (PATH_M + 2 * d - s - b) / b

    def rhs(_t, y):
        return [y[1], (n * float(force(strain(y[0]))) - resist) / m_eff]

    def at_rail_end(_t, y):
        return y[0] - STROKE_M
    at_rail_end.terminal = True

    sol = solve_ivp(rhs, (0.0, 5.0), [0.0, 0.0], method="DOP853", rtol=1e-11, atol=1e-12, events=at_rail_end)
    assert sol.status == 1, "the reference launch did not reach the rail end"
    release_g = (n * float(force(strain(0.0))) - resist) / m / G_M_S2
    return float(sol.y_events[0][0][1]), release_g, strain(0.0), strain(STROKE_M)


def test_a_1000_point_cord_builds_an_nlp_of_the_largest_slot_and_no_larger():
    _, _, cord = dense_cord()
    slots = segment_slots_for(cord.launch_curve().segment_count)
    assert slots == MAX_SEGMENTS
    assert sizing_nlp(slots).segment_slots == MAX_SEGMENTS


@pytest.fixture(scope="module")
def sized():
    strain, force, cord = dense_cord()
    vehicle = Vehicle(UAV_KG, CRADLE_KG, FRICTION, Thrust(THRUST_N))
    problem = DesignProblem(vehicle, Rail(STROKE_M, ELEVATION_RAD, PATH_M, ROLLER_M), stall_speed_m_s=17.0,
                            cords=(cord,), max_cords=12, alternatives=0)
    return strain, force, cord, size_catapult(problem)


def test_sizing_with_a_1000_point_cord_keys_every_function_by_a_slot(sized):
    *_, outcome = sized
    assert outcome.success
    # Every structure the search built is one of the slots' (the cache key's segment count is bounded).
    keys = list(_thread_cache().entries)
    slot_args = {"SizingNLP": 2, "launch_function": 2, "_force_function": 1, "_bound_function": 1}
    seen = [(key[0].__name__, key[slot_args[key[0].__name__]]) for key in keys if key[0].__name__ in slot_args]
    assert seen and all(slot in SEGMENT_SLOTS for _, slot in seen)
    assert ("SizingNLP", MAX_SEGMENTS) in seen and ("launch_function", MAX_SEGMENTS) in seen


def test_the_design_holds_on_the_original_curve_within_the_stated_fit_error(sized):
    strain, force, cord, outcome = sized
    (fit,) = cord.curve_fit
    design, performance = outcome.best.design, outcome.best.performance
    n, b, d = design.count, design.cord_length_m, design.roller_displacement_m
    v_ref, release_ref_g, eps0, eps_end = reference_launch(PchipInterpolator(strain, force), n, b, d)
    m = UAV_KG + CRADLE_KG
    m_eff = m + CORD_MASS_FRACTION * n * b * MASS_PER_M
    work_error_j = n * b * fit.max_force_error_n * (eps0 - eps_end)
    speed_bound = VERIFY_RTOL * v_ref + work_error_j / (m_eff * min(v_ref, performance.exit_speed_m_s))
    assert abs(performance.exit_speed_m_s - v_ref) <= speed_bound
    release_bound_g = VERIFY_RTOL * release_ref_g + n * fit.max_force_error_n / m / G_M_S2
    assert abs(performance.release_acceleration_g - release_ref_g) <= release_bound_g
    # The bound is tight enough to mean something: under 0.5 % of the speed.
    assert speed_bound < 5e-3 * v_ref
    assert any("1000 points" in warning for warning in outcome.warnings)
