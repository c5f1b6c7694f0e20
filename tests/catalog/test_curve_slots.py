"""Curves of many points are fitted onto a segment slot; the reported fit error is the real one.

The reference is scipy's PchipInterpolator (an independent implementation of
the monotone cubic) through the ORIGINAL points, against scipy's
PchipInterpolator through the fitted curve's own points, on a grid 20 times
finer than the one the fit's error is measured on.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator

from catalog.assumptions import assumptions
from catalog.cord import Cord
from catalog.curves import MAX_SEGMENTS, SEGMENT_SLOTS, ForceCurve, fit_to_slots, segment_slot


def many_points(points: int = 1000, ripple_n: float = 3.0) -> tuple[np.ndarray, np.ndarray]:
    """A rising S-shaped cord curve (SYNTHETIC) with a small ripple, as a dense tensile record looks."""
    strain = np.linspace(0.1, 0.9, points)
    force = (330.0 + 980.0 * strain + 45.0 * np.sin(math.pi * (strain - 0.5) / 0.35).clip(-1, 1)
             + ripple_n * np.sin(40.0 * strain + 0.3))
    return strain, np.maximum.accumulate(force + np.arange(points) * 1e-3)


def test_slots_hold_every_count_up_to_the_largest_and_refuse_more():
    assert [segment_slot(k) for k in (1, 2, 3, 4, 5, 8)] == [1, 2, 4, 4, 8, 8]
    assert set(segment_slot(k) for k in range(1, MAX_SEGMENTS + 1)) == set(SEGMENT_SLOTS)
    with pytest.raises(ValueError, match="fit_to_slots"):
        segment_slot(MAX_SEGMENTS + 1)


def test_a_cord_of_1000_points_runs_on_the_largest_slot_through_its_own_points():
    strain, force = many_points()
    cord = Cord(id="dense", loading=ForceCurve.from_points(strain, force))
    curve = cord.launch_curve()
    assert curve.segment_count == MAX_SEGMENTS
    # The fit passes through original points, the ends included: the data range is kept.
    assert curve.strain_min == strain[0] and curve.strain_max == strain[-1]
    index = np.searchsorted(strain, curve.breakpoints)
    assert np.array_equal(strain[index], curve.breakpoints)
    assert np.allclose(curve.force_n(curve.breakpoints), force[index], rtol=1e-12)
    assert curve.is_increasing()
    (fit,) = cord.curve_fit
    assert (fit.branch, fit.original_points, fit.segments) == ("loading", 1000, MAX_SEGMENTS)


@pytest.mark.parametrize("ripple_n", [0.0, 3.0, 12.0])
def test_the_reported_fit_error_is_the_error_against_the_original_points(ripple_n):
    strain, force = many_points(ripple_n=ripple_n)
    cord = Cord(id="dense", loading=ForceCurve.from_points(strain, force))
    (fit,) = cord.curve_fit
    fitted = cord.loading
    original = PchipInterpolator(strain, force)
    refit = PchipInterpolator(fitted.breakpoints, original(fitted.breakpoints))
    dense = np.linspace(strain[0], strain[-1], 20 * 17 * len(strain))
    error = np.abs(refit(dense) - original(dense))
    worst = int(np.argmax(error))
    assert fit.max_force_error_n == pytest.approx(error[worst], rel=0.02)
    assert fit.strain_at_max_error == pytest.approx(dense[worst], abs=2 * (strain[1] - strain[0]))
    assert fit.max_relative_error == pytest.approx(error[worst] / force.max(), rel=0.02)
    # And the error is what the solver's force model sees: the fitted curve IS the cord's curve.
    assert np.max(np.abs(fitted.force_n(dense) - original(dense))) == pytest.approx(error[worst], rel=0.02)
    # On a smooth curve (kinks where the S-shape is clipped) the fit stays within 0.5 % of the largest force.
    if ripple_n == 0.0:
        assert fit.max_relative_error < 5e-3


def test_curves_at_or_below_a_slot_keep_their_points_exactly():
    strain, force = many_points(points=MAX_SEGMENTS + 1)
    loading = ForceCurve.from_points(strain, force)
    cord = Cord(id="nine", loading=loading, unloading=loading.scaled(0.9))
    assert cord.loading is loading and cord.curve_fit == ()
    assert fit_to_slots({"loading": loading})[0]["loading"] is loading
    line = ForceCurve.linear(330.0, 979.2)
    assert Cord(id="line", loading=line).loading is line


def test_two_branches_on_the_same_strains_keep_one_set_of_strains_and_both_errors():
    strain, force = many_points(points=400)
    loading = ForceCurve.from_points(strain, force)
    unloading = ForceCurve.from_points(strain, 0.85 * force - 20.0 * np.sin(3.0 * strain))
    cord = Cord(id="two", loading=loading, unloading=unloading)
    assert np.array_equal(cord.loading.breakpoints, cord.unloading.breakpoints)
    assert [f.branch for f in cord.curve_fit] == ["loading", "unloading"]
    for fit, original, fitted in zip(cord.curve_fit, (loading, unloading), (cord.loading, cord.unloading)):
        grid = np.linspace(strain[0], strain[-1], 50_001)
        assert fit.max_force_error_n == pytest.approx(np.max(np.abs(fitted.force_n(grid) - original.force_n(grid))),
                                                      rel=0.02)


def test_the_fit_error_is_an_assumption_of_every_answer_with_the_cord():
    strain, force = many_points()
    cord = Cord(id="dense", loading=ForceCurve.from_points(strain, force))
    (fit,) = cord.curve_fit
    entries = [a for a in assumptions(cord) if a["field"] == "curve_fit"]
    assert len(entries) == 1 and entries[0]["cord_id"] == "dense"
    assert "1000 points" in entries[0]["text"] and f"{fit.max_force_error_n:.3g} N" in entries[0]["text"]
    assert any("1000 points" in note for note in cord.assumption_notes())
