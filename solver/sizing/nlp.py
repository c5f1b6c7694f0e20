"""The parametric sizing NLP: one cord type and count, continuous length, roller and time.

Decision ``x = [b, d, t_F, z]``: un-stretched cord length [m], rear-roller
displacement [m], launch time [s] and an epigraph variable for the peak
acceleration [g]. Everything that changes between candidates and requests
(the vehicle, rail, the cord curve's coefficients, the count, the limits and
the objective's weights) is a parameter, so the NLP is built once per process,
thread and structure (grid steps, curve segments) and then called many times.

IPOPT runs with one of two sets of options: from an estimate (a moderate
initial barrier), or from a point that already meets the active constraints
(a barrier near zero, the start left on its bounds). Such a point is first
offered to :meth:`SizingNLP.certify_vertex`, which accepts it without IPOPT
when the NLP's first-order sufficient conditions hold there.

The launch is the RK4 single-shooting trajectory of :mod:`solver.integrator`
over the force model of :mod:`solver.forces`: the physics of the simulator.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from catalog.curves import piecewise_cubic_antiderivative_symbolic, piecewise_cubic_symbolic
from solver.config import G
from solver.forces import INDEX, SCALAR_PARAMETERS, parameter_count, strain_at
from solver.integrator import trajectory_expressions
from solver.per_thread import per_thread

#: RK4 steps of the NLP's launch. With the simulator's 120 steps the two agree
#: to ~1e-6 relative; re-simulation checks every answer.
NLP_STEPS = 12
#: The peak-acceleration epigraph is imposed on every ACCEL_STRIDE-th grid point
#: (both ends included): the peak is almost always at release, IPOPT's cost grows
#: with the constraint count, and re-simulation on the fine grid checks the rest.
ACCEL_STRIDE = 4

#: Extra parameters after the launch parameters.
EXTRA_PARAMETERS = (
    "required_speed_m_s",
    "rated_load_n",          # per cord; a large number when unknown
    "weight_peak_acceleration",
    "weight_stored_energy",
    "weight_cord_mass",
    "weight_exit_speed",     # maximises exit speed (diagnosis)
    "energy_scale_j",
    "mass_scale_kg",
    "speed_scale_m_s",
)
EXTRA = {name: i for i, name in enumerate(EXTRA_PARAMETERS)}

#: Smallest acceleration at release that counts as "the cradle starts" [g].
MIN_START_ACCELERATION_G = 1e-3

SUCCESS_STATUSES = {"Solve_Succeeded", "Solved_To_Acceptable_Level"}
#: First of the constraint rows "acceleration − peak <= 0".
PEAK_ROWS = 6
#: Status of a solution certified by :meth:`SizingNLP.certify_vertex` rather than solved by IPOPT.
CERTIFIED_STATUS = "Certified_KKT_Vertex"
#: A constraint within this of its bound counts as active (and as met) at a candidate vertex.
VERTEX_ACTIVE_TOL = 1e-8
#: Multipliers smaller than this (relative to the objective's gradient) do not certify a vertex.
VERTEX_MULTIPLIER_RTOL = 1e-9


@dataclass
class NlpSolution:
    """One IPOPT call: the decision, the objective and IPOPT's own verdict."""

    success: bool
    return_status: str
    cord_length_m: float
    roller_displacement_m: float
    launch_time_s: float
    peak_acceleration_g: float
    exit_speed_m_s: float
    stored_energy_j: float
    objective: float
    iterations: int
    x: np.ndarray
    lam_g: np.ndarray
    lam_x: np.ndarray


