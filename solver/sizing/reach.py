"""An upper bound on the exit speed any setting of one cord set can reach.

For a fixed cord type and count, the strain at every point of the stroke,
``ε(s) = (P0 + 2d − s)/b − 1``, is largest at one setting of the window: the
roller as far back as the window's ceiling allows and the shortest cord that
still fits (:func:`solver.geometry.strongest_setting`). As the curve rises with strain, that
setting pulls hardest at every point of the stroke.

Only the cords' moving mass ``m + n·ρ·b/3`` still depends on the setting. In
the travel domain the launch obeys ``d(v²/2)/ds = net(s, v) / m_eff``; the
comparison ODE whose right-hand side is ``max(net/m_lightest, net/m_heaviest)``
with the strongest setting's forces is at least as large for every setting at
every state, so its exit speed bounds every setting's from above. If that
bound falls short of the required speed, the set is out without an NLP.
"""

from __future__ import annotations

from typing import Callable

import casadi as ca
import numpy as np

from catalog.curves import segment_slot
from solver.domain import Launch, LaunchError
from solver.forces import CORD_MASS_FRACTION, pack_parameters, parameter_count
from solver.geometry import strongest_setting
from solver.integrator import trajectory_expressions
from solver.numeric_function import NumericFunction
from solver.per_thread import per_thread
from solver.simulate import LastCall, find_launch_time, linearised_launch_time


def moving_cord_mass_per_m(launch: Launch) -> float:
    """The cords' mass that moves with the cradle, per metre of un-stretched length [kg/m]."""
    cords = launch.cords
    return CORD_MASS_FRACTION * cords.count * cords.mass_kg_per_m if launch.include_cord_mass else 0.0


@per_thread
def _bound_function(segment_slots: int, n_steps: int) -> NumericFunction:
    """``(t_F, [p, m_lightest, m_heaviest]) -> (time, travel, speed)`` of the comparison launch."""
    t_final = ca.SX.sym("t_final")
    count = parameter_count(segment_slots)
    p_ext = ca.SX.sym("p", count + 2)
    p, lightest, heaviest = p_ext[:count], p_ext[count], p_ext[count + 1]
    ex = trajectory_expressions(t_final, p, n_steps, segment_slots,
                                acceleration=lambda f: ca.fmax(f.net_n / lightest, f.net_n / heaviest))
    return NumericFunction(ca.Function(f"speed_bound_{n_steps}_{segment_slots}", [t_final, p_ext],
                                       [ca.vertcat(*ex[name]) for name in ("time_s", "travel_m", "speed_m_s")]))


#: RK4 steps of the comparison launch: its error (at most 5e-7 relative against 2000 steps on 30
#: random requests) stays well below the margin
#: a set must fall short by to be ruled out (see :data:`solver.sizing.search.REACH_BOUND_RTOL`).
BOUND_STEPS = 60


def exit_speed_upper_bound_m_s(strongest: Launch, length_range_m: tuple[float, float],
                               n_steps: int = BOUND_STEPS) -> float:
    """No setting of ``strongest``'s cord set with a length in ``length_range_m`` leaves the rail faster [m/s].

    ``strongest`` is the launch at :func:`strongest_setting` for that length
    range; the cords' moving mass ranges over its lengths. 0 when even the
    comparison launch cannot start or stops on the rail.
    """
    cords, vehicle, rail = strongest.cords, strongest.vehicle, strongest.rail
    moving_per_m = moving_cord_mass_per_m(strongest)
    lightest = vehicle.mass_kg + moving_per_m * length_range_m[0]
    heaviest = vehicle.mass_kg + moving_per_m * length_range_m[1]
    slots = segment_slot(cords.curve.segment_count)
    p = np.concatenate([pack_parameters(strongest, slots), [lightest, heaviest]])
    fn = LastCall(_bound_function(slots, n_steps), n_steps)
    stroke = rail.stroke_m
    # The cords' pull alone gives a time to start bracketing from.
    pull = cords.count * cords.force_scale * float(cords.curve.force_n(strongest.start_strain))
    end_pull = cords.count * cords.force_scale * float(cords.curve.force_n(strongest.end_strain))
    guess = linearised_launch_time(pull, end_pull, stroke, lightest)
    try:
        final_time = find_launch_time(fn, p, stroke, guess)
    except LaunchError:
        return 0.0
    return float(np.asarray(fn(final_time, p)[2]).ravel()[-1])


def set_cannot_reach(launch_at: Callable[[float, float], Launch], window: tuple[float, float],
                     length_range_m: tuple[float, float], cord_path_length_m: float, roller_travel_m: float,
                     required_speed_m_s: float, strongest_speed_m_s: float, rtol: float) -> float | None:
    """The exit-speed bound [m/s] if it proves that no setting reaches ``required_speed_m_s``, else None.

    ``launch_at(b, d)`` is the set's launch at length ``b`` and roller ``d``;
    ``strongest_speed_m_s`` is what the strongest setting itself reaches.
    Lengths near the strongest one are bounded together (their masses differ
    little); shorter ones, lighter but weaker, get a bound of their own.
    """
    b_lo, b_hi = length_range_m
    b_top, d_top = strongest_setting(window, length_range_m, cord_path_length_m, roller_travel_m)
    strongest = launch_at(b_top, d_top)
    vehicle, moving_per_m = strongest.vehicle, moving_cord_mass_per_m(strongest)
    split = b_lo
    if moving_per_m > 0:
        # A mass spread of a fraction g of the mass costs about g/2 in speed: half the shortfall.
        shortfall = max(1.0 - strongest_speed_m_s / required_speed_m_s, 0.0)
        split = max(b_lo, b_top - shortfall * (vehicle.mass_kg + moving_per_m * b_top) / moving_per_m)
    bounds = [(split, b_hi)] + ([(b_lo, split)] if split > b_lo else [])
    worst = 0.0
    for lengths in bounds:
        b, d = strongest_setting(window, lengths, cord_path_length_m, roller_travel_m)
        bound = exit_speed_upper_bound_m_s(launch_at(b, d), lengths)
        if bound >= required_speed_m_s * (1 - rtol):
            return None
        worst = max(worst, bound)
    return worst
