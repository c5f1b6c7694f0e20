"""Pieces of the simulator's launch that the field tools evaluate many times, on its own grid.

The simulator's :func:`solver.integrator.launch_function` (``DEFAULT_STEPS``
RK4 steps over the shared force model) is called on fresh CasADi symbols, and
a new function keeps only the outputs a tool needs: the graph is the
simulator's, node for node, so the figures are the simulator's own, and the
functions cost a fraction of a second to make (building the expressions
again in Python takes seconds). Everything is cached per thread and
structure, as the simulator's functions are. The launch's end alone
(:func:`~solver.integrator.end_state_function`) lives beside the launch
function, as the simulator's own Newton steps use it too.
"""

from __future__ import annotations

import casadi as ca

from solver.forces import INDEX
from solver.integrator import symbolic_launch
from solver.numeric_function import NumericFunction
from solver.per_thread import per_thread


@per_thread
def rail_end_function(n_steps: int, segment_slots: int) -> NumericFunction:
    """``(t_F, p) -> ([(s(t_F) − L)/L, v(t_F)], their Jacobian in (t_F, d))``, ``d`` the roller setting.

    The sizing NLP's rail-end rows (:meth:`solver.sizing.nlp.SizingNLP.rail_end`), on the simulator's grid.
    """
    t_final, p, out = symbolic_launch(n_steps, segment_slots)
    stroke = p[INDEX["stroke_m"]]
    ends = ca.vertcat((out["travel_m"][-1] - stroke) / stroke, out["speed_m_s"][-1])
    return NumericFunction(ca.Function(
        f"launch_rail_end_{n_steps}_{segment_slots}", [t_final, p],
        [ends, ca.jacobian(ends, ca.vertcat(t_final, p[INDEX["roller_displacement_m"]]))], ["t_final", "p"],
        ["ends", "jacobian"]))
