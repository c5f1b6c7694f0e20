"""Engine-out check against independent simulations with Thrust(0).

The references build their launches from solver.domain directly; the cord is
the built-in Sandow Ø18 line with +0.0034 per K (cord-data.md: ideal rubber,
about +3.4 % per +10 °C; the catalogue publishes no coefficient).
"""

from __future__ import annotations

import dataclasses
import math

import pytest

from catalog import builtin_catalog
from solver.domain import CordSet, Launch, LaunchError, Rail, Thrust, Vehicle
from solver.field import FieldDesign, engine_out
from solver.simulate import simulate
from solver.sizing import Requirements

COEFFICIENT_PER_K = 0.0034
STALL_M_S = 18.7
RAIL = Rail(stroke_m=5.0, elevation_rad=math.radians(15.0), cord_path_length_m=16.0, roller_travel_m=2.0)


def cord():
    return dataclasses.replace(builtin_catalog().get("sandow-18"), temperature_coefficient_per_k=COEFFICIENT_PER_K)


def design(thrust: Thrust, roller_m: float, count: int = 4, temperature_c: float = 20.0) -> FieldDesign:
    return FieldDesign(Vehicle(65.0, 5.0, 0.1, thrust), RAIL, cord(), count, 11.0, STALL_M_S, roller_m,
                       temperature_c=temperature_c)


def reference(thrust: Thrust, roller_m: float, count: int = 4, temperature_c: float = 20.0,
              uav_mass_kg: float = 65.0):
    scale = 1.0 + COEFFICIENT_PER_K * (temperature_c - 20.0)
    cords = CordSet(cord().loading, count, 11.0, mass_kg_per_m=0.29, force_scale=scale)
    return simulate(Launch(Vehicle(uav_mass_kg, 5.0, 0.1, thrust), RAIL, cords, roller_m),
                    compare_without_cord_mass=False)


@pytest.mark.parametrize("thrust, roller_m, temperature_c", [
    (Thrust(250.0), 1.9, 20.0),                 # constant thrust, plenty of preload
    (Thrust(400.0, 40.0), 1.5, -10.0),          # linear thrust, cold cords
])
def test_exit_speed_equals_an_independent_zero_thrust_simulation(thrust, roller_m, temperature_c):
    check = engine_out(design(thrust, roller_m, temperature_c=temperature_c))
    ref = reference(Thrust(0.0), roller_m, temperature_c=temperature_c)
    assert check.exit_speed_m_s == pytest.approx(ref.exit_speed_m_s, rel=1e-12)
    assert check.peak_acceleration_g == pytest.approx(ref.peak_acceleration_g, rel=1e-12)
    assert ref.energy.thrust_work_j == 0.0
    nominal = reference(thrust, roller_m, temperature_c=temperature_c).exit_speed_m_s
    assert check.nominal_exit_speed_m_s == pytest.approx(nominal, rel=1e-12)
    assert check.speed_loss_m_s == pytest.approx(nominal - ref.exit_speed_m_s, rel=1e-9)
    assert check.speed_loss_m_s > 0
    assert check.below_stall == (ref.exit_speed_m_s < STALL_M_S)
    assert check.below_required == (ref.exit_speed_m_s < 1.15 * STALL_M_S)


def test_flagged_below_stall_when_thrust_carried_the_launch():
    """85 kg on 4 cords at the window top with 900 N of thrust: fine with the engine, below stall without it."""
    requirements = Requirements(speed_margin=0.10)
    d = FieldDesign(Vehicle(85.0, 5.0, 0.1, Thrust(900.0)), RAIL, cord(), 4, 11.0, STALL_M_S, 1.9,
                    requirements=requirements, temperature_c=20.0)
    required = 1.10 * STALL_M_S
    assert reference(Thrust(900.0), 1.9, uav_mass_kg=85.0).exit_speed_m_s > required   # the design itself is fine
    check = engine_out(d)
    ref = reference(Thrust(0.0), 1.9, uav_mass_kg=85.0)
    assert check.exit_speed_m_s == pytest.approx(ref.exit_speed_m_s, rel=1e-12)
    assert ref.exit_speed_m_s < STALL_M_S
    assert check.below_stall and check.below_required
    assert f"{STALL_M_S - ref.exit_speed_m_s:.2f} m/s below its 18.70 m/s stall speed" in check.message
    # No roller setting rescues it: the strongest the window allows is where it already is.
    fix = check.setting_for_required_speed
    assert not fix.feasible and fix.limit == "exit_speed"
    assert fix.violations[0].excess == pytest.approx(required - ref.exit_speed_m_s, rel=1e-9)
    assert "no roller setting reaches it without thrust" in check.message


