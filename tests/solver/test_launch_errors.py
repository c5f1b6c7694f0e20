"""Configurations that cannot launch, and the cord curve's own limits.

Each LaunchError must carry the right ``reason`` and a message whose numbers
agree with an estimate computed here, independently of the solver. The curve
checks compare catalog.curves with scipy's PchipInterpolator and its CasADi
form with its numeric form.
"""

from __future__ import annotations

import math
import re

import casadi as ca
import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.interpolate import PchipInterpolator
from scipy.optimize import brentq

from catalog.curves import CurveRangeError, ForceCurve, curve_parameter_count, piecewise_cubic_symbolic
from solver.domain import CordSet, Launch, LaunchError, Rail, Thrust, Vehicle
from solver.simulate import simulate

G_M_S2 = 9.81
NUMBER = r"(-?\d+(?:\.\d+)?)"

RUBBER_STRAIN = np.array([0.1, 0.2, 0.35, 0.5, 0.65, 0.8, 0.9])
RUBBER_FORCE_N = np.array([300.0, 520.0, 690.0, 815.0, 950.0, 1130.0, 1290.0])


def _numbers(pattern: str, text: str) -> list[float]:
    match = re.search(pattern, text)
    assert match, f"{pattern!r} not found in {text!r}"
    return [float(x) for x in match.groups()]


def _launch(curve: ForceCurve, *, count=1, cord_length_m=8.0, cord_path_length_m=14.5, stroke_m=5.0,
            elevation_rad=math.radians(15.0), uav_mass_kg=65.0, cradle_mass_kg=5.0, friction=0.1,
            thrust_n=0.0, roller_travel_m=0.0, roller_m=0.0, strain_limit=1.0) -> Launch:
    vehicle = Vehicle(uav_mass_kg, cradle_mass_kg, friction, Thrust(thrust_n))
    rail = Rail(stroke_m, elevation_rad, cord_path_length_m, roller_travel_m)
    return Launch(vehicle, rail, CordSet(curve, count, cord_length_m, strain_limit=strain_limit), roller_m)


def _resistance_n(mass_kg, elevation_rad, friction):
    return mass_kg * G_M_S2 * (math.sin(elevation_rad) + friction * math.cos(elevation_rad))


# --- cannot_start ---------------------------------------------------------------------------

def test_cannot_start_linear_cord():
    # One cord of 200 N per unit strain at 81.25 %: 162.5 N + 50 N thrust against 70 kg at 15°, μ = 0.1.
    launch = _launch(ForceCurve.linear(0.0, 200.0), thrust_n=50.0)
    net_n = 200.0 * 6.5 / 8.0 + 50.0 - _resistance_n(70.0, math.radians(15.0), 0.1)
    assert net_n < 0
    with pytest.raises(LaunchError) as info:
        simulate(launch)
    error = info.value
    assert error.reason == "cannot_start"
    (reported,) = _numbers(rf"net force at release is {NUMBER} N", str(error))
    (shortfall,) = _numbers(rf"add {NUMBER} N", str(error))
    assert reported == pytest.approx(net_n, abs=0.051)
    assert shortfall == pytest.approx(-net_n, abs=0.051)
    assert error.details["net_force_n"] == pytest.approx(net_n, rel=1e-12)


def test_cannot_start_tabulated_cord_with_aero_and_linear_thrust():
    curve = ForceCurve.from_points(RUBBER_STRAIN, RUBBER_FORCE_N * 0.3)
    vehicle = Vehicle(65.0, 5.0, 0.2, Thrust(120.0, 50.0), wing_area_m2=1.5, drag_coefficient=0.05,
                      lift_coefficient=0.8)
    rail = Rail(4.0, math.radians(30.0), 12.0, 0.5)
    launch = Launch(vehicle, rail, CordSet(curve, 1, 7.0, mass_kg_per_m=0.3), 0.25)
    start_strain = (12.0 + 0.5 - 7.0) / 7.0
    net_n = float(PchipInterpolator(RUBBER_STRAIN, RUBBER_FORCE_N * 0.3)(start_strain)) + 120.0 \
        - _resistance_n(70.0, math.radians(30.0), 0.2)
    assert net_n < 0
    with pytest.raises(LaunchError) as info:
        simulate(launch)
    assert info.value.reason == "cannot_start"
    (shortfall,) = _numbers(rf"add {NUMBER} N", str(info.value))
    assert shortfall == pytest.approx(-net_n, abs=0.051)


