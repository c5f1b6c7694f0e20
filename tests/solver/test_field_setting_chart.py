"""The setting chart against independent references.

References here never go through solver.field: launches are built from
solver.domain directly, the roller's allowed range is recomputed from the
brief's geometry (section 1), and the gentlest setting is found by a plain
bisection on simulate(). The cord is the built-in Sandow Ø18 line with a
temperature coefficient of +0.0034 per K: the catalogue publishes none, and
cord-data.md ("Behaviour worth modelling") gives ideal rubber about +3.4 %
stiffness per +10 °C at room temperature.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from catalog import builtin_catalog
from catalog.cord import Cord
from catalog.curves import ForceCurve
from solver.domain import CordSet, Launch, LaunchError, Rail, Thrust, Vehicle
from solver.field import FieldDesign, roller_setting, setting_chart
from solver.simulate import simulate
from solver.sizing import DesignProblem, Requirements, size_catapult
from solver.sizing.search import BACKOFF

#: cord-data.md: ideal rubber stiffens about 3.4 % per +10 °C at room temperature.
RUBBER_COEFFICIENT_PER_K = 0.0034
REFERENCE_C = 20.0
STALL_M_S = 18.7
REQUIRED_M_S = 1.15 * STALL_M_S
CORD_LENGTH_M = 11.0
COUNT = 4
MASSES_KG = (45.0, 55.0, 65.0, 75.0, 85.0)
TEMPERATURES_C = (-20.0, 0.0, 20.0, 40.0)


def sandow_with_temperature() -> Cord:
    return dataclasses.replace(builtin_catalog().get("sandow-18"), temperature_coefficient_per_k=RUBBER_COEFFICIENT_PER_K)


def paper_vehicle(uav_mass_kg: float = 65.0, thrust: Thrust = Thrust(250.0)) -> Vehicle:
    return Vehicle(uav_mass_kg, 5.0, 0.1, thrust)


#: The paper's stroke and angle with a longer cord path and 2 m of roller travel,
#: so that an 11 m cord has a 0.8 m band of settings inside the 20–80 % window.
RAIL = Rail(stroke_m=5.0, elevation_rad=math.radians(15.0), cord_path_length_m=16.0, roller_travel_m=2.0)


def scale_at(temperature_c: float) -> float:
    return 1.0 + RUBBER_COEFFICIENT_PER_K * (temperature_c - REFERENCE_C)


def reference_launch(uav_mass_kg, temperature_c, d, rail=RAIL, cord=None, count=COUNT, b=CORD_LENGTH_M,
                     thrust=Thrust(250.0)) -> Launch:
    cord = cord or sandow_with_temperature()
    if d > rail.roller_travel_m:
        rail = dataclasses.replace(rail, roller_travel_m=d)
    cords = CordSet(cord.loading, count, b, mass_kg_per_m=cord.mass_kg_per_m or 0.0,
                    force_scale=scale_at(temperature_c))
    return Launch(paper_vehicle(uav_mass_kg, thrust), rail, cords, d)


def reference_speed(*args, **kwargs) -> float:
    try:
        return simulate(reference_launch(*args, **kwargs), compare_without_cord_mass=False).exit_speed_m_s
    except LaunchError:
        return 0.0


def window_band(rail=RAIL, b=CORD_LENGTH_M, lo=0.2, hi=0.8) -> tuple[float, float]:
    """Brief section 1: εL = (P0 + 2d − L − b)/b ≥ lo and ε0 = (P0 + 2d − b)/b ≤ hi, 0 ≤ d ≤ d_max."""
    P0, L = rail.cord_path_length_m, rail.stroke_m
    return max(0.0, ((1 + lo) * b + L - P0) / 2), min(rail.roller_travel_m, ((1 + hi) * b - P0) / 2)


def bisect_setting(speed, lo: float, hi: float, required: float, iterations: int = 60) -> float:
    """Plain bisection: the least d in (lo, hi] with speed(d) >= required."""
    assert speed(lo) < required <= speed(hi)
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        if speed(mid) >= required:
            hi = mid
        else:
            lo = mid
    return hi


@pytest.fixture(scope="module")
def problem() -> DesignProblem:
    return DesignProblem(paper_vehicle(), RAIL, STALL_M_S, (sandow_with_temperature(),), alternatives=0,
                         cord_length_m=CORD_LENGTH_M, temperature_c=REFERENCE_C)


@pytest.fixture(scope="module")
def nominal(problem):
    outcome = size_catapult(problem)
    assert outcome.success, outcome.message
    return outcome


@pytest.fixture(scope="module")
def design(problem, nominal) -> FieldDesign:
    return FieldDesign.from_sizing(problem, nominal.best.design)


@pytest.fixture(scope="module")
def chart(design):
    return setting_chart(design, MASSES_KG, TEMPERATURES_C)


def test_nominal_design_is_speed_bound(nominal):
    """The comparison below is only meaningful where the speed, not the window floor, sets the roller."""
    margins = {m.name: m for m in nominal.best.margins}
    assert nominal.best.design.count == COUNT
    assert margins["exit_speed"].binding and not margins["end_elongation"].binding


def test_chart_at_design_mass_matches_size_catapult(design, nominal, chart):
    """The chart's setting at the design's own mass and temperature is the sizing core's.

    The NLP aims BACKOFF (relative) above the required speed on its coarse grid;
    the chart hits the required speed on the fine grid. So the settings differ by
    at most (BACKOFF + 1e-5)·v_req / (dv/dd), with dv/dd by a finite difference.
    """
    d_nlp = nominal.best.design.roller_displacement_m
    cell = chart.cell(65.0, REFERENCE_C)
    assert cell.feasible and cell.set_by == "exit_speed"
    slope = (reference_speed(65.0, REFERENCE_C, d_nlp + 1e-4) - reference_speed(65.0, REFERENCE_C, d_nlp - 1e-4)) / 2e-4
    assert abs(cell.roller_displacement_m - d_nlp) <= (BACKOFF + 1e-5) * REQUIRED_M_S / slope
    assert cell.roller_displacement_m <= d_nlp        # the chart's is the gentlest
    assert cell.exit_speed_m_s == pytest.approx(nominal.best.performance.exit_speed_m_s, rel=1e-4)
    assert cell.peak_acceleration_g == pytest.approx(nominal.best.performance.peak_acceleration_g, rel=1e-4)


@pytest.mark.parametrize("temperature_c, uav_mass_kg", [(-20.0, 55.0), (0.0, 55.0), (20.0, 65.0), (40.0, 65.0)])
def test_setting_equals_independent_bisection(chart, temperature_c, uav_mass_kg):
    lo, hi = window_band()
    d_ref = bisect_setting(lambda d: reference_speed(uav_mass_kg, temperature_c, d), lo, hi, REQUIRED_M_S)
    cell = chart.cell(uav_mass_kg, temperature_c)
    assert cell.set_by == "exit_speed"
    assert cell.roller_displacement_m == pytest.approx(d_ref, abs=1e-6)


def test_feasible_cells_meet_every_limit_and_are_gentlest(chart):
    lo, hi = window_band()
    feasible = [c for c in chart.rows() if c.feasible]
    assert len(feasible) >= 6
    for cell in feasible:
        d = cell.roller_displacement_m
        result = simulate(reference_launch(cell.uav_mass_kg, cell.temperature_c, d), compare_without_cord_mass=False)
        assert result.exit_speed_m_s >= REQUIRED_M_S * (1 - 1e-12)
        assert result.peak_acceleration_g <= 10.0
        assert result.end_elongation >= 0.2 - 1e-12 and result.start_elongation <= 0.8 + 1e-12
        assert lo - 1e-12 <= d <= hi + 1e-12
        assert result.exit_speed_m_s == pytest.approx(cell.exit_speed_m_s, rel=1e-12)
        assert result.peak_acceleration_g == pytest.approx(cell.peak_acceleration_g, rel=1e-12)
        if cell.set_by == "exit_speed":      # any less preload falls short of the speed
            assert reference_speed(cell.uav_mass_kg, cell.temperature_c, d - 1e-5) < REQUIRED_M_S
        else:                                # the window floor already exceeds it
            assert cell.set_by == "end_elongation" and d == pytest.approx(lo, abs=1e-12)
            assert result.exit_speed_m_s >= REQUIRED_M_S


def test_colder_cords_need_more_preload(chart):
    """Rubber softens in the cold (cord-data.md): at a speed-bound mass the setting rises as it cools."""
    settings = [chart.cell(55.0, t).roller_displacement_m for t in TEMPERATURES_C]
    assert all(s is not None for s in settings)
    assert all(a >= b for a, b in zip(settings, settings[1:]))
    assert settings[0] > settings[-1]


def test_heavy_cells_name_the_speed_and_by_how_much(chart):
    """Sandow's data end at the 80 % window top, so no setting within the data reaches the speed."""
    lo, hi = window_band()
    cell = chart.cell(85.0, -20.0)
    assert not cell.feasible and cell.roller_displacement_m is None
    assert cell.limit == "exit_speed"
    v_top = reference_speed(85.0, -20.0, hi)
    violation = cell.violations[0]
    assert violation.value == pytest.approx(v_top, rel=1e-12)
    assert violation.excess == pytest.approx(REQUIRED_M_S - v_top, rel=1e-9)
    assert "80% window top" in violation.message and f"{REQUIRED_M_S - v_top:.2f} m/s short" in violation.message
    assert cell.evaluated_roller_displacement_m == pytest.approx(hi, abs=1e-12)


