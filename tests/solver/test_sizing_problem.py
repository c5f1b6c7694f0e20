"""The sizing problem's own checks of its requirements (solver/sizing/problem.py)."""

from __future__ import annotations

import math

import pytest

from solver.domain import LaunchError
from solver.limits import MAX_ACCELERATION_LIMIT_G, MAX_SPEED_MARGIN
from solver.sizing.problem import Requirements


@pytest.mark.parametrize("member, value, field", [
    ("speed_margin", -0.01, "requirements.speed_margin"),
    ("speed_margin", MAX_SPEED_MARGIN * 1.01, "requirements.speed_margin"),
    ("speed_margin", math.nan, "requirements.speed_margin"),
    ("max_acceleration_g", 0.0, "requirements.max_acceleration_g"),
    ("max_acceleration_g", MAX_ACCELERATION_LIMIT_G * 1.01, "requirements.max_acceleration_g"),
    # A non-finite member is refused under its own name, not the first check's.
    ("max_acceleration_g", math.nan, "requirements.max_acceleration_g"),
    ("max_acceleration_g", math.inf, "requirements.max_acceleration_g"),
    ("min_elongation", 0.85, "requirements.min_elongation"),
    ("min_elongation", -math.inf, "requirements.min_elongation"),
    ("max_elongation", math.inf, "requirements.min_elongation"),
    ("max_elongation", math.nan, "requirements.min_elongation"),
])
def test_a_requirement_out_of_range_is_refused_under_its_own_name(member, value, field):
    with pytest.raises(LaunchError) as refused:
        Requirements(**{member: value})
    assert refused.value.reason == "invalid_input"
    assert refused.value.details["field"] == field
    assert str(refused.value).startswith(f"{field}: ")


def test_the_papers_requirements_are_accepted():
    # Brief section 6: 15 % above stall, at most 10 g, cords inside 20-80 % elongation.
    assert Requirements() == Requirements(speed_margin=0.15, max_acceleration_g=10.0, min_elongation=0.20,
                                          max_elongation=0.80)
