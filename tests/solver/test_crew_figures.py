"""What the crew sets and sees, against hand computation.

Lock tensions on the loading branch, the rear-roller carriage load (2·n·F),
the winch force for a stated mechanical advantage, and the travel where an
unlatched UAV separates (its own lift against its own weight's normal
component), the last from the closed-form speed of a linear cord without
friction or drag (lift then does not change the motion).
"""

from __future__ import annotations

import dataclasses
import math

import pytest

from catalog.curves import ForceCurve
from solver.domain import CordSet, Launch, LaunchError, Rail, Thrust, Vehicle
from solver.simulate import simulate

G_M_S2 = 9.81

# One cord: loading 600/900/1200 N at 20/50/80 %, unloading 15 % lower (a hysteretic cord).
LOADING = ForceCurve.from_points((0.2, 0.5, 0.8), (600.0, 900.0, 1200.0))
UNLOADING = ForceCurve.from_points((0.2, 0.5, 0.8), (510.0, 765.0, 1020.0))


def hysteretic_launch(force_scale: float = 1.0) -> Launch:
    vehicle = Vehicle(60.0, 6.0, 0.12, Thrust(100.0))
    rail = Rail(4.0, math.radians(12.0), 14.0, 1.0)
    cords = CordSet(UNLOADING, 4, 9.0, mass_kg_per_m=0.2, force_scale=force_scale, loading_curve=LOADING)
    return Launch(vehicle, rail, cords, 0.8)


def test_lock_tension_is_on_the_loading_branch():
    launch = hysteretic_launch(force_scale=1.1)
    result = simulate(launch, compare_without_cord_mass=False, winch_mechanical_advantage=4.0)
    eps0 = (14.0 + 2 * 0.8 - 9.0) / 9.0
    per_cord = 1.1 * (900.0 + (1200.0 - 900.0) * (eps0 - 0.5) / 0.3)   # the loading line through 50 and 80 %
    assert result.lock_tension_per_cord_n == pytest.approx(per_cord, rel=1e-9)
    assert result.lock_tension_total_n == pytest.approx(4 * per_cord, rel=1e-9)
    assert result.rear_carriage_load_n == pytest.approx(8 * per_cord, rel=1e-9)
    # The launch runs on the unloading branch, 15 % lower: the gauge reads more than the launch pulls.
    assert result.max_cord_force_n == pytest.approx(0.85 * per_cord, rel=1e-9)
    weight = 66.0 * G_M_S2
    haul = 4 * per_cord - weight * math.sin(math.radians(12.0)) + 0.12 * weight * math.cos(math.radians(12.0))
    assert result.winch_force_n == pytest.approx(haul / 4.0, rel=1e-9)
    assert result.winch_mechanical_advantage == 4.0


def test_without_a_loading_branch_the_lock_is_on_the_launch_curve():
    launch = hysteretic_launch()
    plain = Launch(launch.vehicle, launch.rail, CordSet(LOADING, 4, 9.0, mass_kg_per_m=0.2), 0.8)
    result = simulate(plain, compare_without_cord_mass=False)
    assert result.lock_tension_per_cord_n == pytest.approx(result.max_cord_force_n, rel=1e-12)
    assert result.winch_mechanical_advantage == 1.0


def test_mechanical_advantage_must_be_positive():
    with pytest.raises(LaunchError, match="winch_mechanical_advantage"):
        simulate(hysteretic_launch(), winch_mechanical_advantage=0.0)


def _lifting_launch(uav_mass_kg: float, cradle_mass_kg: float) -> Launch:
    # No friction and no drag: lift does not change the motion, so the speed is closed-form.
    vehicle = Vehicle(uav_mass_kg, cradle_mass_kg, 0.0, Thrust(200.0), wing_area_m2=1.4, lift_coefficient=1.0)
    rail = Rail(5.0, math.radians(10.0), 14.5, 0.0)
    cords = CordSet(ForceCurve.linear(330.0, 980.0, 0.0, 1.0), 4, 8.0, mass_kg_per_m=0.29)
    return Launch(vehicle, rail, cords, 0.0)


