"""catalog.assumptions.with_assumed_hysteresis: the conservative launch branch of a cord with no unloading branch."""

from __future__ import annotations

import dataclasses

import numpy as np
from numpy.testing import assert_allclose

from catalog.assumptions import with_assumed_hysteresis
from catalog.cord import Cord
from catalog.curves import ForceCurve
from catalog.quality import HYSTERESIS_NEGLIGIBLE_MAX_DIAMETER_MM, TYPICAL_HYSTERESIS_LOSS

STRAINS = np.linspace(0.2, 0.8, 13)


def loading_only(cord_id: str = "loading-only") -> Cord:
    """A Ø20 cord (above the Ø18 up to which the paper neglects hysteresis) with its loading branch alone."""
    return Cord(id=cord_id, loading=ForceCurve.from_points([0.2, 0.5, 0.8], [526.0, 820.0, 1114.0]), diameter_mm=20.0)


def test_the_launch_branch_is_the_loading_curve_less_the_typical_loss():
    cord = loading_only()
    assert cord.diameter_mm > HYSTERESIS_NEGLIGIBLE_MAX_DIAMETER_MM
    stand_in = with_assumed_hysteresis(cord)
    # The loading curve's own points, by hand: 526 N at 20 %, 820 N at 50 %, 1114 N at 80 %, straight between.
    by_hand = np.interp(STRAINS, [0.2, 0.5, 0.8], [526.0, 820.0, 1114.0]) * (1.0 - TYPICAL_HYSTERESIS_LOSS)
    assert_allclose(stand_in.unloading.force_n(STRAINS), by_hand, rtol=1e-12)
    assert stand_in.loading is cord.loading and stand_in.id == cord.id


def test_a_cord_gets_the_same_stand_in_each_time_and_a_new_cord_its_own():
    cord = loading_only()
    first = with_assumed_hysteresis(cord)
    assert with_assumed_hysteresis(cord) is first
    twin = loading_only()                     # equal, but another object (a request's inline cord)
    twin_stand_in = with_assumed_hysteresis(twin)
    assert twin_stand_in is not first and twin_stand_in == first
    other = with_assumed_hysteresis(dataclasses.replace(cord, id="stiffer",
                                                        loading=cord.loading.scaled(2.0)))
    assert other.id == "stiffer"
    assert_allclose(other.unloading.force_n(STRAINS), 2.0 * first.unloading.force_n(STRAINS), rtol=1e-12)


def test_a_cord_with_an_unloading_branch_is_its_own_launch_branch():
    cord = dataclasses.replace(loading_only(), unloading=ForceCurve.from_points([0.2, 0.8], [450.0, 1000.0]))
    assert with_assumed_hysteresis(cord) is cord