def test_roller_travel_named_with_the_setting_needed():
    """A cord with data past 80 % elongation on a rail with 1.5 m of travel: heavier UAVs need more travel."""
    strain = [0.1, 0.3, 0.5, 0.7, 0.9, 1.0]
    cord = Cord("wide-data", ForceCurve.from_points(strain, [330 + 980 * e for e in strain]), mass_kg_per_m=0.29,
                temperature_coefficient_per_k=RUBBER_COEFFICIENT_PER_K)
    rail = dataclasses.replace(RAIL, roller_travel_m=1.5)
    design = FieldDesign(paper_vehicle(), rail, cord, COUNT, CORD_LENGTH_M, STALL_M_S, temperature_c=REFERENCE_C)
    window_top = window_band(rail=dataclasses.replace(rail, roller_travel_m=9.0))[1]   # ε0 = 80 %: 1.9 m
    data_top = (2.0 * CORD_LENGTH_M - rail.cord_path_length_m) / 2                     # ε0 = 100 %: 3.0 m

    # 65 kg needs a setting beyond the travel but inside the window: the travel is the limit.
    cell = roller_setting(design, uav_mass_kg=65.0)
    needed = bisect_setting(lambda d: reference_speed(65.0, REFERENCE_C, d, rail=rail, cord=cord), 1.5, window_top,
                            REQUIRED_M_S)
    assert [v.name for v in cell.violations] == ["roller_travel", "exit_speed"]
    assert cell.needed_roller_displacement_m == pytest.approx(needed, abs=1e-6)
    assert cell.violations[0].excess == pytest.approx(needed - 1.5, abs=1e-6)
    assert f"{needed - 1.5:.3f} m short" in cell.violations[0].message

    # 75 kg needs more than the window allows too: both are named, the travel first (it binds first).
    cell = roller_setting(design, uav_mass_kg=75.0)
    needed = bisect_setting(lambda d: reference_speed(75.0, REFERENCE_C, d, rail=rail, cord=cord), 1.5, data_top,
                            REQUIRED_M_S)
    assert needed > window_top
    assert [v.name for v in cell.violations] == ["roller_travel", "start_elongation", "exit_speed"]
    eps0 = (rail.cord_path_length_m + 2 * needed - CORD_LENGTH_M) / CORD_LENGTH_M
    assert cell.violations[1].value == pytest.approx(eps0, abs=1e-6)
    assert cell.violations[1].excess == pytest.approx(eps0 - 0.8, abs=1e-6)


