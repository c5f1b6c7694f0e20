"""Properties of ``size_catapult`` on hypothesis-generated valid requests.

Generated: vehicle (mass, cradle, friction), thrust of every kind (none,
constant, linear T0·(1 − v/v0)), aero (wing area, drag, lift with its
unloading of the cradle) or none, rails (stroke, elevation, cord path, roller
travel), cords (built-in catalogue entries, and generated tabulated cords
with or without mass per metre, unloading branch and rated load), cord mass
in the model or not, a fixed or free cord length, every objective, derating,
and sometimes a per-request time limit. For each:

* no exception escapes ``size_catapult``;
* every feasible answer (best and alternatives) passes an independent
  re-simulation: the force model of the brief restated here and integrated by
  scipy's DOP853 to s = L (PCHIP on the cord's points by scipy, not the
  catalogue's curve code), within :data:`VERIFY_RTOL` on exit speed and peak
  acceleration and :data:`VERIFY_STRAIN_TOL` on the elongation window, and
  inside the roller travel and the rated load;
* every infeasible answer carries a diagnosis with a non-empty ``binding``
  and ``message``;
* the time limit holds: the work the search did (what the limit counts,
  ``solver.work``: exact, so the check does not depend on the machine's
  load) is at most the limit plus the overrun allowance below (the search
  checks its budget before every NLP solve, and the piece of work in
  flight finishes). The CPU time past the limit is recorded beside it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from scipy.interpolate import PchipInterpolator

from catalog.cord import Cord
from catalog.curves import ForceCurve
from catalog.loader import builtin_catalog
from solver import work
from solver.domain import Rail, Thrust, Vehicle
from solver.sizing import VERIFY_RTOL, VERIFY_STRAIN_TOL, DesignProblem, Objective, Requirements, size_catapult
from tests.reliability.conftest import record

G = 9.81
CI_EXAMPLES = 400
FULL_EXAMPLES = 2000
#: Integration slack of the reference itself (DOP853 at rtol 1e-10; the peak is sampled on 4001 points).
REFERENCE_RTOL = 2e-6
#: How far past ``time_limit_s`` (seconds of the search's work, ``solver.work``) an answer may come [s]: the NLP
#: solve in flight when the budget runs out (at most 200 iterations of the 12-step NLP: 85 ms of work at the
#: unit costs of solver.work), and the re-simulations of what was found (about 4 ms of work each). Exact now, so
#: tighter than the 2.5 s of CPU time it was: 400 requests overran by at most 13 ms of work.
OVERRUN_ALLOWANCE_S = 0.5

BUILTIN = builtin_catalog()
BUILTIN_IDS = sorted(BUILTIN.ids)


# -- generated requests -------------------------------------------------------------------------------
@st.composite
def tabulated_cord(draw, index: int) -> Cord:
    """A rubber-like cord: 2–6 strain points, force rising with strain; optionally an unloading branch."""
    count = draw(st.integers(2, 6))
    lo = draw(st.floats(0.0, 0.3))
    hi = draw(st.floats(lo + 0.5, 1.0))
    strains = np.linspace(lo, hi, count)
    base = draw(st.floats(50.0, 1500.0))
    stiffness = draw(st.floats(100.0, 4000.0))
    bend = draw(st.floats(-0.3, 0.6))
    forces = base + stiffness * (strains - lo) * (1 + bend * (strains - lo))
    forces = np.maximum.accumulate(forces) + np.arange(count) * 1.0          # strictly rising
    loading = ForceCurve.from_points(strains, forces)
    unloading = None
    if draw(st.booleans()):
        loss = draw(st.floats(0.02, 0.2))
        unloading = ForceCurve.from_points(strains, forces * (1 - loss))
    mass = draw(st.one_of(st.none(), st.floats(0.02, 0.6)))
    rated = draw(st.one_of(st.none(), st.floats(float(forces[-1]) * 0.8, float(forces[-1]) * 3)))
    window_lo = draw(st.floats(lo, lo + 0.1))
    window_hi = draw(st.floats(min(max(window_lo + 0.4, hi - 0.1), hi), hi))   # rounding may put lo+0.4 past hi
    return Cord(id=f"gen-{index}", loading=loading, unloading=unloading, mass_kg_per_m=mass, rated_load_n=rated,
                min_elongation=window_lo, max_elongation=window_hi, diameter_mm=draw(st.floats(5.0, 30.0)))


@st.composite
def cords(draw) -> tuple[Cord, ...]:
    chosen = draw(st.lists(st.sampled_from(BUILTIN_IDS), min_size=0, max_size=3, unique=True))
    out = [BUILTIN.get(cord_id) for cord_id in chosen]
    for i in range(draw(st.integers(0 if out else 1, 2))):
        out.append(draw(tabulated_cord(i)))
    return tuple(out)


@st.composite
def thrust(draw) -> Thrust:
    kind = draw(st.sampled_from(["none", "constant", "linear"]))
    if kind == "none":
        return Thrust(0.0)
    static = draw(st.floats(10.0, 600.0))
    return Thrust(static, draw(st.floats(15.0, 90.0)) if kind == "linear" else None)


@st.composite
def problems(draw) -> DesignProblem:
    aero = draw(st.booleans())
    vehicle = Vehicle(
        uav_mass_kg=draw(st.floats(3.0, 100.0)), cradle_mass_kg=draw(st.floats(0.0, 20.0)),
        friction_coefficient=draw(st.floats(0.0, 0.3)), thrust=draw(thrust()),
        wing_area_m2=draw(st.floats(0.1, 4.0)) if aero else 0.0,
        drag_coefficient=draw(st.floats(0.0, 0.15)) if aero else 0.0,
        lift_coefficient=draw(st.floats(0.0, 1.4)) if aero else 0.0,
        air_density_kg_m3=draw(st.floats(0.9, 1.3)))
    stroke = draw(st.floats(1.5, 9.0))
    lo = draw(st.floats(0.0, 0.25))
    hi = draw(st.floats(max(lo + 0.4, 0.55), 1.0))
    # Mostly a cord path that leaves the window (here as the built-in cords' 20-80 % cuts it) some lengths:
    # b >= L/(hi - lo) and b <= (P0 + 2·d - L)/(1 + lo); sometimes not.
    lo_cut, hi_cut = max(lo, 0.2), min(hi, 0.8)
    path = stroke * (1.0 + (1.0 + lo_cut) / (hi_cut - lo_cut)) * draw(st.floats(0.9, 1.8))
    rail = Rail(stroke_m=stroke, elevation_rad=math.radians(draw(st.floats(0.0, 35.0))),
                cord_path_length_m=max(path, stroke + 0.5), roller_travel_m=draw(st.sampled_from([0.0, 0.3, 1.0, 2.0])))
    requirements = Requirements(speed_margin=draw(st.floats(0.0, 0.3)),
                                max_acceleration_g=draw(st.floats(3.0, 25.0)),
                                min_elongation=lo, max_elongation=hi)
    fixed = None
    if draw(st.booleans()):
        b_lo = max(stroke / (hi - lo), rail.cord_path_length_m / (1 + hi))
        b_hi = (rail.cord_path_length_m + 2 * rail.roller_travel_m - stroke) / (1 + lo)
        fixed = draw(st.floats(0.9 * min(b_lo, b_hi), 1.05 * max(b_lo, b_hi)))
    return DesignProblem(
        vehicle=vehicle, rail=rail, stall_speed_m_s=draw(st.floats(8.0, 24.0)), cords=draw(cords()),
        requirements=requirements, objective=draw(st.sampled_from(list(Objective))),
        max_cords=draw(st.integers(1, 16)), cord_length_m=fixed, alternatives=draw(st.integers(0, 2)),
        include_cord_mass=draw(st.booleans()), derating=draw(st.sampled_from([1.0, 1.0, 0.85, 1.1])),
        time_limit_s=draw(st.sampled_from([None, None, 0.005, 0.02, 0.05, 0.3, 1.0])))


# -- the independent reference ---------------------------------------------------------------------
def curve_points(curve: ForceCurve) -> tuple[np.ndarray, np.ndarray]:
    """The tabulated points a curve was built from: its break points and the force at each."""
    x = np.asarray(curve.breakpoints, dtype=float)
    c = np.asarray(curve.coefficients, dtype=float)
    h = x[-1] - x[-2]
    last = c[-1, 0] + c[-1, 1] * h + c[-1, 2] * h**2 + c[-1, 3] * h**3
    return x, np.append(c[:, 0], last)


@dataclass
class Replay:
    exit_speed_m_s: float
    peak_acceleration_g: float
    start_strain: float
    end_strain: float
    max_cord_force_n: float


def replay(problem: DesignProblem, cord: Cord, count: int, length_m: float, roller_m: float) -> Replay:
    """Brief section 2 from scratch: m_eff·dv/dt = n·F(ε) + T(v) − m·g·sin α − μ·N(v) − D(v), to s = L."""
    veh, rail = problem.vehicle, problem.rail
    x, y = curve_points(cord.unloading if cord.unloading is not None else cord.loading)
    scale = problem.derating          # no temperature in these requests
    force = PchipInterpolator(x, y * scale, extrapolate=True)
    m = veh.uav_mass_kg + veh.cradle_mass_kg
    cord_mass = count * length_m * (cord.mass_kg_per_m or 0.0) if problem.include_cord_mass else 0.0
    m_eff = m + cord_mass / 3.0
    start_path = rail.cord_path_length_m + 2.0 * roller_m
    L, weight = rail.stroke_m, m * G
    half_rho_s = 0.5 * veh.air_density_kg_m3 * veh.wing_area_m2
    static, v_zero = veh.thrust.static_n, veh.thrust.zero_thrust_speed_m_s

    def strain(s):
        return (start_path - s - length_m) / length_m

    def accel(s, v):                  # floats, or arrays of samples
        thrust_n = static if v_zero is None else static * (1.0 - v / v_zero)
        normal = np.maximum(weight * math.cos(rail.elevation_rad) - half_rho_s * v * v * veh.lift_coefficient, 0.0)
        net = (count * force(strain(s)) + thrust_n - weight * math.sin(rail.elevation_rad)
               - veh.friction_coefficient * normal - half_rho_s * v * v * veh.drag_coefficient)
        return net / m_eff

    def end(t, state):
        return state[0] - L

    end.terminal, end.direction = True, 1
    sol = solve_ivp(lambda t, q: [q[1], accel(q[0], q[1])], (0.0, 60.0), [0.0, 0.0], method="DOP853",
                    rtol=1e-10, atol=1e-12, events=end, dense_output=True)
    assert sol.status == 1, f"the reference launch never reaches the rail end: {sol.message}"
    t_end = float(sol.t_events[0][0])
    grid = np.linspace(0.0, t_end, 4001)
    states = sol.sol(grid)
    # At release the cords are at rest: the first acceleration is over the UAV + cradle alone.
    peak = max(max(accel(states[0], states[1])), accel(0.0, 0.0) * m_eff / m) / G
    strains = strain(np.array([0.0, L]))
    return Replay(exit_speed_m_s=float(sol.y_events[0][0][1]), peak_acceleration_g=peak,
                  start_strain=float(strains[0]), end_strain=float(strains[1]),
                  max_cord_force_n=float(force(strains[0])))


def window(problem: DesignProblem, cord: Cord) -> tuple[float, float]:
    """The elongation window: the request's ∩ the cord's ∩ the curve's data ∩ the strain limit."""
    x, _ = curve_points(cord.unloading if cord.unloading is not None else cord.loading)
    req = problem.requirements
    return (max(req.min_elongation, cord.min_elongation, x[0]),
            min(req.max_elongation, cord.max_elongation, x[-1], cord.strain_limit))


