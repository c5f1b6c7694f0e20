"""Simulate one launch: exit speed, times, accelerations, energies (brief section 3).

The launch time ``t_F`` is found by Newton's method on ``s(t_F) = L`` over the
fixed RK4 grid of :mod:`solver.integrator`, so the last grid point lies on the
rail end. Configurations that cannot launch raise :class:`LaunchError`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
from scipy.optimize import minimize_scalar

from catalog.curves import segment_slot
from solver.domain import G, Launch, LaunchError
from solver.forces import forces_at, pack_parameters, parameter_count
from solver.integrator import END_OUTPUTS, GRID_OUTPUTS, end_state_function, launch_function
from solver.numeric_function import NumericFunction
from solver import work
from solver.per_thread import per_thread

#: RK4 steps of the reference simulation; the closed form is matched to ~1e-10 with it.
DEFAULT_STEPS = 120

#: Work–energy residual above which the integration is not trusted [-].
RESIDUAL_LIMIT = 1e-6

#: Mechanical advantage of the winch when none is stated: the crew hauls the cradle line directly [-].
DEFAULT_WINCH_MECHANICAL_ADVANTAGE = 1.0


@dataclass
class EnergyBalance:
    """Paper eq. 18–23: cord + thrust work = kinetic + gravity + friction + drag (+ cord kinetic) [J]."""

    cord_work_j: float
    thrust_work_j: float
    gravity_work_j: float
    friction_work_j: float
    drag_work_j: float
    kinetic_energy_j: float
    cord_kinetic_energy_j: float

    @property
    def relative_residual(self) -> float:
        supplied = self.cord_work_j + self.thrust_work_j
        spent = (self.kinetic_energy_j + self.cord_kinetic_energy_j + self.gravity_work_j
                 + self.friction_work_j + self.drag_work_j)
        return abs(supplied - spent) / max(abs(self.cord_work_j) + abs(self.thrust_work_j), 1e-300)


@dataclass
class Trajectory:
    """Time histories on the integration grid (the last point is the rail end)."""

    time_s: np.ndarray
    travel_m: np.ndarray
    speed_m_s: np.ndarray
    acceleration_g: np.ndarray
    cord_force_per_cord_n: np.ndarray
    normal_force_n: np.ndarray
    strain: np.ndarray


@dataclass
class LaunchResult:
    """Performance of one launch (brief section 3). Accelerations in g = 9.81 m/s²."""

    exit_speed_m_s: float
    launch_time_s: float
    initial_acceleration_g: float
    final_acceleration_g: float
    peak_acceleration_g: float
    start_elongation: float
    end_elongation: float
    max_cord_force_n: float
    stored_energy_j: float
    lift_off_before_rail_end: bool
    lift_off_travel_m: float | None
    effective_mass_kg: float
    cords_mass_kg: float
    cord_mass_included: bool
    energy: EnergyBalance
    trajectory: Trajectory
    exit_speed_without_cord_mass_m_s: float | None = None
    warnings: list[str] = field(default_factory=list)
    #: Net force at release over the UAV + cradle alone (the cords are at rest then) [g]; the peak is at least this.
    release_acceleration_g: float = 0.0
    #: One cord's tension at lock on the loading branch (what a tension gauge reads after winching) [N].
    lock_tension_per_cord_n: float = 0.0
    #: The whole set's tension at lock, n × the per-cord figure [N].
    lock_tension_total_n: float = 0.0
    #: Load on the rear-roller carriage: both legs of every cord pull on it, 2·n·F at lock [N].
    rear_carriage_load_n: float = 0.0
    #: Force the crew applies at the winch to hold the cradle at lock (quasi-static haul: cords,
    #: less gravity's pull down the rail, plus friction) divided by ``winch_mechanical_advantage`` [N].
    winch_force_n: float = 0.0
    winch_mechanical_advantage: float = DEFAULT_WINCH_MECHANICAL_ADVANTAGE
    #: Travel at which an unlatched UAV's own lift exceeds its own weight's normal component [m]; None: not on the rail.
    separation_travel_m: float | None = None


@per_thread
def _force_function(segment_slots: int) -> NumericFunction:
    """``(s, v, p) -> (net force [N], effective mass [kg])`` from the shared force model."""
    s, v = ca.SX.sym("s"), ca.SX.sym("v")
    p = ca.SX.sym("p", parameter_count(segment_slots))
    f = forces_at(s, v, p, segment_slots)
    return NumericFunction(ca.Function("net_force", [s, v, p], [f.net_n, f.effective_mass_kg]))


def check_elongation(launch: Launch) -> None:
    """Raise unless the stroke keeps the cord within its data and its absolute limit."""
    cords = launch.cords
    eps0, eps_end = launch.start_strain, launch.end_strain
    if eps0 > cords.strain_limit + 1e-12:
        raise LaunchError(
            "elongation_out_of_range",
            f"start elongation {eps0:.2%} exceeds the cord's limit {cords.strain_limit:.0%} by "
            f"{eps0 - cords.strain_limit:.2%}: use a longer cord or less roller displacement",
            start_elongation=eps0, limit=cords.strain_limit,
        )
    curve = cords.curve
    for label, eps in (("start", eps0), ("end", eps_end)):
        if not curve.contains(eps):
            bound = curve.strain_min if eps < curve.strain_min else curve.strain_max
            raise LaunchError(
                "elongation_out_of_range",
                f"{label} elongation {eps:.2%} lies outside the cord curve's data "
                f"[{curve.strain_min:.2%}, {curve.strain_max:.2%}] by {abs(eps - bound):.2%}; "
                "the curve is not extrapolated: change the cord length or roller setting",
                elongation=eps, data_min=curve.strain_min, data_max=curve.strain_max,
            )


def linearised_launch_time(net0: float, net_end_static: float, stroke: float, mass: float) -> float:
    """Launch time [s] of a linearised launch (force falling linearly along the stroke)."""
    k = (net0 - net_end_static) / stroke
    if k <= 1e-9 * net0 / stroke:
        return math.sqrt(2.0 * stroke * mass / net0)
    omega = math.sqrt(k / mass)
    c = 1.0 - k * stroke / net0
    return (math.acos(max(c, -1.0)) if c > -1.0 else math.pi) / omega


def simulate(launch: Launch, n_steps: int = DEFAULT_STEPS,
             working_window: tuple[float, float] | None = None,
             compare_without_cord_mass: bool = True,
             launch_time_guess_s: float | None = None,
             winch_mechanical_advantage: float = DEFAULT_WINCH_MECHANICAL_ADVANTAGE) -> LaunchResult:
    """Integrate one launch from rest to the rail end.

    ``working_window`` (min, max elongation) only adds warnings;
    ``launch_time_guess_s`` (e.g. from the sizing NLP) saves Newton steps;
    ``winch_mechanical_advantage`` [-] divides the haul force into ``winch_force_n``. Raises
    :class:`LaunchError` when the cords cannot start the cradle, the cradle
    stops on the rail or the elongation leaves the curve or its limit.
    """
    if not (math.isfinite(winch_mechanical_advantage) and winch_mechanical_advantage > 0):
        raise LaunchError("invalid_input", f"simulate.winch_mechanical_advantage: must be finite and > 0 "
                          f"(got {winch_mechanical_advantage!r})", field="simulate.winch_mechanical_advantage")
    check_elongation(launch)
    work.charge_simulation()
    slots = segment_slot(launch.cords.curve.segment_count)
    p = pack_parameters(launch, slots)
    stroke = launch.rail.stroke_m
    net_fn = _force_function(slots)
    net0, m_eff = (float(x) for x in net_fn(0.0, 0.0, p))
    if net0 <= 0.0:
        raise LaunchError(
            "cannot_start",
            f"the cords cannot start the cradle: net force at release is {net0:.1f} N "
            f"(needs > 0); add {-net0:.1f} N of cord force at the start (more cords, more preload) "
            "or reduce mass, friction or elevation",
            net_force_n=net0,
        )
    net_end_static = float(net_fn(stroke, 0.0, p)[0])
    fn = LastCall(launch_function(n_steps, slots), n_steps)
    final_time = None
    if launch_time_guess_s is not None:
        found = _newton_from_guess(fn, end_state_function(n_steps, slots), p, stroke, launch_time_guess_s, n_steps)
        final_time = None if found is None else found[0]
    if final_time is None:
        final_time = find_launch_time(fn, p, stroke, linearised_launch_time(net0, net_end_static, stroke, m_eff))
    grid = dict(zip(GRID_OUTPUTS + END_OUTPUTS, (np.asarray(x).ravel() for x in fn(final_time, p))))
    # The grid's first acceleration is the release's (over UAV + cradle); the interpolation between grid
    # points needs the integrated one (over m_eff) as the speed's slope there.
    integrated = dict(grid, acceleration_m_s2=np.concatenate([[net0 / m_eff], grid["acceleration_m_s2"][1:]]))
    release_g = net0 / launch.vehicle.mass_kg / G
    peak_g = max(release_g, peak_acceleration_between_grid_points(
        integrated, lambda s, v: float(net_fn(s, v, p)[0]) / m_eff) / G)
    result = _result(launch, grid, final_time, m_eff, peak_g, working_window, n_steps, compare_without_cord_mass)
    result.release_acceleration_g = release_g
    add_crew_figures(result, launch, winch_mechanical_advantage)
    return result


def exit_speed(launch: Launch, launch_time_guess_s: float, n_steps: int = DEFAULT_STEPS) -> float:
    """:func:`simulate`'s exit speed of ``launch`` [m/s], for a launch already known to run.

    Newton from ``launch_time_guess_s`` on the launch's end alone (no grid, no figures): the same steps as
    the simulator's from that guess, so the same launch time and the same speed, bit for bit. Where it does not
    settle (a poor guess, a launch that does not start) the simulator answers, with its errors.
    """
    check_elongation(launch)
    slots = segment_slot(launch.cords.curve.segment_count)
    p = pack_parameters(launch, slots)
    if float(_force_function(slots)(0.0, 0.0, p)[0]) > 0.0:
        found = _newton_from_guess(None, end_state_function(n_steps, slots), p, launch.rail.stroke_m,
                                   launch_time_guess_s, n_steps)
        if found is not None:
            return found[1]
    return simulate(launch, n_steps, compare_without_cord_mass=False,
                    launch_time_guess_s=launch_time_guess_s).exit_speed_m_s


def add_crew_figures(result: LaunchResult, launch: Launch, winch_mechanical_advantage: float) -> None:
    """Fill in what the crew sets and sees: lock tensions, carriage load, winch force, separation."""
    cords, vehicle, rail = launch.cords, launch.vehicle, launch.rail
    per_cord = cords.lock_tension_per_cord_n(launch.start_strain)
    total = cords.count * per_cord
    alpha = rail.elevation_rad
    weight = vehicle.mass_kg * G
    # Hauled back slowly to the lock: gravity helps (down the rail), friction resists (up the rail).
    haul = max(total - weight * math.sin(alpha) + vehicle.friction_coefficient * weight * math.cos(alpha), 0.0)
    result.lock_tension_per_cord_n = per_cord
    result.lock_tension_total_n = total
    result.rear_carriage_load_n = 2.0 * total
    result.winch_mechanical_advantage = float(winch_mechanical_advantage)
    result.winch_force_n = haul / winch_mechanical_advantage
    result.separation_travel_m = separation_travel(result.trajectory, vehicle, alpha)
    if result.separation_travel_m is not None:
        result.warnings.append(
            f"an unlatched UAV leaves the cradle {result.separation_travel_m:.2f} m along the "
            f"{rail.stroke_m:.2f} m stroke: its own lift exceeds its own weight's normal component there")


def separation_travel(trajectory: Trajectory, vehicle, elevation_rad: float) -> float | None:
    """Travel [m] where the UAV's own lift first reaches its own weight's normal component, or None.

    The UAV alone (not UAV + cradle): an unlatched UAV leaves the cradle when
    ``½·ρ·v²·S·Cz ≥ m_UAV·g·cos α``. Linear in ``v²`` between grid points.
    """
    lift_per_v2 = 0.5 * vehicle.air_density_kg_m3 * vehicle.wing_area_m2 * vehicle.lift_coefficient
    if lift_per_v2 <= 0.0:
        return None
    v2_separation = vehicle.uav_mass_kg * G * math.cos(elevation_rad) / lift_per_v2
    v2, s = trajectory.speed_m_s**2, trajectory.travel_m
    past = np.flatnonzero(v2 >= v2_separation)
    if not past.size:
        return None
    j = int(past[0])
    if j == 0:
        return 0.0
    return float(s[j - 1] + (s[j] - s[j - 1]) * (v2_separation - v2[j - 1]) / (v2[j] - v2[j - 1]))


def peak_acceleration_between_grid_points(grid: dict, acceleration) -> float:
    """The largest acceleration [m/s²] along the launch, between grid points too.

    Where the peak is not at release (lift unloading the friction, say, puts a
    kink mid-stroke), the largest grid value can miss it by a step's worth of
    change. The states between the two neighbouring grid points are taken from
    cubic Hermite interpolation of the RK4 solution (travel with speed as its
    slope, speed with acceleration), and ``acceleration(s, v)`` from the force
    model is maximised over them.
    """
    a = grid["acceleration_m_s2"]
    k = int(np.argmax(a))
    if k == 0:
        # From rest the acceleration can only fall at first: thrust drops with speed, lift is still nil.
        return float(a[0])
    t, s, v = grid["time_s"], grid["travel_m"], grid["speed_m_s"]
    last = len(t) - 1

    def state(time: float) -> tuple[float, float]:
        j = min(max(int(np.searchsorted(t, time)) - 1, 0), last - 1)
        h = t[j + 1] - t[j]
        x = (time - t[j]) / h
        h00, h10, h01, h11 = 2 * x**3 - 3 * x**2 + 1, x**3 - 2 * x**2 + x, -2 * x**3 + 3 * x**2, x**3 - x**2
        return (h00 * s[j] + h10 * h * v[j] + h01 * s[j + 1] + h11 * h * v[j + 1],
                h00 * v[j] + h10 * h * a[j] + h01 * v[j + 1] + h11 * h * a[j + 1])

    lo, hi = float(t[k - 1]), float(t[min(k + 1, last)])
    best = minimize_scalar(lambda time: -acceleration(*state(time)), bounds=(lo, hi), method="bounded",
                           options={"xatol": 1e-9 * float(t[-1])})
    return max(float(a[k]), -float(best.fun))


def _stopped(travel, speed, stroke: float) -> LaunchError:
    reached = float(np.max(travel))
    return LaunchError(
        "stops_on_rail",
        f"the cradle stops {reached:.3f} m along the {stroke:.3f} m stroke, {stroke - reached:.3f} m short: "
        "the cords' force falls below gravity and friction before the rail end; add cords or preload",
        travel_reached_m=reached, shortfall_m=stroke - reached,
    )


class LastCall:
    """A launch function that remembers its last call: the search's final step is the answer's."""

    def __init__(self, fn: ca.Function, steps: int):
        self._fn = fn
        self._steps = steps     # RK4 steps of one call: the work each integration charges (solver.work)
        self._key = None
        self._out = None

    def __call__(self, final_time: float, p: np.ndarray):
        key = (float(final_time), id(p))
        if key != self._key:
            self._key, self._out = key, self._fn(final_time, p)
            work.charge_integration(self._steps)
        return self._out


#: Residual of ``s(t_F) = L`` (relative to the stroke) below which the simulator's Newton expects its next step to
#: be the answer, and so evaluates it with the grid: one quadratic step from here lands far inside 1e-13 [-].
GRID_NEXT_RTOL = 1e-8


def _newton_from_guess(fn: LastCall | None, end: ca.Function, p: np.ndarray, stroke: float, guess: float,
                       n_steps: int) -> tuple[float, float] | None:
    """Newton on ``s(t_F) = L`` from a close guess: ``(t_F, v(t_F))``, or None if it does not converge cleanly.

    ``end``: the launch's end alone (:func:`~solver.integrator.end_state_function`, the same graph as ``fn``'s,
    so the same figures), for the steps whose grid is not wanted. The step expected to be the last is taken with
    ``fn`` (where given), whose outputs the simulator then reads again at no cost (:class:`LastCall`).
    """
    tf = guess
    with_grid = False
    for _ in range(8):
        if with_grid and fn is not None:
            out = fn(tf, p)
            s_end, v_end = float(out[1][-1]), float(out[2][-1])
        else:
            s_end, v_end = (float(x) for x in end(tf, p))
            work.charge_integration(n_steps)
        if not v_end > 0:
            return None
        residual = s_end - stroke
        if abs(residual) <= 1e-13 * stroke:
            return tf, v_end
        with_grid = abs(residual) <= GRID_NEXT_RTOL * stroke
        tf -= residual / v_end
        if not tf > 0:
            return None
    return None


def find_launch_time(fn: LastCall, p: np.ndarray, stroke: float, guess: float) -> float:
    """The ``t_F`` with ``s(t_F) = L`` on the RK4 grid, bracketed first, then Newton."""
    horizon = 1.5 * guess
    for _ in range(40):
        out = fn(horizon, p)
        t, s, v = (np.asarray(out[i]).ravel() for i in range(3))
        moving = v[1:] > 0
        first_past = np.flatnonzero(s >= stroke)
        if first_past.size:
            i = int(first_past[0])
            if not np.all(moving[: i - 1]):
                raise _stopped(s[:i], v[:i], stroke)
            lo, hi = float(t[i - 1]), float(t[i])
            # Start Newton from the linear interpolation of the crossing.
            start = lo + (hi - lo) * (stroke - float(s[i - 1])) / (float(s[i]) - float(s[i - 1]))
            break
        if not np.all(moving):
            raise _stopped(s, v, stroke)
        horizon *= 2.0
    else:
        raise LaunchError("stops_on_rail", "the cradle does not reach the rail end in any reasonable time",
                          travel_reached_m=float(np.max(s)))
    tf = start
    for _ in range(60):
        out = fn(tf, p)
        s_end, v_end = float(out[1][-1]), float(out[2][-1])
        residual = s_end - stroke
        if residual > 0:
            hi = min(hi, tf)
        else:
            lo = max(lo, tf)
        if abs(residual) <= 1e-13 * stroke:
            return tf
        step = residual / v_end if v_end > 0 else math.inf
        candidate = tf - step
        tf = candidate if lo < candidate < hi else 0.5 * (lo + hi)
        if hi - lo <= 1e-15 * hi:
            return tf
    return tf


def _result(launch: Launch, g: dict, final_time: float, m_eff: float, peak_g: float,
            working_window, n_steps: int, compare_without_cord_mass: bool) -> LaunchResult:
    cords, vehicle, rail = launch.cords, launch.vehicle, launch.rail
    speed = g["speed_m_s"]
    if np.any(speed[1:-1] <= 0.0):
        raise _stopped(g["travel_m"], speed, rail.stroke_m)
    eps0, eps_end = launch.start_strain, launch.end_strain
    stored = cords.count * cords.length_m * cords.force_scale * cords.curve.work_per_unit_length_n(eps_end, eps0)
    v_end = float(speed[-1])
    cords_mass = cords.cords_mass_kg
    moving_cord_mass = m_eff - vehicle.mass_kg
    energy = EnergyBalance(
        cord_work_j=stored,
        thrust_work_j=float(g["thrust_work_j"][0]),
        gravity_work_j=vehicle.mass_kg * G * rail.stroke_m * math.sin(rail.elevation_rad),
        friction_work_j=float(g["friction_work_j"][0]),
        drag_work_j=float(g["drag_work_j"][0]),
        kinetic_energy_j=0.5 * vehicle.mass_kg * v_end**2,
        cord_kinetic_energy_j=0.5 * moving_cord_mass * v_end**2,
    )
    accel_g = g["acceleration_m_s2"] / G
    normal = g["normal_force_n"]
    lifted = np.flatnonzero(normal[:-1] <= 0.0)
    warnings: list[str] = []
    if lifted.size:
        warnings.append(f"lift exceeds weight: the UAV lifts off the cradle {g['travel_m'][lifted[0]]:.2f} m "
                        f"along the {rail.stroke_m:.2f} m stroke")
    if working_window is not None:
        lo, hi = working_window
        if eps_end < lo - 1e-12 or eps0 > hi + 1e-12:
            warnings.append(f"cords run from {eps0:.2%} down to {eps_end:.2%} elongation: outside the "
                            f"{lo:.0%}–{hi:.0%} working window")
    if float(accel_g[-1]) < 0.0:
        warnings.append(f"the cradle is decelerating at the rail end ({float(accel_g[-1]):.2f} g): "
                        "the cords are slack relative to the load; more preload would add speed")
    residual = energy.relative_residual
    if residual > RESIDUAL_LIMIT:
        warnings.append(f"work–energy residual {residual:.1e} exceeds {RESIDUAL_LIMIT:.0e}: refine the integration")
    result = LaunchResult(
        exit_speed_m_s=v_end,
        launch_time_s=float(final_time),
        initial_acceleration_g=float(accel_g[0]),
        final_acceleration_g=float(accel_g[-1]),
        peak_acceleration_g=peak_g,
        start_elongation=eps0,
        end_elongation=eps_end,
        max_cord_force_n=float(np.max(g["cord_force_per_cord_n"])),
        stored_energy_j=stored,
        lift_off_before_rail_end=bool(lifted.size),
        lift_off_travel_m=float(g["travel_m"][lifted[0]]) if lifted.size else None,
        effective_mass_kg=m_eff,
        cords_mass_kg=cords_mass,
        cord_mass_included=launch.include_cord_mass and cords_mass > 0,
        energy=energy,
        trajectory=Trajectory(
            time_s=g["time_s"], travel_m=g["travel_m"], speed_m_s=speed, acceleration_g=accel_g,
            cord_force_per_cord_n=g["cord_force_per_cord_n"], normal_force_n=normal, strain=g["strain"],
        ),
        warnings=warnings,
    )
    if result.cord_mass_included and compare_without_cord_mass:
        light = Launch(vehicle, rail, cords, launch.roller_displacement_m, include_cord_mass=False)
        result.exit_speed_without_cord_mass_m_s = simulate(light, n_steps, compare_without_cord_mass=False).exit_speed_m_s
    return result
