"""Pieces of the simulator's launch that the field tools evaluate many times, on its own grid.

The simulator's :func:`solver.integrator.launch_function` (``DEFAULT_STEPS``
RK4 steps over the shared force model) is called on fresh CasADi symbols, and
a new function keeps only the outputs a tool needs: the graph is the
simulator's, node for node, so the figures are the simulator's own, and the
functions cost a fraction of a second to make (building the expressions
again in Python takes seconds). Everything is cached per thread and
structure, as the simulator's functions are.
"""

from __future__ import annotations

import casadi as ca

from solver.forces import INDEX, parameter_count
from solver.integrator import END_OUTPUTS, GRID_OUTPUTS, launch_function
from solver.per_thread import per_thread


def symbolic_launch(n_steps: int, segment_slots: int) -> tuple[ca.SX, ca.SX, dict[str, ca.SX]]:
    """``(t_F, p, outputs)``: the launch function's outputs (by name, as column vectors) on symbols ``t_F``, ``p``."""
    t_final = ca.SX.sym("t_final")
    p = ca.SX.sym("p", parameter_count(segment_slots))
    outputs = launch_function(n_steps, segment_slots)(t_final, p)
    return t_final, p, dict(zip(GRID_OUTPUTS + END_OUTPUTS, outputs))


@per_thread
def end_state_function(n_steps: int, segment_slots: int) -> ca.Function:
    """``(t_F, p) -> (s(t_F) [m], v(t_F) [m/s])``: the launch's end alone.

    A trial roller setting needs only the exit speed: without the grid
    outputs, the works and the result's figures it costs a fraction of a full
    :func:`solver.simulate.simulate`.
    """
    t_final, p, out = symbolic_launch(n_steps, segment_slots)
    return ca.Function(f"launch_end_{n_steps}_{segment_slots}", [t_final, p],
                       [out["travel_m"][-1], out["speed_m_s"][-1]], ["t_final", "p"], ["travel_m", "speed_m_s"])


@per_thread
def rail_end_function(n_steps: int, segment_slots: int) -> ca.Function:
    """``(t_F, p) -> ([(s(t_F) − L)/L, v(t_F)], their Jacobian in (t_F, d))``, ``d`` the roller setting.

    The sizing NLP's rail-end rows (:meth:`solver.sizing.nlp.SizingNLP.rail_end`), on the simulator's grid.
    """
    t_final, p, out = symbolic_launch(n_steps, segment_slots)
    stroke = p[INDEX["stroke_m"]]
    ends = ca.vertcat((out["travel_m"][-1] - stroke) / stroke, out["speed_m_s"][-1])
    return ca.Function(f"launch_rail_end_{n_steps}_{segment_slots}", [t_final, p],
                       [ends, ca.jacobian(ends, ca.vertcat(t_final, p[INDEX["roller_displacement_m"]]))],
                       ["t_final", "p"], ["ends", "jacobian"])