def check_answer(problem: DesignProblem) -> str:
    started, work_started_us = time.thread_time(), work.done_us()
    outcome = size_catapult(problem)                        # nothing may escape
    cpu_s = time.thread_time() - started
    work_s = (work.done_us() - work_started_us) * 1e-6
    record("solver properties: requests sized", 1)
    if problem.time_limit_s is not None:
        record("solver properties: requests with a time limit", 1)
        record("solver properties: requests stopped by their time limit", int(outcome.stats.timed_out))
        record("solver properties: worst work past the time limit [s of reference work]",
               round(work_s - problem.time_limit_s, 3), "max")
        record("solver properties: worst CPU time past the time limit [s]",
               round(cpu_s - problem.time_limit_s, 3), "max")
        assert work_s <= problem.time_limit_s + OVERRUN_ALLOWANCE_S, (work_s, cpu_s, outcome.stats)
    if not outcome.success:
        record("solver properties: infeasible answers", 1)
        assert outcome.best is None and outcome.status in ("infeasible", "time_limit")
        diagnosis = outcome.diagnosis
        assert diagnosis is not None, "an infeasible answer must say why"
        assert diagnosis.binding and all(isinstance(b, str) and b for b in diagnosis.binding), diagnosis
        assert diagnosis.message.strip(), diagnosis
        return outcome.status
    record("solver properties: feasible answers", 1)
    assert outcome.status in ("optimal", "feasible") and outcome.diagnosis is None
    required = problem.required_speed_m_s
    a_max = problem.requirements.max_acceleration_g
    by_id = {cord.id: cord for cord in problem.cords}
    for candidate in [outcome.best, *outcome.alternatives]:
        d = candidate.design
        cord = by_id[d.cord_id]
        assert 1 <= d.count <= problem.max_cords
        if problem.cord_length_m is not None:
            assert d.cord_length_m == pytest.approx(problem.cord_length_m, rel=1e-9)
        assert -1e-12 <= d.roller_displacement_m <= problem.rail.roller_travel_m + 1e-9
        ref = replay(problem, cord, d.count, d.cord_length_m, d.roller_displacement_m)
        record("solver properties: designs re-simulated", 1)
        tol = VERIFY_RTOL + REFERENCE_RTOL
        where = f"{d} for {problem}"
        assert ref.exit_speed_m_s >= required * (1 - tol), f"exit {ref.exit_speed_m_s} < {required}: {where}"
        assert ref.peak_acceleration_g <= a_max * (1 + tol), f"peak {ref.peak_acceleration_g} > {a_max}: {where}"
        lo, hi = window(problem, cord)
        assert ref.end_strain >= lo - VERIFY_STRAIN_TOL, f"end strain {ref.end_strain} < {lo}: {where}"
        assert ref.start_strain <= hi + VERIFY_STRAIN_TOL, f"start strain {ref.start_strain} > {hi}: {where}"
        if cord.rated_load_n is not None:
            assert ref.max_cord_force_n <= cord.rated_load_n * (1 + tol), where
        # What the solver reports agrees with the reference.
        perf = candidate.performance
        assert perf.exit_speed_m_s == pytest.approx(ref.exit_speed_m_s, rel=1e-5), where
        assert perf.peak_acceleration_g == pytest.approx(ref.peak_acceleration_g, rel=1e-4), where
    return outcome.status


@settings(max_examples=CI_EXAMPLES, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(problems())
def test_sizing_properties(problem):
    check_answer(problem)


@pytest.mark.slow
@settings(max_examples=FULL_EXAMPLES, deadline=None, suppress_health_check=list(HealthCheck))
@given(problems())
def test_sizing_properties_many(problem):
    check_answer(problem)