def test_suggests_the_setting_that_restores_the_speed_without_thrust():
    """55 kg at the window floor: 21.7 m/s with 250 N of thrust, short of 21.5 m/s without; more preload fixes it."""
    d = FieldDesign(Vehicle(55.0, 5.0, 0.1, Thrust(250.0)), RAIL, cord(), 4, 11.0, STALL_M_S, 1.1,
                    temperature_c=20.0)
    check = engine_out(d)
    assert check.nominal_exit_speed_m_s > 1.15 * STALL_M_S
    assert check.below_required and not check.below_stall
    fix = check.setting_for_required_speed
    assert fix.feasible and fix.roller_displacement_m > 1.1
    speed = lambda roller: reference(Thrust(0.0), roller, uav_mass_kg=55.0).exit_speed_m_s  # noqa: E731
    assert speed(fix.roller_displacement_m) >= 1.15 * STALL_M_S * (1 - 1e-12)
    assert speed(fix.roller_displacement_m - 1e-5) < 1.15 * STALL_M_S
    assert f"roller {fix.roller_displacement_m:.3f} m would reach it" in check.message


def test_cords_that_cannot_start_without_thrust():
    """300 kg on one cord: gravity and friction exceed the cord's pull at release; 900 N of thrust makes up for it."""
    d = FieldDesign(Vehicle(300.0, 5.0, 0.1, Thrust(900.0)), RAIL, cord(), 1, 11.0, STALL_M_S, 1.1)
    with pytest.raises(LaunchError) as info:
        simulate(Launch(Vehicle(300.0, 5.0, 0.1), RAIL, CordSet(cord().loading, 1, 11.0, 0.29), 1.1))
    check = engine_out(d)
    assert check.launch_error == info.value.reason == "cannot_start"
    assert check.nominal_exit_speed_m_s > 0            # with thrust it does launch (slowly)
    assert check.exit_speed_m_s == 0.0 and check.below_stall and check.performance is None
    assert "do not launch" in check.message
    assert not check.setting_for_required_speed.feasible


def test_from_a_sizing_answer():
    from solver.sizing import DesignProblem, size_catapult

    problem = DesignProblem(Vehicle(65.0, 5.0, 0.1, Thrust(250.0)), RAIL, STALL_M_S, (cord(),), alternatives=0,
                            cord_length_m=11.0, temperature_c=20.0)
    outcome = size_catapult(problem)
    field_design = FieldDesign.from_sizing(problem, outcome.best.design)
    check = engine_out(field_design)
    ref = reference(Thrust(0.0), outcome.best.design.roller_displacement_m, count=outcome.best.design.count)
    assert check.exit_speed_m_s == pytest.approx(ref.exit_speed_m_s, rel=1e-12)
    # The design meets the required speed with 250 N of thrust; 1250 J less without it.
    assert check.below_required


def test_setting_needed_beyond_the_travel_against_independent_simulations():
    """55 kg at the end of a 1.1 m roller travel: without thrust more preload than the rail allows is needed;
    the setting named reaches the required speed in an independent simulation, 10 µm less does not."""
    short_rail = dataclasses.replace(RAIL, roller_travel_m=1.1)
    d = FieldDesign(Vehicle(55.0, 5.0, 0.1, Thrust(250.0)), short_rail, cord(), 4, 11.0, STALL_M_S, 1.1,
                    temperature_c=20.0)
    check = engine_out(d)
    fix = check.setting_for_required_speed
    assert check.below_required and not fix.feasible and fix.limit == "roller_travel"
    needed = fix.needed_roller_displacement_m
    assert needed > 1.1
    speed = lambda roller: reference(Thrust(0.0), roller, uav_mass_kg=55.0).exit_speed_m_s  # noqa: E731
    assert speed(needed) >= 1.15 * STALL_M_S * (1 - 1e-12)
    assert speed(needed - 1e-5) < 1.15 * STALL_M_S
    assert fix.violations[0].excess == pytest.approx(needed - 1.1, rel=1e-12)