# --- stops_on_rail ----------------------------------------------------------------------------

def test_stops_on_rail_linear_cord():
    """Linear cord, constant thrust: the cradle stops at twice the amplitude, 2·(x0 − x_eq)."""
    k, b, x0, stroke, thrust = 400.0, 8.0, 14.5, 5.0, 0.0
    alpha, mu, m = math.radians(15.0), 0.1, 70.0
    launch = _launch(ForceCurve.linear(0.0, k), count=1, cord_length_m=b, cord_path_length_m=x0,
                     stroke_m=stroke, elevation_rad=alpha, friction=mu, thrust_n=thrust)
    q = k / b
    x_eq = b + (_resistance_n(m, alpha, mu) - thrust) / q
    assert q * (x0 - x_eq) > 0  # it starts
    stop_m = 2.0 * (x0 - x_eq)
    assert 0 < stop_m < stroke
    with pytest.raises(LaunchError) as info:
        simulate(launch)
    error = info.value
    assert error.reason == "stops_on_rail"
    reached, stroke_reported, shortfall = _numbers(
        rf"stops {NUMBER} m along the {NUMBER} m stroke, {NUMBER} m short", str(error))
    assert stroke_reported == pytest.approx(stroke, abs=5e-4)
    assert reached == pytest.approx(stop_m, abs=1e-3 * stroke)
    assert shortfall == pytest.approx(stroke - stop_m, abs=1e-3 * stroke)
    assert error.details["travel_reached_m"] == pytest.approx(stop_m, rel=1e-3)
    assert error.details["shortfall_m"] == pytest.approx(stroke - stop_m, abs=1e-3 * stroke)


def test_stops_on_rail_tabulated_cord():
    """Constant thrust, no aero: the cradle stops where the net work ∫ net(s) ds returns to zero."""
    b, path, stroke, alpha, mu, m, thrust, n = 8.0, 14.5, 5.0, math.radians(35.0), 0.3, 70.0, 100.0, 1
    force = RUBBER_FORCE_N * 0.55
    launch = _launch(ForceCurve.from_points(RUBBER_STRAIN, force), count=n, cord_length_m=b,
                     cord_path_length_m=path, stroke_m=stroke, elevation_rad=alpha, friction=mu, thrust_n=thrust)
    antiderivative = PchipInterpolator(RUBBER_STRAIN, force).antiderivative()
    eps0 = (path - b) / b
    resist = _resistance_n(m, alpha, mu)

    def net_work_j(s):
        # ∫0^s n·F(ε(s')) ds' with dε = −ds'/b, plus thrust, minus gravity and friction.
        return n * b * (antiderivative(eps0) - antiderivative(eps0 - s / b)) + (thrust - resist) * s

    assert n * float(PchipInterpolator(RUBBER_STRAIN, force)(eps0)) + thrust > resist  # it starts
    assert net_work_j(stroke) < 0  # and cannot finish
    stop_m = brentq(net_work_j, 1e-3, stroke)
    with pytest.raises(LaunchError) as info:
        simulate(launch)
    assert info.value.reason == "stops_on_rail"
    reached, _, shortfall = _numbers(rf"stops {NUMBER} m along the {NUMBER} m stroke, {NUMBER} m short",
                                     str(info.value))
    assert reached == pytest.approx(stop_m, abs=1e-3 * stroke)
    assert shortfall == pytest.approx(stroke - stop_m, abs=1e-3 * stroke)


# --- elongation_out_of_range ----------------------------------------------------------------

def test_start_strain_above_100_percent():
    launch = _launch(ForceCurve.linear(0.0, 2000.0), cord_path_length_m=16.4)  # ε0 = 8.4/8 = 1.05
    with pytest.raises(LaunchError) as info:
        simulate(launch)
    error = info.value
    assert error.reason == "elongation_out_of_range"
    start_pct, limit_pct, excess_pct = _numbers(
        rf"start elongation {NUMBER}% exceeds the cord's limit {NUMBER}% by {NUMBER}%", str(error))
    assert (start_pct, limit_pct, excess_pct) == pytest.approx((105.0, 100.0, 5.0), abs=0.006)
    assert error.details["start_elongation"] == pytest.approx(1.05, rel=1e-12)


