"""Robust sizing: one cord set for every scenario, verified and named where impossible.

Verification here is independent of solver.field: every scenario corner is
re-simulated from launches built with solver.domain directly, the cord
force scaled by the test's own 1 + c·(T − 20 °C) with c = +0.0034 per K
(cord-data.md: ideal rubber, about +3.4 % per +10 °C; the catalogue has no
coefficient). Optimality is checked against a brute-force scan of cord
lengths and counts.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from catalog import builtin_catalog
from solver.domain import CordSet, Launch, LaunchError, Rail, Thrust, Vehicle
from solver.field import RobustProblem, Scenario, roller_setting, robust_nlp, size_robust
from solver.simulate import simulate
from solver.sizing import Objective

RUBBER_COEFFICIENT_PER_K = 0.0034
STALL_M_S = 18.7
REQUIRED_M_S = 1.15 * STALL_M_S
A_MAX_G = 10.0
RAIL = Rail(stroke_m=5.0, elevation_rad=math.radians(15.0), cord_path_length_m=16.0, roller_travel_m=2.0)
VEHICLE = Vehicle(65.0, 5.0, 0.1, Thrust(250.0))
MASSES_KG = (55.0, 70.0)
TEMPERATURES_C = (-10.0, 30.0)


def cord():
    return dataclasses.replace(builtin_catalog().get("sandow-18"), temperature_coefficient_per_k=RUBBER_COEFFICIENT_PER_K)


def problem(**changes) -> RobustProblem:
    base = dict(vehicle=VEHICLE, rail=RAIL, stall_speed_m_s=STALL_M_S, cords=(cord(),), uav_masses_kg=MASSES_KG,
                temperatures_c=TEMPERATURES_C, alternatives=1)
    base.update(changes)
    return RobustProblem(**base)


def reference_launch(scenario: Scenario, count: int, b: float, d: float) -> Launch:
    c = cord()
    thrust = Thrust() if scenario.thrust_lost else Thrust(250.0)
    vehicle = Vehicle(scenario.uav_mass_kg, 5.0, 0.1, thrust)
    scale = 1.0 + RUBBER_COEFFICIENT_PER_K * (scenario.temperature_c - 20.0)
    return Launch(vehicle, RAIL, CordSet(c.loading, count, b, mass_kg_per_m=c.mass_kg_per_m, force_scale=scale), d)


@pytest.fixture(scope="module")
def outcome():
    return size_robust(problem())


def test_finds_a_design_for_all_four_corners(outcome):
    assert outcome.success and outcome.status == "optimal", outcome.message
    assert len(outcome.scenarios) == 4
    assert {(s.uav_mass_kg, s.temperature_c) for s in outcome.scenarios} == {
        (m, t) for m in MASSES_KG for t in TEMPERATURES_C}
    best = outcome.best
    assert [s.scenario for s in best.settings] == list(outcome.scenarios)


def test_every_corner_resimulated_meets_every_constraint(outcome):
    best = outcome.best
    peaks = []
    for setting in best.settings:
        d = setting.roller_displacement_m
        assert 0.0 <= d <= RAIL.roller_travel_m
        result = simulate(reference_launch(setting.scenario, best.count, best.cord_length_m, d),
                          compare_without_cord_mass=False)
        assert result.exit_speed_m_s >= REQUIRED_M_S * (1 - 1e-12), setting.scenario.label
        assert result.peak_acceleration_g <= A_MAX_G
        assert result.end_elongation >= 0.2 - 1e-9 and result.start_elongation <= 0.8 + 1e-9
        assert result.peak_acceleration_g == pytest.approx(setting.performance.peak_acceleration_g, rel=1e-12)
        assert all(m.margin >= -1e-9 * max(abs(m.limit), 1) for m in setting.margins)
        peaks.append(result.peak_acceleration_g)
    assert best.worst_peak_acceleration_g == pytest.approx(max(peaks), rel=1e-12)
    assert best.worst_scenario == best.settings[int(np.argmax(peaks))].scenario
    # The NLP's coarse-grid worst case agrees with the fine-grid re-simulation.
    assert best.nlp_worst_peak_g == pytest.approx(best.worst_peak_acceleration_g, rel=1e-3)


def test_each_setting_is_the_gentlest(outcome):
    best = outcome.best
    floor = ((1.2) * best.cord_length_m + RAIL.stroke_m - RAIL.cord_path_length_m) / 2
    for setting in best.settings:
        d = setting.roller_displacement_m
        if setting.set_by == "exit_speed":
            lower = simulate(reference_launch(setting.scenario, best.count, best.cord_length_m, d - 1e-5),
                             compare_without_cord_mass=False)
            assert lower.exit_speed_m_s < REQUIRED_M_S
        else:
            assert setting.set_by == "end_elongation" and d == pytest.approx(max(floor, 0.0), abs=1e-9)


def _worst_peak(count: int, b: float) -> float:
    """Worst peak over the corners at their gentlest settings (inf if any corner is impossible)."""
    p = problem()
    worst = 0.0
    for sc in p.scenarios:
        cell = roller_setting(p.field_design(cord(), count, b, sc))
        if not cell.feasible:
            return math.inf
        worst = max(worst, cell.peak_acceleration_g)
    return worst


def test_no_length_or_neighbouring_count_does_better(outcome):
    """Brute force: a grid of lengths for the chosen count and its neighbours never beats the robust design."""
    best = outcome.best
    b_lo = RAIL.stroke_m / 0.6
    b_hi = (RAIL.cord_path_length_m + 2 * RAIL.roller_travel_m - RAIL.stroke_m) / 1.2
    for count in (best.count - 1, best.count, best.count + 1):
        grid = [min(_worst_peak(count, b) for b in np.linspace(b_lo, b_hi, 13))]
        assert best.worst_peak_acceleration_g <= grid[0] * (1 + 1e-6), count
    # and the optimum is a true interior optimum in b: a little either side is worse (or impossible)
    for step in (-0.01, 0.01):
        assert _worst_peak(best.count, best.cord_length_m + step) >= best.worst_peak_acceleration_g * (1 - 1e-6)


def test_interior_of_the_ranges_checked(outcome):
    chart = outcome.best.interior_check
    assert chart is not None
    assert chart.uav_masses_kg == tuple(np.linspace(55.0, 70.0, 5))
    assert chart.temperatures_c == (-10.0, 10.0, 30.0)
    assert outcome.best.interior_feasible == all(c.feasible for c in chart.rows())


def test_thrust_lost_scenarios_are_met_too():
    out = size_robust(problem(temperatures_c=(20.0,), include_thrust_lost=True, alternatives=0, check_grid=None))
    assert out.success, out.message
    lost = [s for s in out.best.settings if s.scenario.thrust_lost]
    assert len(lost) == 2
    for setting in out.best.settings:
        result = simulate(reference_launch(setting.scenario, out.best.count, out.best.cord_length_m,
                                           setting.roller_displacement_m), compare_without_cord_mass=False)
        assert result.exit_speed_m_s >= REQUIRED_M_S * (1 - 1e-12)
        assert result.peak_acceleration_g <= A_MAX_G
        assert result.energy.thrust_work_j == (0.0 if setting.scenario.thrust_lost else pytest.approx(250.0 * 5.0))
    for m in MASSES_KG:
        on = out.best.setting_for(Scenario(m, 20.0, False)).roller_displacement_m
        off = out.best.setting_for(Scenario(m, 20.0, True)).roller_displacement_m
        assert off >= on


def test_scenario_impossible_alone_is_named():
    """200 kg needs more energy than 8 Ø18 cords can store: that scenario, and only it, is blamed."""
    out = size_robust(problem(uav_masses_kg=(55.0, 200.0), max_cords=8))
    assert not out.success and out.status == "infeasible" and out.best is None
    blamed = {v.scenario for v in out.impossible_scenarios}
    assert blamed == {Scenario(200.0, -10.0), Scenario(200.0, 30.0)}
    for verdict in out.impossible_scenarios:
        assert verdict.reason == "impossible_alone" and "exit_speed" in verdict.binding
        assert verdict.scenario.label in out.message
    assert "m = 200 kg, T = -10 °C" in out.message and "m = 55 kg" not in out.message


def test_conflicting_scenarios_are_named():
    """20 kg and 90 kg are each possible alone, but no one set does both."""
    out = size_robust(problem(uav_masses_kg=(20.0, 90.0)))
    assert not out.success
    reasons = {v.scenario: v.reason for v in out.impossible_scenarios}
    assert reasons == {Scenario(90.0, -10.0): "conflict", Scenario(20.0, 30.0): "conflict"}
    assert "m = 90 kg, T = -10 °C" in out.message and "m = 20 kg, T = 30 °C" in out.message
    assert "store too little energy" in out.message and "exceed 10 g" in out.message


def test_fewest_cords_objective():
    out = size_robust(problem(objective=Objective.MIN_CORD_COUNT, alternatives=0, check_grid=None))
    assert out.success
    assert out.best.objective_value == out.best.count
    # one cord fewer cannot serve every corner at any length
    b_lo, b_hi = RAIL.stroke_m / 0.6, (RAIL.cord_path_length_m + 2 * RAIL.roller_travel_m - RAIL.stroke_m) / 1.2
    assert all(_worst_peak(out.best.count - 1, b) == math.inf for b in np.linspace(b_lo, b_hi, 9))


def test_nlp_is_built_once_per_structure():
    assert robust_nlp(4, 2) is robust_nlp(4, 2)
    assert robust_nlp(4, 2) is not robust_nlp(2, 2)


@pytest.mark.parametrize("changes, field", [
    (dict(uav_masses_kg=()), "robust_problem.uav_masses_kg"),
    (dict(uav_masses_kg=tuple(range(40, 80, 2)), temperatures_c=(-10.0, 0.0, 30.0)), "robust_problem.uav_masses_kg"),
    (dict(temperatures_c=(float("inf"),)), "robust_problem.temperatures_c"),
    (dict(cords=()), "robust_problem.cords"),
    (dict(vehicle=Vehicle(65.0, 5.0, 0.1), include_thrust_lost=True), "robust_problem.include_thrust_lost"),
])
def test_bad_requests_say_what_to_change(changes, field):
    with pytest.raises(ValueError) as info:
        problem(**changes)
    assert isinstance(info.value, LaunchError) and info.value.details["field"] == field


def test_answer_feeds_the_other_field_tools(outcome):
    """A scenario's setting, as a FieldDesign, re-simulates to the same launch (and engine-out runs on it)."""
    from solver.field import engine_out

    p = problem()
    sc = outcome.scenarios[1]
    field_design = p.field_design_for(outcome.best, sc)
    assert field_design.roller_displacement_m == outcome.best.setting_for(sc).roller_displacement_m
    ref = simulate(reference_launch(sc, outcome.best.count, outcome.best.cord_length_m,
                                    field_design.roller_displacement_m), compare_without_cord_mass=False)
    assert simulate(field_design.launch(), compare_without_cord_mass=False).exit_speed_m_s == pytest.approx(
        ref.exit_speed_m_s, rel=1e-12)
    assert engine_out(field_design).nominal_exit_speed_m_s == pytest.approx(ref.exit_speed_m_s, rel=1e-12)
