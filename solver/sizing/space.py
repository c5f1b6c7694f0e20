"""The continuous design space of one cord type, and analytic bounds over it.

For a cord with window ``[lo, hi]`` the admissible lengths and roller
settings are those of :mod:`solver.geometry`. The bounds here are
rigorous (they use only the work–energy balance and the monotone curve) and
decide which (cord, count) pairs are worth an NLP.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from catalog.cord import Cord
from catalog.curves import ForceCurve
from solver.domain import G, Rail, Vehicle
from solver.forces import CORD_MASS_FRACTION
from solver.geometry import (length_at_start_strain_m, longest_length_m, roller_floor_m, shortest_length_m,
                             start_strain_ceiling, strongest_setting, window_length_m)

#: Points of the length grid on which stored-energy bounds are evaluated.
LENGTH_GRID = 121
#: Relative slack added to grid maxima so that they bound the continuous maximum.
GRID_SLACK = 2e-3


@dataclass
class CordSpace:
    """What one cord type can do on this rail."""

    cord: Cord
    curve: ForceCurve               # launch branch, scaled for temperature and ageing
    force_scale: float
    window: tuple[float, float]     # (lo, hi) elongation [-]
    length_range_m: tuple[float, float] | None   # None: no length fits
    mass_kg_per_m: float
    blocked: str | None = None      # why no length works, with numbers
    max_energy_per_cord_j: float = 0.0
    #: max over lengths of (stored energy − the cord's own kinetic energy at the required speed) [J]
    max_net_energy_per_cord_j: float = 0.0
    min_energy_per_cord_j: float = 0.0
    lowest_start_strain: float = 0.0
    #: the setting that stretches the cords most all along the stroke (:func:`~solver.sizing.reach.strongest_setting`) [m]
    strongest_length_m: float = 0.0
    strongest_roller_m: float = 0.0
    #: (lengths [m], start strains [-], stored energy per cord [J], force per cord at the start [N]):
    #: the window slid along each length, for bounds on the release acceleration
    start_table: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None

    @property
    def feasible(self) -> bool:
        return self.blocked is None


def build_space(cord: Cord, rail: Rail, requirements, fixed_length_m: float | None,
                temperature_c: float | None, derating: float,
                required_speed_m_s: float = 0.0, include_cord_mass: bool = True) -> CordSpace:
    scale = cord.force_scale(temperature_c, derating)
    curve = cord.launch_curve().scaled(scale)
    lo, hi = cord.window(requirements.min_elongation, requirements.max_elongation)
    L, P0, dmax = rail.stroke_m, rail.cord_path_length_m, rail.roller_travel_m
    mass = cord.mass_kg_per_m or 0.0
    space = CordSpace(cord, curve, scale, (lo, hi), None, mass)
    if hi - lo <= 0:
        space.blocked = (f"cord {cord.id}: empty elongation window [{lo:.0%}, {hi:.0%}] "
                         "(request window ∩ cord window ∩ curve data)")
        return space
    b_window = window_length_m((lo, hi), L)
    b_lo = shortest_length_m((lo, hi), L, P0)
    b_hi = longest_length_m((lo, hi), L, P0, dmax)
    if fixed_length_m is not None:
        b = fixed_length_m
        if b < b_window - 1e-12:
            space.blocked = (f"cord {cord.id}: a {b:g} m cord stretches {L / b:.2%} over the {L:g} m stroke, "
                             f"more than the {hi - lo:.0%} window [{lo:.0%}, {hi:.0%}] allows; "
                             f"it needs b ≥ L/(hi − lo) = {b_window:.3f} m")
            return space
        if b < length_at_start_strain_m(hi, 0.0, P0) - 1e-12:
            space.blocked = (f"cord {cord.id}: a {b:g} m cord starts at {(P0 - b) / b:.2%} with the roller home, "
                             f"above the {hi:.0%} limit; it needs b ≥ {P0 / (1 + hi):.3f} m")
            return space
        if b > b_hi + 1e-12:
            d_needed = roller_floor_m(b, lo, L, P0)
            space.blocked = (f"cord {cord.id}: a {b:g} m cord ends the stroke below {lo:.0%} even with the roller "
                             f"at its {dmax:g} m travel; it needs {d_needed:.3f} m of roller travel or b ≤ {b_hi:.3f} m")
            return space
        space.length_range_m = (b, b)
    else:
        if b_lo > b_hi + 1e-12:
            d_needed = roller_floor_m(b_lo, lo, L, P0)
            space.blocked = (f"cord {cord.id}: the window needs b ≥ {b_lo:.3f} m, but the path allows at most "
                             f"b ≤ {b_hi:.3f} m; it needs {d_needed:.3f} m of roller travel "
                             f"(has {dmax:g} m) or a cord path of {(1 + lo) * b_lo + L - 2 * dmax:.3f} m")
            return space
        # Where the window and the path leave one length, rounding may put b_lo a hair above b_hi.
        space.length_range_m = (min(b_lo, b_hi), b_hi)
    lengths = np.linspace(*space.length_range_m, LENGTH_GRID)
    top = start_strain_ceiling(lengths, hi, P0, dmax)
    bottom_top = top - L / lengths
    bottom = np.maximum(lo, (P0 - L - lengths) / lengths)
    # One evaluation of the curve's integral for the four strain rows (each call's fixed cost is most of its time).
    phi_top, phi_top_end, phi_bottom, phi_bottom_end = _phi(curve, np.stack(
        [top, np.maximum(bottom_top, lo), np.minimum(bottom + L / lengths, hi), bottom]))
    energy_top = np.where(bottom_top >= lo - 1e-12, lengths * (phi_top - phi_top_end), 0.0)
    energy_bottom = lengths * (phi_bottom - phi_bottom_end)
    space.max_energy_per_cord_j = float(np.max(energy_top)) * (1 + GRID_SLACK)
    moving_mass = CORD_MASS_FRACTION * lengths * mass if include_cord_mass else 0.0 * lengths
    net = energy_top * (1 + GRID_SLACK) - 0.5 * moving_mass * required_speed_m_s**2
    net = np.where(energy_top > 0, net, -np.inf)
    space.max_net_energy_per_cord_j = float(np.max(net))
    space.strongest_length_m, space.strongest_roller_m = strongest_setting((lo, hi), space.length_range_m, P0, dmax)
    space.start_table = _start_table(curve, lengths[::3], L, P0, dmax, lo, hi)
    space.min_energy_per_cord_j = float(np.min(energy_bottom)) * (1 - GRID_SLACK)
    space.lowest_start_strain = float(np.min(bottom + L / lengths))
    return space


#: Start strains per length in the release-acceleration table.
START_STRAINS = 41


def _start_table(curve: ForceCurve, lengths: np.ndarray, L: float, P0: float, dmax: float, lo: float, hi: float):
    """Stored energy and start force of one cord for each length and each feasible start strain."""
    lowest = np.maximum(lo, (P0 - L - lengths) / lengths) + L / lengths   # εL at its floor (d >= 0)
    highest = start_strain_ceiling(lengths, hi, P0, dmax)                 # ε0 at its ceiling
    valid_rows = highest >= lowest - 1e-9   # at the longest length the two meet, up to rounding
    highest = np.maximum(highest, lowest)
    frac = np.linspace(0.0, 1.0, START_STRAINS)
    start = lowest[:, None] + (highest - lowest)[:, None] * frac[None, :]
    end = start - (L / lengths)[:, None]
    phi_start, phi_end = _phi(curve, np.stack([start, end]))
    stored = lengths[:, None] * (phi_start - phi_end)
    force = curve.force_n(np.clip(start, curve.strain_min, curve.strain_max))
    valid = valid_rows[:, None] & np.ones_like(frac, dtype=bool)[None, :]
    return lengths, start, np.where(valid, stored, -np.inf), np.where(valid, force, np.inf)


def release_acceleration_lower_bound_g(space: CordSpace, count, vehicle: Vehicle, demand: "LaunchDemand",
                                       include_cord_mass: bool):
    """The gentlest release any setting of this set can have while storing the energy the launch needs [g].

    For each length, the smallest start strain whose window stores enough
    (the energy bound plus the cords' own kinetic energy) gives the least
    force at release; the force at the previous tabulated strain bounds it
    from below. ``inf`` when no setting stores enough. ``count`` may be an
    array of counts (one bound each).
    """
    counts = np.atleast_1d(np.asarray(count, dtype=float))
    lengths, _, stored, force = space.start_table
    n = counts[:, None]                                                   # (counts, lengths)
    cords_mass = n * lengths[None, :] * (space.mass_kg_per_m if include_cord_mass else 0.0)
    m_eff = vehicle.mass_kg + CORD_MASS_FRACTION * cords_mass
    need = demand.lower_bound_j + 0.5 * CORD_MASS_FRACTION * cords_mass * demand.required_speed_m_s**2
    enough = n[:, :, None] * stored[None, :, :] >= need[:, :, None]      # (counts, lengths, strains)
    first = np.argmax(enough, axis=2)
    below = np.maximum(first - 1, 0)
    pull = n * force[np.arange(len(lengths))[None, :], below]
    accel = np.where(enough.any(axis=2), (pull - demand.resist_at_rest_n) / m_eff / G, np.inf)
    # Between tabulated lengths the bound may dip slightly: keep a margin.
    bounds = np.min(accel, axis=1) * (1 - GRID_SLACK)
    return float(bounds[0]) if np.ndim(count) == 0 else bounds


def _phi(curve: ForceCurve, strain):
    return curve.antiderivative_n(np.clip(strain, curve.strain_min, curve.strain_max))


@dataclass(frozen=True)
class LaunchDemand:
    """Rigorous and estimated energy the cords must supply [J]."""

    required_speed_m_s: float
    lower_bound_j: float      # no design with less stored energy can reach the speed
    estimate_j: float         # a typical design's need (for start points and scales)
    resist_at_rest_n: float   # gravity + static friction at release [N]


#: Points of the travel grid on which the demand bound's integrals are taken.
TRAVEL_GRID = 400


def launch_demand(vehicle: Vehicle, rail: Rail, required_speed_m_s: float, max_speed_m_s: float,
                  peak_limit_g: float | None = None) -> LaunchDemand:
    """Energy the cords must supply to reach ``required_speed_m_s`` at the rail end.

    Lower bound: kinetic energy + gravity work + friction + drag − thrust work,
    each bounded for any launch whose acceleration never exceeds
    ``peak_limit_g``. With ``a ≤ A`` from rest, ``v(s)² ≤ 2·A·s`` and, to end at
    the required speed, ``v(s)² ≥ v_req² − 2·A·(L − s)``: that bounds drag and
    the speed-dependent thrust from below and above, and lift (hence the least
    friction) from above. Without a limit, lift is taken at ``max_speed_m_s``
    all along and thrust at its static value. The cords' own kinetic energy
    only adds to it.
    """
    m, L, a = vehicle.mass_kg, rail.stroke_m, rail.elevation_rad
    v = required_speed_m_s
    weight = m * G
    aero = 0.5 * vehicle.air_density_kg_m3 * vehicle.wing_area_m2
    gravity = weight * L * math.sin(a)
    ds = L / TRAVEL_GRID
    travel = np.linspace(0.0, L, TRAVEL_GRID + 1)
    if peak_limit_g is not None and math.isfinite(peak_limit_g) and peak_limit_g > 0:
        A = peak_limit_g * G
        v2_low = np.maximum(0.0, v**2 - 2 * A * (L - travel))
        v2_high = np.minimum(2 * A * travel, max_speed_m_s**2)
    else:
        v2_low = np.zeros_like(travel)
        v2_high = np.full_like(travel, max_speed_m_s**2)
    # Riemann sums on the safe side: v2_low rises along the stroke (left sums under-estimate its
    # integrals), the least normal force falls (right sums under-estimate it).
    speed_integral = float(np.sum(np.sqrt(v2_low[:-1]))) * ds
    drag = aero * vehicle.drag_coefficient * float(np.sum(v2_low[:-1])) * ds
    normal = np.maximum(0.0, weight * math.cos(a) - aero * vehicle.lift_coefficient * v2_high)
    friction = vehicle.friction_coefficient * float(np.sum(normal[1:])) * ds
    thrust = vehicle.thrust.static_n * L - vehicle.thrust.slope_n_per_m_s * speed_integral
    lower = 0.5 * m * v**2 + gravity + friction + drag - thrust
    # Typical launch: v² grows about linearly along the stroke (mean v² = v²/2, mean v = 2v/3).
    mean_v2 = v**2 / 2
    typical_friction = vehicle.friction_coefficient * max(0.0, weight * math.cos(a)
                                                          - aero * vehicle.lift_coefficient * mean_v2) * L
    typical_drag = aero * vehicle.drag_coefficient * mean_v2 * L
    typical_thrust = (vehicle.thrust.static_n - vehicle.thrust.slope_n_per_m_s * 2 * v / 3) * L
    estimate = 0.5 * m * v**2 + gravity + typical_friction + typical_drag - typical_thrust
    resist = weight * (math.sin(a) + vehicle.friction_coefficient * math.cos(a)) - vehicle.thrust.static_n
    return LaunchDemand(v, lower, max(estimate, lower), resist)


def start_acceleration_lower_bound_g(space: CordSpace, count, vehicle: Vehicle, rail: Rail,
                                     demand: LaunchDemand, include_cord_mass: bool,
                                     energy_needed_j: float | None = None, over_rest_mass: bool = False):
    """No design with this cord and count releases the cradle more gently [g].

    At release the set pulls at least ``n·F(lowest start strain)``, and at
    least the cord work divided by the stroke (the force only falls along
    it), which is at least ``energy_needed_j`` (default: the launch's lower
    bound; pass 0 for the cords' own force alone). ``count`` may be an array.
    The pull acts on the largest moving mass (the cords' share included), or,
    with ``over_rest_mass``, on the UAV and cradle alone: the instant the lock
    opens, as the NLP and the simulator take the release acceleration.
    """
    if energy_needed_j is None:
        energy_needed_j = demand.lower_bound_j
    n = np.asarray(count, dtype=float)
    b_max = space.length_range_m[1]
    cords_mass = n * b_max * space.mass_kg_per_m if include_cord_mass and not over_rest_mass else 0.0 * n
    m_eff_max = vehicle.mass_kg + CORD_MASS_FRACTION * cords_mass
    eps = min(max(space.lowest_start_strain, space.curve.strain_min), space.curve.strain_max)
    pull = np.maximum(n * float(space.curve.force_n(eps)), energy_needed_j / rail.stroke_m)
    bounds = np.maximum(pull - demand.resist_at_rest_n, 0.0) / m_eff_max / G
    return float(bounds) if np.ndim(count) == 0 else bounds