def test_start_strain_above_100_percent_even_with_data_beyond():
    """Never above 100 %, whatever the curve's data cover."""
    curve = ForceCurve.from_points([0.0, 0.5, 1.0, 1.5], [0.0, 800.0, 1300.0, 2200.0])
    with pytest.raises(LaunchError) as info:
        simulate(_launch(curve, cord_path_length_m=16.0, roller_travel_m=0.5, roller_m=0.2))  # ε0 = 1.05
    assert info.value.reason == "elongation_out_of_range"
    assert "exceeds the cord's limit 100%" in str(info.value)


def test_start_strain_above_the_cords_own_limit():
    with pytest.raises(LaunchError) as info:
        simulate(_launch(ForceCurve.linear(0.0, 2000.0), cord_path_length_m=15.6, strain_limit=0.9))
    assert info.value.reason == "elongation_out_of_range"
    start_pct, limit_pct, excess_pct = _numbers(
        rf"start elongation {NUMBER}% exceeds the cord's limit {NUMBER}% by {NUMBER}%", str(info.value))
    assert (start_pct, limit_pct, excess_pct) == pytest.approx((95.0, 90.0, 5.0), abs=0.006)


@pytest.mark.parametrize("path_m, label, strain, gap", [
    (15.6, "start", 0.95, 0.05),    # ε0 = 0.95 > data max 0.9
    (13.4, "end", 0.05, 0.05),      # εL = (13.4 − 5 − 8)/8 = 0.05 < data min 0.1
])
def test_strain_outside_tabulated_data(path_m, label, strain, gap):
    launch = _launch(ForceCurve.from_points(RUBBER_STRAIN, RUBBER_FORCE_N * 3), cord_path_length_m=path_m)
    with pytest.raises(LaunchError) as info:
        simulate(launch)
    error = info.value
    assert error.reason == "elongation_out_of_range"
    value_pct, lo_pct, hi_pct, gap_pct = _numbers(
        rf"{label} elongation {NUMBER}% lies outside the cord curve's data \[{NUMBER}%, {NUMBER}%\] by {NUMBER}%",
        str(error))
    assert (value_pct, lo_pct, hi_pct, gap_pct) == pytest.approx((100 * strain, 10.0, 90.0, 100 * gap), abs=0.006)
    assert error.details["elongation"] == pytest.approx(strain, rel=1e-12)


def test_strain_at_the_data_edges_is_accepted():
    """ε0 = 0.9 and εL = 0.275 exactly at/inside the data: launches (control for the cases above)."""
    launch = _launch(ForceCurve.from_points(RUBBER_STRAIN, RUBBER_FORCE_N * 3), cord_path_length_m=15.2)
    result = simulate(launch)
    assert result.start_elongation == pytest.approx(0.9, abs=1e-12)
    assert result.exit_speed_m_s > 0


# --- invalid_input ----------------------------------------------------------------------------

_CURVE = ForceCurve.linear(330.0, 979.2)


