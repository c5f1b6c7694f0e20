"""Fixed-grid integration of the launch, as CasADi expressions.

The launch is integrated in time over ``[0, t_F]`` on ``n_steps`` equal
classical Runge–Kutta (RK4) steps. ``t_F`` is an input: the simulator finds
the ``t_F`` at which the cradle reaches the stroke by Newton's method, and the
sizing NLP carries it as a decision variable with ``s(t_F) = L`` as a
constraint. Both call the functions built here, which are built once per
process and thread for each (steps, curve segments) pair.

The first grid point's acceleration is the one at release, over the UAV and
cradle alone (the cords are still at rest: :attr:`Forces.release_acceleration_m_s2`);
the integration itself uses ``m_eff``. So the simulator's peak and the NLP's
acceleration limit both include the release.

The state carries the works of thrust, friction and drag, so the work–energy
balance of the paper (eq. 18–23) comes out of the same integration.
"""

from __future__ import annotations

from typing import Callable

import casadi as ca

from solver.forces import Forces, forces_at, parameter_count
from solver.numeric_function import NumericFunction
from solver.per_thread import per_thread

#: Outputs of the launch function, in order; each grid output has n_steps + 1 entries.
GRID_OUTPUTS = ("time_s", "travel_m", "speed_m_s", "acceleration_m_s2", "cord_force_per_cord_n",
                "normal_force_n", "strain")
END_OUTPUTS = ("thrust_work_j", "friction_work_j", "drag_work_j")


def _physical_acceleration(forces: Forces):
    return forces.acceleration_m_s2


def _state_derivative(x, p, segment_slots: int, acceleration: Callable[[Forces], ca.SX]):
    """d/dt of (travel, speed, thrust work, friction work, drag work), and the forces at state ``x``."""
    v = x[1]
    f = forces_at(x[0], v, p, segment_slots)
    return ca.vertcat(v, acceleration(f), f.thrust_n * v, f.friction_n * v, f.drag_n * v), f


def _rk4_step(state, k1, h, p, segment_slots: int, acceleration: Callable[[Forces], ca.SX]):
    """One classical RK4 step of length ``h`` from ``state``, whose derivative ``k1`` is known."""
    k2, _ = _state_derivative(state + 0.5 * h * k1, p, segment_slots, acceleration)
    k3, _ = _state_derivative(state + 0.5 * h * k2, p, segment_slots, acceleration)
    k4, _ = _state_derivative(state + h * k3, p, segment_slots, acceleration)
    return state + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)


def trajectory_expressions(final_time_s, p, n_steps: int, segment_slots: int,
                           acceleration: Callable[[Forces], ca.SX] = _physical_acceleration) -> dict[str, list]:
    """RK4 trajectory from rest at s = 0 over ``[0, final_time_s]``, as lists of expressions.

    ``acceleration`` maps the forces at a state to the acceleration [m/s²]: the
    physical ``net / m_eff`` unless a bound (:mod:`solver.sizing.reach`) asks otherwise.
    """
    h = final_time_s / n_steps
    state = ca.SX.zeros(5)
    out = {name: [] for name in GRID_OUTPUTS}

    def _rhs(x, p, segment_slots):
        return _state_derivative(x, p, segment_slots, acceleration)

    def record(i, x, f):
        out["time_s"].append(i * h)
        out["travel_m"].append(x[0])
        out["speed_m_s"].append(x[1])
        at_release = i == 0 and acceleration is _physical_acceleration
        out["acceleration_m_s2"].append(f.release_acceleration_m_s2 if at_release else acceleration(f))
        out["cord_force_per_cord_n"].append(f.cord_force_per_cord_n)
        out["normal_force_n"].append(f.normal_n)
        out["strain"].append(f.strain)

    k1, f = _rhs(state, p, segment_slots)
    for i in range(n_steps):
        record(i, state, f)  # the first stage's forces are those at the grid point
        state = _rk4_step(state, k1, h, p, segment_slots, acceleration)
        k1, f = _rhs(state, p, segment_slots)
    record(n_steps, state, f)
    out["thrust_work_j"] = [state[2]]
    out["friction_work_j"] = [state[3]]
    out["drag_work_j"] = [state[4]]
    return out


