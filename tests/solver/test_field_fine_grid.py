"""The fine-grid pieces the field tools evaluate many times, against independent simulations.

The references build their launches from solver.domain directly and run the
simulator (its own Newton solve for t_F); the derivatives are checked against
central differences of the function itself.
"""

from __future__ import annotations

import numpy as np
import pytest

from catalog.curves import ForceCurve, segment_slot
from solver.domain import CordSet, Launch, LaunchError, Rail, Thrust, Vehicle
from solver.field.fine_grid import rail_end_function
from solver.forces import pack_parameters
from solver.integrator import end_state_function, launch_function
from solver.simulate import DEFAULT_STEPS, exit_speed, simulate

RAIL = Rail(stroke_m=5.0, elevation_rad=0.2, cord_path_length_m=16.0, roller_travel_m=2.0)
#: A four-segment (PCHIP) curve, aero, linear thrust and cord mass: every term of the force model.
CURVE = ForceCurve.from_points((0.1, 0.3, 0.5, 0.7, 0.9), (300.0, 560.0, 760.0, 990.0, 1300.0))


def launch(roller_m: float = 1.4) -> Launch:
    vehicle = Vehicle(60.0, 6.0, 0.12, Thrust(300.0, 45.0), 1.2, 0.05, 0.6)
    return Launch(vehicle, RAIL, CordSet(CURVE, 4, 11.0, mass_kg_per_m=0.29), roller_m)


def parameters(roller_m: float = 1.4) -> np.ndarray:
    return pack_parameters(launch(roller_m), segment_slot(CURVE.segment_count))


def test_the_end_is_the_simulators_exit():
    ref = simulate(launch(), compare_without_cord_mass=False)
    travel, speed = (float(x) for x in end_state_function(DEFAULT_STEPS, segment_slot(CURVE.segment_count))(
        ref.launch_time_s, parameters()))
    assert speed == pytest.approx(ref.exit_speed_m_s, rel=1e-14)
    assert travel == pytest.approx(RAIL.stroke_m, rel=1e-12)


def test_rail_end_rows_and_their_jacobian():
    ref = simulate(launch(), compare_without_cord_mass=False)
    fn = rail_end_function(DEFAULT_STEPS, segment_slot(CURVE.segment_count))
    ends, jac = (np.asarray(x) for x in fn(ref.launch_time_s, parameters()))
    assert abs(ends[0]) <= 1e-12 and ends[1] == pytest.approx(ref.exit_speed_m_s, rel=1e-14)

    def rows(t_final, roller_m):
        return np.asarray(fn(t_final, parameters(roller_m))[0]).ravel()

    h_t, h_d = 1e-6, 1e-6
    by_time = (rows(ref.launch_time_s + h_t, 1.4) - rows(ref.launch_time_s - h_t, 1.4)) / (2 * h_t)
    by_roller = (rows(ref.launch_time_s, 1.4 + h_d) - rows(ref.launch_time_s, 1.4 - h_d)) / (2 * h_d)
    np.testing.assert_allclose(jac[:, 0], by_time, rtol=1e-6)
    np.testing.assert_allclose(jac[:, 1], by_roller, rtol=1e-6)


@pytest.mark.parametrize("roller_m", [0.6, 1.4, 1.9])
def test_the_end_function_gives_the_launch_functions_figures_bit_for_bit(roller_m):
    """The simulator's Newton steps read the launch's end from the end function and its last step from the
    launch function: the two must agree exactly, or a guessed launch would not be the unguessed one."""
    slots = segment_slot(CURVE.segment_count)
    end, full = end_state_function(DEFAULT_STEPS, slots), launch_function(DEFAULT_STEPS, slots)
    p = parameters(roller_m)
    for t_final in np.linspace(0.2, 0.9, 8):
        travel, speed = (float(x) for x in end(t_final, p))
        out = full(t_final, p)
        assert travel == float(out[1][-1]) and speed == float(out[2][-1])


@pytest.mark.parametrize("offset", [1e-7, 1e-4, -3e-3])
def test_a_guessed_launch_time_gives_the_unguessed_launch(offset):
    """Newton from a guess (the end function's steps, the grid's last) lands on the bracketed search's answer."""
    ref = simulate(launch(), compare_without_cord_mass=False)
    guessed = simulate(launch(), compare_without_cord_mass=False,
                       launch_time_guess_s=ref.launch_time_s * (1 + offset))
    assert guessed.launch_time_s == pytest.approx(ref.launch_time_s, rel=1e-12)
    assert guessed.exit_speed_m_s == pytest.approx(ref.exit_speed_m_s, rel=1e-12)
    assert abs(guessed.trajectory.travel_m[-1] - RAIL.stroke_m) <= 1e-13 * RAIL.stroke_m


@pytest.mark.parametrize("offset", [1e-6, 2e-2, -0.5])
def test_the_exit_speed_alone_is_the_simulators(offset):
    """The sizing's cord-mass comparison reads the exit speed alone: the simulator's own, from any guess (a poor
    one leaves it to the simulator); the independent reference is the simulator's unguessed launch."""
    light = Launch(launch().vehicle, RAIL, launch().cords, 1.4, include_cord_mass=False)
    ref = simulate(light, compare_without_cord_mass=False)
    assert exit_speed(light, ref.launch_time_s * (1 + offset)) == pytest.approx(ref.exit_speed_m_s, rel=1e-12)


def test_the_exit_speed_alone_refuses_what_the_simulator_refuses():
    weak = Launch(launch().vehicle, RAIL, CordSet(CURVE, 1, 11.0, mass_kg_per_m=0.29), 0.0)
    with pytest.raises(LaunchError) as refused:
        simulate(weak, compare_without_cord_mass=False)
    with pytest.raises(LaunchError) as alone:
        exit_speed(weak, 0.5)
    assert alone.value.reason == refused.value.reason