@pytest.mark.parametrize("build, field", [
    (lambda: Vehicle(-70.0), "vehicle.uav_mass_kg"),
    (lambda: Vehicle(0.0), "vehicle.uav_mass_kg"),
    (lambda: Vehicle(float("nan")), "vehicle.uav_mass_kg"),
    (lambda: Vehicle(65.0, -5.0), "vehicle.cradle_mass_kg"),
    (lambda: Vehicle(65.0, 5.0, -0.1), "vehicle.friction_coefficient"),
    (lambda: Vehicle(65.0, 5.0, 0.1, wing_area_m2=-1.0), "vehicle.wing_area_m2"),
    (lambda: Thrust(-250.0), "thrust.static_n"),
    (lambda: Thrust(250.0, 0.0), "thrust.zero_thrust_speed_m_s"),
    (lambda: Rail(0.0, 0.175, 14.5), "rail.stroke_m"),
    (lambda: Rail(5.0, math.radians(46.0), 14.5), "rail.elevation_rad"),
    (lambda: Rail(5.0, -0.01, 14.5), "rail.elevation_rad"),
    (lambda: Rail(5.0, 0.175, 4.0), "rail.cord_path_length_m"),
    (lambda: Rail(5.0, 0.175, 14.5, -0.1), "rail.roller_travel_m"),
    (lambda: CordSet(_CURVE, 0, 8.0), "cord_set.count"),
    (lambda: CordSet(_CURVE, 4, -8.0), "cord_set.length_m"),
    (lambda: CordSet(_CURVE, 4, 8.0, strain_limit=1.2), "cord_set.strain_limit"),
    (lambda: CordSet(_CURVE, 4, 8.0, force_scale=0.0), "cord_set.force_scale"),
    (lambda: Launch(Vehicle(65.0, 5.0), Rail(5.0, 0.175, 14.5, 0.5), CordSet(_CURVE, 4, 8.0), -0.1),
     "launch.roller_displacement_m"),
])
def test_invalid_input(build, field):
    with pytest.raises(LaunchError) as info:
        build()
    assert info.value.reason == "invalid_input"
    assert info.value.details["field"] == field
    assert str(info.value).startswith(field)


def test_roller_displacement_beyond_travel_names_both_numbers():
    with pytest.raises(LaunchError) as info:
        Launch(Vehicle(65.0, 5.0), Rail(5.0, 0.175, 14.5, 0.5), CordSet(_CURVE, 4, 8.0), 0.6)
    assert info.value.reason == "invalid_input"
    displacement, travel = _numbers(rf"{NUMBER} m exceeds the rail's roller travel {NUMBER} m", str(info.value))
    assert (displacement, travel) == (0.6, 0.5)


def test_roller_displacement_at_full_travel_is_valid():
    launch = Launch(Vehicle(65.0, 5.0), Rail(5.0, 0.175, 13.5, 0.5), CordSet(_CURVE, 4, 8.0), 0.5)
    assert launch.start_strain == pytest.approx(6.5 / 8.0, abs=1e-15)


# --- the cord curve: range, PCHIP, symbolic form -------------------------------------------

POINT_SETS = {
    "rubber": (RUBBER_STRAIN, RUBBER_FORCE_N),
    "uneven_spacing": (np.array([0.0, 0.03, 0.25, 0.3, 0.72, 1.0]), np.array([0.0, 140.0, 600.0, 640.0, 1010.0, 1500.0])),
    "plateau": (np.array([0.0, 0.2, 0.4, 0.6, 0.8, 1.0]), np.array([0.0, 500.0, 700.0, 700.0, 900.0, 1400.0])),
    "non_monotone": (np.array([0.0, 0.25, 0.5, 0.75, 1.0]), np.array([100.0, 800.0, 700.0, 900.0, 850.0])),
    "end_slope_clipped": (np.array([0.0, 0.1, 0.6, 1.0]), np.array([0.0, 900.0, 1000.0, 400.0])),
    "two_points": (np.array([0.2, 0.8]), np.array([526.0, 1114.0])),
    "three_points": (np.array([0.1, 0.5, 0.9]), np.array([200.0, 820.0, 1250.0])),
}


def _dense(strain: np.ndarray) -> np.ndarray:
    return np.unique(np.concatenate([np.linspace(strain[0], strain[-1], 1201), strain]))


@pytest.mark.parametrize("name", POINT_SETS)
def test_from_points_matches_scipy_pchip(name):
    strain, force = POINT_SETS[name]
    curve = ForceCurve.from_points(strain, force)
    reference = PchipInterpolator(strain, force)
    eps = _dense(strain)
    scale = float(np.max(np.abs(force)))
    assert_allclose(curve.force_n(eps), reference(eps), rtol=1e-12, atol=1e-12 * scale)
    assert_allclose(curve.stiffness_n(eps), reference.derivative()(eps), rtol=1e-12,
                    atol=1e-12 * scale / (strain[-1] - strain[0]))
    assert_allclose(curve.antiderivative_n(eps), reference.antiderivative()(eps), rtol=1e-12,
                    atol=1e-12 * scale * (strain[-1] - strain[0]))
    lo, hi = strain[0] + 0.13 * np.ptp(strain), strain[-1] - 0.07 * np.ptp(strain)
    assert_allclose(curve.work_per_unit_length_n(lo, hi), reference.integrate(lo, hi), rtol=1e-12)