def test_acceleration_limit_named_with_excess(design):
    """A 4 g limit: a light UAV at the gentlest setting the window allows still exceeds it."""
    strict = dataclasses.replace(design, requirements=Requirements(max_acceleration_g=4.0))
    cell = roller_setting(strict, uav_mass_kg=45.0, temperature_c=40.0)
    lo, _ = window_band()
    peak = simulate(reference_launch(45.0, 40.0, lo), compare_without_cord_mass=False).peak_acceleration_g
    assert not cell.feasible and cell.limit == "peak_acceleration"
    assert cell.violations[0].value == pytest.approx(peak, rel=1e-12)
    assert cell.violations[0].excess == pytest.approx(peak - 4.0, rel=1e-9)
    assert "window floor" in cell.violations[0].message


def test_cord_too_short_for_the_window_is_named_everywhere(design):
    short = dataclasses.replace(design, cord_length_m=8.0, roller_displacement_m=0.0)
    chart = setting_chart(short, [60.0, 70.0], [0.0])
    assert all(c.limit == "elongation_window" for c in chart.rows())
    assert chart.rows()[0].violations[0].value == pytest.approx(5.0 / 8.0)
    assert "8.333 m" in chart.rows()[0].message        # L / (hi − lo)


def test_engine_out_chart_needs_more_preload(design):
    with_thrust = roller_setting(design, 55.0, 20.0)
    without = roller_setting(design, 55.0, 20.0, thrust=Thrust())
    assert without.thrust_lost and not with_thrust.thrust_lost
    lo, hi = window_band()
    d_ref = bisect_setting(lambda d: reference_speed(55.0, 20.0, d, thrust=Thrust()), lo, hi, REQUIRED_M_S)
    assert without.roller_displacement_m == pytest.approx(d_ref, abs=1e-6)
    assert without.roller_displacement_m > with_thrust.roller_displacement_m