def test_the_sizings_verification_is_the_nominal_launch_and_the_answer_is_unchanged():
    """Passed the sizing's own re-simulation of the design, the check keeps it as the nominal launch (no second
    simulation) and answers what an independent simulation of the design gives, with and without thrust."""
    from solver.sizing import DesignProblem, size_catapult

    problem = DesignProblem(Vehicle(65.0, 5.0, 0.1, Thrust(250.0)), RAIL, STALL_M_S, (cord(),), alternatives=0,
                            cord_length_m=11.0, temperature_c=20.0)
    best = size_catapult(problem).best
    field_design = FieldDesign.from_sizing(problem, best.design)
    check = engine_out(field_design, nominal_performance=best.performance)
    assert check.nominal_performance is best.performance
    roller, count = best.design.roller_displacement_m, best.design.count
    assert check.nominal_exit_speed_m_s == pytest.approx(reference(Thrust(250.0), roller, count=count).exit_speed_m_s,
                                                         rel=1e-12)
    assert check.exit_speed_m_s == pytest.approx(reference(Thrust(0.0), roller, count=count).exit_speed_m_s,
                                                 rel=1e-12)
    alone = engine_out(field_design)
    assert alone.nominal_performance is not best.performance
    assert check.below_required == alone.below_required and check.below_stall == alone.below_stall
    fix, fix_alone = check.setting_for_required_speed, alone.setting_for_required_speed
    assert fix.feasible == fix_alone.feasible and fix.limit == fix_alone.limit
    for a, b in ((fix.evaluated_roller_displacement_m, fix_alone.evaluated_roller_displacement_m),
                 (fix.needed_roller_displacement_m, fix_alone.needed_roller_displacement_m)):
        assert (a is None) == (b is None) and (a is None or a == pytest.approx(b, abs=1e-6))


@pytest.mark.parametrize("other", [{"uav_mass_kg": 55.0}, {"roller_m": 1.5}, {"temperature_c": -10.0}])
def test_a_launch_of_another_case_is_not_taken_for_the_nominal(other):
    """A nominal launch of another mass, setting or temperature is simulated again: the figures are the
    design's own, by an independent simulation."""
    given = reference(Thrust(250.0), other.get("roller_m", 1.9), temperature_c=other.get("temperature_c", 20.0),
                      uav_mass_kg=other.get("uav_mass_kg", 65.0))
    check = engine_out(design(Thrust(250.0), 1.9), nominal_performance=given)
    assert check.nominal_performance is not given
    assert check.nominal_exit_speed_m_s == pytest.approx(reference(Thrust(250.0), 1.9).exit_speed_m_s, rel=1e-12)
    assert check.nominal_exit_speed_m_s != pytest.approx(given.exit_speed_m_s, rel=1e-6)


def test_the_setting_estimate_settles_on_the_simulators_grid():
    """55 kg at the window floor: the estimate's setting reaches the required speed in an independent zero-thrust
    simulation, by less than the roller search's tolerance, at that simulation's launch time."""
    from solver.field.engine_out import setting_estimate
    from solver.field.setting_chart import SPEED_RTOL

    d = FieldDesign(Vehicle(55.0, 5.0, 0.1, Thrust(250.0)), RAIL, cord(), 4, 11.0, STALL_M_S, 1.1,
                    temperature_c=20.0)
    required = 1.15 * STALL_M_S
    start = reference(Thrust(0.0), 1.1, uav_mass_kg=55.0)
    estimate = setting_estimate(d.launch(thrust=Thrust()), start.launch_time_s, required,
                                d.roller_range().data_ceiling_m)
    roller, slope, launch_time_s = estimate
    assert launch_time_s is not None
    there = reference(Thrust(0.0), roller, uav_mass_kg=55.0)
    assert 0.0 <= there.exit_speed_m_s - required <= SPEED_RTOL * required
    assert launch_time_s == pytest.approx(there.launch_time_s, rel=1e-12)
    step = 1e-5
    central = (reference(Thrust(0.0), roller + step, uav_mass_kg=55.0).exit_speed_m_s
               - reference(Thrust(0.0), roller - step, uav_mass_kg=55.0).exit_speed_m_s) / (2 * step)
    assert slope == pytest.approx(central, rel=1e-6)