def _closed_form_separation(launch: Launch) -> float:
    """Travel [m] where ½ρv²S·Cz = m_UAV·g·cos α, with v²(s) from the work of the linear cords."""
    v, r, c = launch.vehicle, launch.rail, launch.cords
    m_eff = v.mass_kg + c.count * c.length_m * c.mass_kg_per_m / 3.0
    eps0 = (r.cord_path_length_m - c.length_m) / c.length_m
    a = c.count * (330.0 + 980.0 * eps0) + v.thrust.static_n - v.mass_kg * G_M_S2 * math.sin(r.elevation_rad)
    k = c.count * 980.0 / c.length_m
    v2_sep = v.uav_mass_kg * G_M_S2 * math.cos(r.elevation_rad) / (0.5 * 1.225 * 1.4 * 1.0)
    # v²(s) = (2/m_eff)·(a·s − k·s²/2) = v2_sep, the smaller root.
    qa, qb, qc = k / 2, -a, m_eff * v2_sep / 2
    return (-qb - math.sqrt(qb * qb - 4 * qa * qc)) / (2 * qa)


def test_separation_is_where_the_uavs_own_lift_exceeds_its_weight():
    launch = _lifting_launch(uav_mass_kg=12.0, cradle_mass_kg=55.0)
    result = simulate(launch, compare_without_cord_mass=False)
    expected = _closed_form_separation(launch)
    assert 0.0 < expected < 5.0
    assert result.separation_travel_m == pytest.approx(expected, rel=2e-3)
    # UAV + cradle is the wrong test: with the heavy cradle the pair never lifts off on the rail.
    assert not result.lift_off_before_rail_end
    assert any("unlatched UAV leaves the cradle" in w for w in result.warnings)


def test_no_separation_when_lift_stays_below_weight():
    launch = _lifting_launch(uav_mass_kg=60.0, cradle_mass_kg=5.0)
    result = simulate(launch, compare_without_cord_mass=False)
    v2_sep = 60.0 * G_M_S2 * math.cos(math.radians(10.0)) / (0.5 * 1.225 * 1.4)
    assert result.exit_speed_m_s**2 < v2_sep
    assert result.separation_travel_m is None


def test_sizing_keeps_the_lock_tension_under_the_rated_load():
    """The rated load binds at lock on the loading branch, 15 % above what the launch branch pulls there."""
    from catalog.cord import Cord
    from solver.sizing import DesignProblem, Objective, Requirements, size_catapult

    rated = 950.0
    cord = Cord(id="hysteretic", name="hysteretic test cord", loading=LOADING, unloading=UNLOADING,
                mass_kg_per_m=0.2, rated_load_n=rated)
    problem = DesignProblem(vehicle=Vehicle(60.0, 6.0, 0.1, Thrust(100.0)),
                            rail=Rail(5.0, math.radians(12.0), 14.0, 5.0), stall_speed_m_s=17.0, cords=(cord,), requirements=Requirements(max_acceleration_g=12.0),
                            objective=Objective.MIN_CORD_COUNT, max_cords=8, alternatives=0, time_limit_s=60)
    outcome = size_catapult(problem)
    assert outcome.success, outcome.message
    perf = outcome.best.performance
    assert perf.lock_tension_per_cord_n <= rated * (1 + 1e-4)
    # Without the rated load the same request locks each cord above it: the limit binds.
    free = size_catapult(dataclasses.replace(problem, cords=(dataclasses.replace(cord, rated_load_n=None),)))
    assert free.best.performance.lock_tension_per_cord_n > rated
    assert perf.max_cord_force_n == pytest.approx(0.85 * perf.lock_tension_per_cord_n, rel=1e-9)
    row = next(m for m in outcome.best.margins if m.name == "rated_load")
    assert row.value == pytest.approx(perf.lock_tension_per_cord_n, rel=1e-12)