@pytest.mark.parametrize("name", POINT_SETS)
def test_symbolic_curve_matches_numeric(name):
    strain, force = POINT_SETS[name]
    curve = ForceCurve.from_points(strain, force)
    eps = _dense(strain)
    for slots in (curve.segment_count, curve.segment_count + 3):
        e = ca.SX.sym("strain")
        p = ca.SX.sym("p", curve_parameter_count(slots))
        function = ca.Function("force", [e, p], [piecewise_cubic_symbolic(e, p, slots)])
        evaluate = function.map(len(eps))
        symbolic = np.asarray(evaluate(eps.reshape(1, -1), np.tile(curve.parameter_vector(slots), (len(eps), 1)).T)).ravel()
        assert_allclose(symbolic, curve.force_n(eps), rtol=1e-9, atol=1e-9 * float(np.max(np.abs(force))))


def test_symbolic_curve_continues_linearly_beyond_the_data():
    strain, force = POINT_SETS["rubber"]
    curve = ForceCurve.from_points(strain, force)
    reference = PchipInterpolator(strain, force)
    slope = reference.derivative()
    e = ca.SX.sym("strain")
    p = ca.SX.sym("p", curve_parameter_count(curve.segment_count + 2))
    function = ca.Function("force", [e, p], [piecewise_cubic_symbolic(e, p, curve.segment_count + 2)])
    params = curve.parameter_vector(curve.segment_count + 2)
    for eps in (strain[-1] + 0.05, strain[-1] + 0.3):
        expected = reference(strain[-1]) + slope(strain[-1]) * (eps - strain[-1])
        assert float(function(eps, params)) == pytest.approx(float(expected), rel=1e-9)
    for eps in (strain[0] - 0.02, strain[0] - 0.1):
        expected = reference(strain[0]) + slope(strain[0]) * (eps - strain[0])
        assert float(function(eps, params)) == pytest.approx(float(expected), rel=1e-9)


@pytest.mark.parametrize("method", ["force_n", "stiffness_n", "antiderivative_n"])
@pytest.mark.parametrize("strain", [0.1 - 1e-6, 0.9 + 1e-6, -0.5, 1.2])
def test_curve_refuses_to_evaluate_outside_its_data(method, strain):
    curve = ForceCurve.from_points(RUBBER_STRAIN, RUBBER_FORCE_N)
    with pytest.raises(CurveRangeError) as info:
        getattr(curve, method)(strain)
    error = info.value
    assert isinstance(error, ValueError)
    assert (error.strain, error.strain_min, error.strain_max) == (strain, 0.1, 0.9)
    side = "below" if strain < 0.1 else "above"
    gap = 0.1 - strain if strain < 0.1 else strain - 0.9
    value, lo, hi, reported_gap = _numbers(rf"strain {NUMBER} is {side} the curve's data range "
                                           rf"\[{NUMBER}, {NUMBER}\] by {NUMBER}", str(error))
    assert (value, lo, hi, reported_gap) == pytest.approx((strain, 0.1, 0.9, gap), abs=6e-5)


def test_curve_refuses_arrays_with_one_strain_outside():
    curve = ForceCurve.linear(0.0, 1000.0, 0.0, 1.0)
    with pytest.raises(CurveRangeError):
        curve.force_n(np.array([0.2, 0.5, 1.01]))
    with pytest.raises(CurveRangeError):
        curve.work_per_unit_length_n(-0.01, 0.5)


def test_curve_accepts_the_data_edges():
    curve = ForceCurve.from_points(RUBBER_STRAIN, RUBBER_FORCE_N)
    assert_allclose(curve.force_n(np.array([0.1, 0.9])), [300.0, 1290.0], rtol=1e-15)
    assert curve.force_n(0.9 + 1e-10) == pytest.approx(1290.0, rel=1e-12)  # within RANGE_TOLERANCE