class SizingNLP:
    """IPOPT on the launch of one cord set; not thread-safe: one per thread (see :func:`sizing_nlp`)."""

    def __init__(self, n_steps: int, segment_slots: int, maximise_speed: bool = False):
        self.n_steps = n_steps
        self.segment_slots = segment_slots
        self.maximise_speed = maximise_speed
        K = segment_slots
        x = ca.SX.sym("x", 4)
        b, d, t_final, peak_g = x[0], x[1], x[2], x[3]
        p_launch = ca.SX.sym("p_launch", parameter_count(K))
        p_extra = ca.SX.sym("p_extra", len(EXTRA_PARAMETERS))
        ib, idd = INDEX["cord_length_m"], INDEX["roller_displacement_m"]
        assert idd == ib + 1
        p = ca.vertcat(p_launch[:ib], b, d, p_launch[idd + 1:])
        curve_p = p[len(SCALAR_PARAMETERS):]
        P = {name: p[i] for i, name in enumerate(SCALAR_PARAMETERS)}
        E = {name: p_extra[i] for i, name in enumerate(EXTRA_PARAMETERS)}

        traj = trajectory_expressions(t_final, p, n_steps, K)
        stroke = P["stroke_m"]
        eps_start = strain_at(0.0, p)
        eps_end = strain_at(stroke, p)
        scale = P["force_scale"]
        start_force = scale * piecewise_cubic_symbolic(eps_start, curve_p, K)
        stored = P["cord_count"] * b * scale * (
            piecewise_cubic_antiderivative_symbolic(eps_start, curve_p, K)
            - piecewise_cubic_antiderivative_symbolic(eps_end, curve_p, K))
        cords_mass = P["cord_count"] * b * P["cord_mass_kg_per_m"]
        v_end = traj["speed_m_s"][-1]
        accel_g = ca.vertcat(*traj["acceleration_m_s2"][::ACCEL_STRIDE]) / G

        # Only the speed-maximising variant's objective needs the trajectory: the others'
        # are closed-form in (b, d, z), which spares IPOPT a launch per objective evaluation.
        if maximise_speed:
            objective = -E["weight_exit_speed"] * v_end / E["speed_scale_m_s"]
        else:
            objective = (E["weight_peak_acceleration"] * peak_g
                         + E["weight_stored_energy"] * stored / E["energy_scale_j"]
                         + E["weight_cord_mass"] * cords_mass / E["mass_scale_kg"])
        constraints = ca.vertcat(
            (traj["travel_m"][-1] - stroke) / stroke,   # 0: reach the rail end at t_F
            v_end - E["required_speed_m_s"],            # 1: >= 0
            eps_start,                                  # 2: <= window top
            eps_end,                                    # 3: >= window bottom
            start_force - E["rated_load_n"],            # 4: <= 0
            accel_g[0],                                 # 5: >= start threshold
            accel_g - peak_g,                           # PEAK_ROWS..: <= 0
        )
        self.constraint_count = constraints.numel()
        self.accel_points = accel_g.numel()
        figures = ca.vertcat(v_end, stored, ca.mmax(accel_g))
        self._outputs = ca.Function("sizing_outputs", [x, p_launch, p_extra], [figures])
        # The rail-end conditions s(t_F) = L and v(t_F) = required, and their Jacobian in (t_F, b).
        ends = ca.vertcat(constraints[0], constraints[1])
        self._ends = ca.Function("sizing_ends", [x, p_launch, p_extra],
                                 [ends, ca.jacobian(ends, ca.vertcat(t_final, b)), ca.mmax(accel_g)])
        # What a first-order optimality check needs (constraints, their Jacobian, the objective and its
        # gradient), and the figures of the answer it certifies.
        self._kkt_parts = ca.Function("sizing_kkt_parts", [x, p_launch, p_extra],
                                      [constraints, ca.jacobian(constraints, x), ca.gradient(objective, x),
                                       objective, figures])
        self._nlp = {"x": x, "p": ca.vertcat(p_launch, p_extra), "f": objective, "g": constraints}
        self._solvers: dict[bool, ca.Function] = {}

    def _solver_for(self, near_optimum: bool) -> ca.Function:
        """IPOPT for this NLP; built on first use for each kind of start point."""
        if near_optimum not in self._solvers:
            options = {
                "ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
                "ipopt.tol": 1e-9, "ipopt.acceptable_tol": 1e-6, "ipopt.max_iter": 200,
                "ipopt.honor_original_bounds": "yes", "ipopt.max_wall_time": 5.0,
                "ipopt.warm_start_init_point": "no", "error_on_fail": False,
                # From an energy estimate a small initial barrier saves about a third of the
                # iterations; from a point that solves the active constraints already, a barrier
                # near zero and a start left on its bounds save as many again.
                "ipopt.mu_init": 1e-3,
            }
            if near_optimum:
                options.update({"ipopt.mu_init": 1e-6, "ipopt.bound_push": 1e-8, "ipopt.bound_frac": 1e-8})
            kind = ("speed_" if self.maximise_speed else "") + ("warm" if near_optimum else "cold")
            self._solvers[near_optimum] = ca.nlpsol(f"sizing_{self.n_steps}_{self.segment_slots}_{kind}", "ipopt",
                                                    self._nlp, options)
        return self._solvers[near_optimum]

    def rail_end(self, x, p_launch, p_extra) -> tuple[np.ndarray, np.ndarray, float]:
        """``((s(t_F) − L)/L, v(t_F) − required)``, its Jacobian in ``(t_F, b)`` and the peak [g] at ``x``."""
        ends, jac, peak = self._ends(x, p_launch, p_extra)
        return np.asarray(ends).ravel(), np.asarray(jac), float(peak)

    def _constraint_bounds(self, window: tuple[float, float], speed_required: bool, rated_known: bool):
        lo, hi = window
        inf = np.inf
        lbg = np.concatenate([[0.0, 0.0 if speed_required else -inf, -inf, lo, -inf, MIN_START_ACCELERATION_G],
                              np.full(self.accel_points, -inf)])
        ubg = np.concatenate([[0.0, inf, hi, inf, 0.0 if rated_known else inf, inf],
                              np.zeros(self.accel_points)])
        return lbg, ubg

    def certify_vertex(self, x, lbx, ubx, p_launch, p_extra, window: tuple[float, float],
                       speed_required: bool = True, rated_known: bool = True) -> NlpSolution | None:
        """The NLP's solution at ``x`` if ``x`` is a vertex that satisfies the KKT conditions, else None.

        At a feasible point where exactly as many constraints and bounds are
        active as there are variables, with linearly independent gradients,
        the multipliers are the unique solution of ``∇f + Jₐᵀλ = 0``; if each
        has the sign of its active side (strictly), ``x`` is a strict local
        minimum: the first-order sufficient condition, which needs no
        curvature. Used where :meth:`solve` would only confirm a start that
        already solves the active constraints; anything else is left to IPOPT.
        """
        lbg, ubg = self._constraint_bounds(window, speed_required, rated_known)
        g, jac, grad, f, figures = (np.asarray(v) for v in self._kkt_parts(x, p_launch, p_extra))
        g, grad, f = g.ravel(), grad.ravel(), float(f.ravel()[0])
        # The epigraph variable's best value is the peak itself; g and f are linear in it.
        x = np.array(x, dtype=float)
        rise = float(np.max(g[PEAK_ROWS:])) if self.accel_points else 0.0
        x[3] += rise
        g[PEAK_ROWS:] -= rise
        f += grad[3] * rise
        lbx, ubx = np.asarray(lbx, dtype=float), np.asarray(ubx, dtype=float)
        tol = VERTEX_ACTIVE_TOL
        if np.any(g < lbg - tol) or np.any(g > ubg + tol) or np.any(x < lbx) or np.any(x > ubx):
            return None
        # Active rows: (constraint index, or −1 − variable index for a bound), gradient, sign its multiplier needs.
        rows, gradients, sides = [], [], []
        for i in range(len(g)):
            side = (0 if lbg[i] == ubg[i] else +1 if abs(g[i] - ubg[i]) <= tol
                    else -1 if abs(g[i] - lbg[i]) <= tol else None)
            if side is not None:
                rows.append(i), gradients.append(jac[i]), sides.append(side)
        for j in range(len(x)):
            side = +1 if x[j] == ubx[j] else -1 if x[j] == lbx[j] else None
            if side is not None:
                rows.append(-1 - j), gradients.append(np.eye(len(x))[j]), sides.append(side)
        if len(rows) != len(x):
            return None
        active = np.array(gradients)
        if np.linalg.cond(active) > 1e10:
            return None
        lam = np.linalg.solve(active.T, -grad)
        scale = max(float(np.max(np.abs(grad))), 1e-300)
        if any(side * value <= VERTEX_MULTIPLIER_RTOL * scale for side, value in zip(sides, lam) if side):
            return None
        lam_g, lam_x = np.zeros(len(g)), np.zeros(len(x))
        for row, value in zip(rows, lam):
            if row >= 0:
                lam_g[row] = value
            else:
                lam_x[-1 - row] = value
        # None of the figures depends on the epigraph variable, so the shift of x[3] above leaves them.
        v_end, stored, peak = (float(v) for v in figures.ravel())
        return NlpSolution(
            success=True, return_status=CERTIFIED_STATUS,
            cord_length_m=float(x[0]), roller_displacement_m=float(x[1]), launch_time_s=float(x[2]),
            peak_acceleration_g=peak, exit_speed_m_s=v_end, stored_energy_j=stored,
            objective=f, iterations=0, x=x, lam_g=lam_g, lam_x=lam_x,
        )

    def solve(self, x0, lbx, ubx, p_launch, p_extra, window: tuple[float, float],
              speed_required: bool = True, rated_known: bool = True, near_optimum: bool = False) -> NlpSolution:
        lbg, ubg = self._constraint_bounds(window, speed_required, rated_known)
        p = np.concatenate([p_launch, p_extra])
        solver = self._solver_for(near_optimum)
        sol = solver(x0=x0, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg, p=p)
        stats = solver.stats()
        status = stats.get("return_status", "unknown")
        x = np.asarray(sol["x"]).ravel()
        v_end, stored, peak = (float(v) for v in np.asarray(self._outputs(x, p_launch, p_extra)).ravel())
        return NlpSolution(
            success=bool(stats.get("success", False)) and status in SUCCESS_STATUSES,
            return_status=status,
            cord_length_m=float(x[0]), roller_displacement_m=float(x[1]), launch_time_s=float(x[2]),
            peak_acceleration_g=peak, exit_speed_m_s=v_end, stored_energy_j=stored,
            objective=float(sol["f"]), iterations=int(stats.get("iter_count", -1)),
            x=x, lam_g=np.asarray(sol["lam_g"]).ravel(), lam_x=np.asarray(sol["lam_x"]).ravel(),
        )


_thread_nlp = per_thread(SizingNLP)


def sizing_nlp(segment_slots: int, n_steps: int = NLP_STEPS, maximise_speed: bool = False) -> SizingNLP:
    """The thread's NLP for a curve with ``segment_slots`` segments (built on first use).

    ``maximise_speed`` gives the variant whose objective is the exit speed (diagnosis, reachability).
    """
    return _thread_nlp(n_steps, segment_slots, maximise_speed)


def segment_slots_for(segment_count: int) -> int:
    """Round a curve's segment count up so that few NLP structures serve all cords."""
    slots = 2
    while slots < segment_count:
        slots *= 2
    return slots