@per_thread
def launch_function(n_steps: int, segment_slots: int) -> NumericFunction:
    """CasADi function ``(t_F, p) -> grid outputs..., end outputs...`` (cached per thread)."""
    t_final = ca.SX.sym("t_final")
    p = ca.SX.sym("p", parameter_count(segment_slots))
    ex = trajectory_expressions(t_final, p, n_steps, segment_slots)
    names = GRID_OUTPUTS + END_OUTPUTS
    return NumericFunction(ca.Function(f"launch_{n_steps}_{segment_slots}", [t_final, p],
                                       [ca.vertcat(*ex[n]) for n in names], ["t_final", "p"], list(names)))


def symbolic_launch(n_steps: int, segment_slots: int) -> tuple[ca.SX, ca.SX, dict[str, ca.SX]]:
    """``(t_F, p, outputs)``: the launch function's outputs (by name, as column vectors) on symbols ``t_F``, ``p``.

    Calling :func:`launch_function` on fresh symbols gives its graph node for node, so a function made from
    some of these outputs computes the same figures as the launch function, bit for bit, at a fraction of the
    build time of new expressions."""
    t_final = ca.SX.sym("t_final")
    p = ca.SX.sym("p", parameter_count(segment_slots))
    outputs = launch_function(n_steps, segment_slots)(t_final, p)
    return t_final, p, dict(zip(GRID_OUTPUTS + END_OUTPUTS, outputs))


@per_thread
def end_state_function(n_steps: int, segment_slots: int) -> NumericFunction:
    """``(t_F, p) -> (s(t_F) [m], v(t_F) [m/s])``: the launch's end alone (cached per thread).

    The simulator's Newton steps on ``t_F`` and a trial roller setting need
    only these: without the grid outputs and the works, a call costs about
    three quarters of the launch function's.
    """
    t_final, p, out = symbolic_launch(n_steps, segment_slots)
    return NumericFunction(ca.Function(f"launch_end_{n_steps}_{segment_slots}", [t_final, p],
                                       [out["travel_m"][-1], out["speed_m_s"][-1]], ["t_final", "p"],
                                       ["travel_m", "speed_m_s"]))


@per_thread
def sampled_launch_function(samples: int, steps_per_interval: int, segment_slots: int) -> NumericFunction:
    """CasADi function ``(times, p) -> (travel_m, acceleration_m_s2)`` at ``samples`` increasing times (cached per thread).

    One RK4 integration from rest through every time, each interval between
    consecutive times (the first from 0) in ``steps_per_interval`` equal
    steps: measured time series are compared with it (calibration).
    """
    times = ca.SX.sym("times", samples)
    p = ca.SX.sym("p", parameter_count(segment_slots))
    state, previous = ca.SX.zeros(5), 0.0
    travel, accel = [], []
    k1, f = _state_derivative(state, p, segment_slots, _physical_acceleration)
    for j in range(samples):
        h = (times[j] - previous) / steps_per_interval
        for _ in range(steps_per_interval):
            state = _rk4_step(state, k1, h, p, segment_slots, _physical_acceleration)
            k1, f = _state_derivative(state, p, segment_slots, _physical_acceleration)
        travel.append(state[0])
        accel.append(f.acceleration_m_s2)
        previous = times[j]
    return NumericFunction(ca.Function(f"sampled_launch_{samples}_{steps_per_interval}_{segment_slots}", [times, p],
                                       [ca.vertcat(*travel), ca.vertcat(*accel)], ["times", "p"],
                                       ["travel_m", "acceleration_m_s2"]))