def test_missing_temperature_coefficient_is_noted(design):
    plain = dataclasses.replace(design, cord=builtin_catalog().get("sandow-18"))
    chart = setting_chart(plain, [65.0], [-20.0, 20.0])
    a, b = chart.rows()
    assert a.force_scale == b.force_scale == 1.0
    assert a.roller_displacement_m == pytest.approx(b.roller_displacement_m, abs=1e-12)
    assert any("no stiffness temperature coefficient" in n for n in chart.notes)


@pytest.mark.parametrize("masses, temps, field", [
    ([], [20.0], "setting_chart.uav_masses_kg"),
    ([60.0, -1.0], [20.0], "setting_chart.uav_masses_kg"),
    ([60.0], [float("nan")], "setting_chart.temperatures_c"),
    ([60.0], [-400.0], "field_design.temperature_c"),   # force scale would be negative
])
def test_bad_grids_say_what_to_change(design, masses, temps, field):
    with pytest.raises(ValueError) as info:
        setting_chart(design, masses, temps)
    assert isinstance(info.value, LaunchError) and info.value.details["field"] == field


def test_grid_is_sorted_and_deduplicated(design):
    chart = setting_chart(design, [70.0, 60.0, 60.0], [20.0])
    assert chart.uav_masses_kg == (60.0, 70.0)
    assert np.all(np.diff([c.uav_mass_kg for c in chart.rows()]) > 0)


def test_a_guess_saves_evaluations_and_keeps_the_least_setting():
    """speed(d) = 20 + 3·d + 0.4·d² (m/s): the root of speed = 23.5 in closed form; a guess 1e-3 m off with a
    slope 5 % off settles it in a few evaluations, and the answer is the one without a guess (to the tolerance)."""
    from solver.field.setting_chart import ROLLER_XTOL_M, least_setting

    required = 23.5
    root = (-3.0 + math.sqrt(9.0 + 1.6 * (required - 20.0))) / 0.8
    calls = []

    def speed(d):
        calls.append(d)
        return 20.0 + 3.0 * d + 0.4 * d * d

    plain = least_setting(speed, 0.0, 2.0, speed(0.0), speed(2.0), required)
    plain_calls = len(calls) - 2
    calls.clear()
    guessed = least_setting(speed, 0.0, 2.0, 20.0, speed(2.0), required,
                            guess=(root + 1e-3, 1.05 * (3.0 + 0.8 * root)))
    assert len(calls) - 1 < plain_calls
    for d in (plain, guessed):
        assert speed(d) >= required
        assert d - root <= ROLLER_XTOL_M or speed(d) - required <= 1e-10 * required
    assert guessed == pytest.approx(root, abs=1e-9)
