"""The parametric sizing NLP: one cord type and count, for one scenario or the worst of K.

One builder, :class:`SizingNLP`, serves nominal and robust sizing. Each
scenario ``k`` is one launch of the same cord set (the same type, count and
un-stretched length ``b``) with its own vehicle, temperature and required
speed, and contributes the same rows (:func:`scenario_rows`): it reaches the
rail end at ``t_F,k``, at its speed, inside the elongation window, within
the rated load, and every grid point's acceleration stays under the
epigraph variable ``z`` of the (worst) peak.

- One scenario (``worst_case=False``): ``x = [b, d, t_F, z]``. Its objective
  is closed-form in ``(b, d, z)``; a point that already meets the active
  constraints is first offered to :meth:`SizingNLP.certify_vertex`, which
  accepts it without IPOPT when the first-order sufficient conditions hold
  there; ``maximise_speed`` gives the variant whose objective is the exit
  speed (diagnosis, reachability).
- K scenarios (``worst_case=True``): ``x = [b, d_1…d_K, t_F,1…t_F,K, z, e]``
  with a second epigraph variable ``e`` for the worst stored energy and a
  small pull towards the least preload in every scenario.

Everything that changes between candidates and requests (the vehicles, rail,
the cord curve's coefficients, the count, the limits and the objective's
weights) is a parameter, so each structure (scenario count, grid steps,
curve segments) is built once per process and thread and then called many
times. IPOPT runs from an estimate (a moderate initial barrier), or, with one
scenario, from a point that already meets the active constraints (a barrier
near zero, the start left on its bounds).

The launch is the RK4 single-shooting trajectory of :mod:`solver.integrator`
over the force model of :mod:`solver.forces`: the physics of the simulator.
Adding a constraint means one row in :func:`scenario_rows` (with its bounds in
:data:`ROW_BOUNDS`) and its margin in :func:`solver.sizing.search.launch_margins`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from catalog.curves import piecewise_cubic_antiderivative_symbolic, piecewise_cubic_symbolic, segment_slot
from solver.domain import G
from solver.forces import INDEX, SCALAR_PARAMETERS, parameter_count, strain_at
from solver.integrator import trajectory_expressions
from solver.numeric_function import NumericFunction
from solver import work
from solver.per_thread import per_thread
from solver.sizing.problem import Objective

#: RK4 steps of the NLP's launch. With the simulator's 120 steps the two agree
#: to ~1e-6 relative; re-simulation checks every answer.
NLP_STEPS = 12
#: With one scenario the peak-acceleration epigraph is imposed on every ACCEL_STRIDE-th grid point
#: (both ends included): the peak is almost always at release, IPOPT's cost grows
#: with the constraint count, and re-simulation on the fine grid checks the rest.
ACCEL_STRIDE = 4

#: Parameters after the scenarios' launch parameters and their required speeds (one each).
WEIGHT_PARAMETERS = (
    "rated_load_n",          # per cord; unused when unknown
    "weight_peak_acceleration",
    "weight_stored_energy",
    "weight_cord_mass",
    "weight_exit_speed",     # maximises exit speed (diagnosis, one scenario)
    "weight_roller",         # a small pull towards the least preload in every scenario (worst case)
    "energy_scale_j",
    "mass_scale_kg",
    "speed_scale_m_s",
    "roller_scale_m",
)
#: One scenario's extra parameters (after its launch parameters): its required speed, then the weights.
EXTRA_PARAMETERS = ("required_speed_m_s",) + WEIGHT_PARAMETERS
EXTRA = {name: i for i, name in enumerate(EXTRA_PARAMETERS)}
#: The weights' indices in the vector that follows the K required speeds.
WEIGHT = {name: i for i, name in enumerate(WEIGHT_PARAMETERS)}

#: Smallest acceleration at release that counts as "the cradle starts" [g].
MIN_START_ACCELERATION_G = 1e-3

SUCCESS_STATUSES = {"Solve_Succeeded", "Solved_To_Acceptable_Level"}
#: Status of a solution certified by :meth:`SizingNLP.certify_vertex` rather than solved by IPOPT.
CERTIFIED_STATUS = "Certified_KKT_Vertex"
#: A constraint within this of its bound counts as active (and as met) at a candidate vertex.
VERTEX_ACTIVE_TOL = 1e-8
#: Multipliers smaller than this (relative to the objective's gradient) do not certify a vertex.
VERTEX_MULTIPLIER_RTOL = 1e-9

#: Each scenario's rows, in order, and their bounds: numbers, or the name of what sets them per call
#: ("window_lo", "window_hi", "speed" (0 when the speed is required), "rated" (0 when the load is known)).
ROW_BOUNDS = (
    ("rail_end", 0.0, 0.0),                                    # (s(t_F) − L)/L = 0
    ("exit_speed", "speed", np.inf),                           # v(t_F) − required >= 0
    ("start_elongation", -np.inf, "window_hi"),
    ("end_elongation", "window_lo", np.inf),
    ("rated_load", -np.inf, "rated"),                          # start force − rated <= 0
    ("release", MIN_START_ACCELERATION_G, np.inf),             # the cradle starts
    ("peak", -np.inf, 0.0),                                    # a_i − z <= 0 at every (strided) grid point
)
#: The worst-case formulation's last row per scenario: stored energy / scale − e <= 0.
ENERGY_ROW = ("worst_energy", -np.inf, 0.0)


def scenario_rows(p_launch, b, d, t_final, n_steps: int, segment_slots: int, accel_stride: int) -> dict:
    """One scenario's constraint expressions (:data:`ROW_BOUNDS`, without the required speed and ``z``)
    and figures, for a cord length ``b`` and roller setting ``d`` decided by the NLP."""
    ib, idd = INDEX["cord_length_m"], INDEX["roller_displacement_m"]
    assert idd == ib + 1
    p = ca.vertcat(p_launch[:ib], b, d, p_launch[idd + 1:])
    curve_p = p[len(SCALAR_PARAMETERS):]
    P = {name: p[i] for i, name in enumerate(SCALAR_PARAMETERS)}
    traj = trajectory_expressions(t_final, p, n_steps, segment_slots)
    stroke = P["stroke_m"]
    eps_start = strain_at(0.0, p)
    eps_end = strain_at(stroke, p)
    scale = P["force_scale"]
    start_force = scale * piecewise_cubic_symbolic(eps_start, curve_p, segment_slots)
    stored = P["cord_count"] * b * scale * (
        piecewise_cubic_antiderivative_symbolic(eps_start, curve_p, segment_slots)
        - piecewise_cubic_antiderivative_symbolic(eps_end, curve_p, segment_slots))
    return {
        "rail_end": (traj["travel_m"][-1] - stroke) / stroke,
        "exit_speed_m_s": traj["speed_m_s"][-1],
        "start_elongation": eps_start,
        "end_elongation": eps_end,
        "start_force_n": start_force,
        "stored_energy_j": stored,
        "cords_mass_kg": P["cord_count"] * b * P["cord_mass_kg_per_m"],
        "acceleration_g": ca.vertcat(*traj["acceleration_m_s2"][::accel_stride]) / G,
    }


def objective_weights(objective: Objective, rated_load_n: float | None, energy_scale_j: float, mass_scale_kg: float,
                      speed_scale_m_s: float = 0.0, roller_scale_m: float = 0.0, roller_weight: float = 0.0,
                      maximise_speed: bool = False) -> np.ndarray:
    """The :data:`WEIGHT_PARAMETERS` vector for ``objective`` (or the exit speed), with its scales.

    The secondary peak-acceleration weight keeps the least-energy and
    lightest-set optima from leaving the peak anywhere below its limit.
    """
    w = np.zeros(len(WEIGHT_PARAMETERS))
    w[WEIGHT["rated_load_n"]] = rated_load_n if rated_load_n is not None else 0.0
    w[WEIGHT["energy_scale_j"]] = energy_scale_j
    w[WEIGHT["mass_scale_kg"]] = mass_scale_kg
    w[WEIGHT["speed_scale_m_s"]] = speed_scale_m_s
    w[WEIGHT["roller_scale_m"]] = roller_scale_m
    w[WEIGHT["weight_roller"]] = roller_weight
    if maximise_speed:
        w[WEIGHT["weight_exit_speed"]] = 1.0
    elif objective is Objective.MIN_STORED_ENERGY:
        w[WEIGHT["weight_stored_energy"]] = 1.0
        w[WEIGHT["weight_peak_acceleration"]] = 1e-4
    elif objective is Objective.MIN_CORD_MASS:
        w[WEIGHT["weight_cord_mass"]] = 1.0
        w[WEIGHT["weight_peak_acceleration"]] = 1e-4
    else:
        w[WEIGHT["weight_peak_acceleration"]] = 1.0
    return w


def _bound(value, window: tuple[float, float], speed_required: bool, rated_known: bool) -> float:
    if not isinstance(value, str):
        return value
    return {"window_lo": window[0], "window_hi": window[1], "speed": 0.0 if speed_required else -np.inf,
            "rated": 0.0 if rated_known else np.inf}[value]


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


@dataclass
class WorstCaseSolution:
    """One IPOPT call over K scenarios: the shared length, each scenario's setting and time."""

    success: bool
    return_status: str
    cord_length_m: float
    roller_displacement_m: np.ndarray
    launch_time_s: np.ndarray
    worst_peak_g: float
    objective: float
    iterations: int


class SizingNLP:
    """IPOPT on the launches of one cord set; not thread-safe: one per thread (see :func:`sizing_nlp`).

    Parameters
    ----------
    n_steps : int
        RK4 steps of each scenario's launch.
    segment_slots : int
        Curve segments the parameter vectors carry.
    maximise_speed : bool, default False
        One scenario: maximise its exit speed instead of the weighted objective.
    scenario_count : int, default 1
        K.
    worst_case : bool, default False
        The K-scenario formulation (epigraphs on the worst peak and the worst stored energy,
        every grid point); False: one scenario, the peak on every ACCEL_STRIDE-th point.
    """

    def __init__(self, n_steps: int, segment_slots: int, maximise_speed: bool = False, scenario_count: int = 1,
                 worst_case: bool = False):
        if not worst_case and scenario_count != 1:
            raise ValueError("several scenarios need the worst-case formulation: pass worst_case=True")
        if worst_case and maximise_speed:
            raise ValueError("the speed-maximising variant has one scenario: pass worst_case=False")
        self.n_steps, self.segment_slots, self.maximise_speed = n_steps, segment_slots, maximise_speed
        self.scenario_count, self.worst_case = scenario_count, worst_case
        K, S = scenario_count, segment_slots
        x = ca.SX.sym("x", 2 * K + 3 if worst_case else 4)
        b, d, t_final, peak_g = x[0], x[1:K + 1], x[K + 1:2 * K + 1], x[2 * K + 1]
        p_launch = ca.SX.sym("p_launch", parameter_count(S), K)
        p_speed = ca.SX.sym("p_speed", K)
        p_weight = ca.SX.sym("p_weight", len(WEIGHT_PARAMETERS))
        W = {name: p_weight[i] for i, name in enumerate(WEIGHT_PARAMETERS)}
        rows = [scenario_rows(p_launch[:, k], b, d[k], t_final[k], n_steps, S, 1 if worst_case else ACCEL_STRIDE)
                for k in range(K)]
        groups = {name: [] for name, _, _ in ROW_BOUNDS + (ENERGY_ROW,)}
        for k, r in enumerate(rows):
            groups["rail_end"].append(r["rail_end"])
            groups["exit_speed"].append(r["exit_speed_m_s"] - p_speed[k])
            groups["start_elongation"].append(r["start_elongation"])
            groups["end_elongation"].append(r["end_elongation"])
            groups["rated_load"].append(r["start_force_n"] - W["rated_load_n"])
            groups["release"].append(r["acceleration_g"][0])
            groups["peak"].append(r["acceleration_g"] - peak_g)
            if worst_case:
                groups["worst_energy"].append(r["stored_energy_j"] / W["energy_scale_j"] - x[2 * K + 2])
        names = [name for name, _, _ in ROW_BOUNDS] + (["worst_energy"] if worst_case else [])
        constraints = ca.vertcat(*[ca.vertcat(*groups[name]) for name in names])
        cords_mass = rows[0]["cords_mass_kg"]
        if maximise_speed:
            # Only this variant's objective needs the trajectory: the others' are closed-form
            # in (b, d, z, e), which spares IPOPT a launch per objective evaluation.
            objective = -W["weight_exit_speed"] * rows[0]["exit_speed_m_s"] / W["speed_scale_m_s"]
        elif worst_case:
            objective = (W["weight_peak_acceleration"] * peak_g + W["weight_stored_energy"] * x[2 * K + 2]
                         + W["weight_cord_mass"] * cords_mass / W["mass_scale_kg"]
                         + W["weight_roller"] * ca.sum1(d) / (K * W["roller_scale_m"]))
        else:
            objective = (W["weight_peak_acceleration"] * peak_g
                         + W["weight_stored_energy"] * rows[0]["stored_energy_j"] / W["energy_scale_j"]
                         + W["weight_cord_mass"] * cords_mass / W["mass_scale_kg"])
        self.row_names = names
        self.accel_points = rows[0]["acceleration_g"].numel()
        self.constraint_count = constraints.numel()
        self.peak_row = sum(K for _ in names[:names.index("peak")])
        p = ca.vertcat(ca.vec(p_launch), p_speed, p_weight)
        self._nlp = {"x": x, "p": p, "f": objective, "g": constraints}
        self._solvers: dict[bool, ca.Function] = {}
        if worst_case:
            self._peaks = NumericFunction(ca.Function("robust_peaks", [x, p],
                                                      [ca.mmax(ca.vertcat(*groups["peak"]) + peak_g)]))
            self._solver_for(False)   # one kind of start only: build IPOPT now, so a warm-up builds it
            return
        r = rows[0]
        figures = ca.vertcat(r["exit_speed_m_s"], r["stored_energy_j"], ca.mmax(r["acceleration_g"]))
        self._outputs = NumericFunction(ca.Function("sizing_outputs", [x, p], [figures]))
        # The rail-end conditions s(t_F) = L and v(t_F) = required, and their Jacobian in (t_F, b, d).
        ends = ca.vertcat(constraints[0], constraints[1])
        self._ends = NumericFunction(ca.Function(
            "sizing_ends", [x, p],
            [ends, ca.jacobian(ends, ca.vertcat(t_final[0], b, d[0])), ca.mmax(r["acceleration_g"])]))
        # The release pull [g] and its gradient in x: the fastest launch within the limit usually has it there.
        release = r["acceleration_g"][0]
        self._release = NumericFunction(ca.Function("sizing_release", [x, p], [release, ca.gradient(release, x)]))
        # What a first-order optimality check needs (constraints, their Jacobian, the objective and its
        # gradient), and the figures of the answer it certifies.
        self._kkt_parts = NumericFunction(ca.Function(
            "sizing_kkt_parts", [x, p],
            [constraints, ca.jacobian(constraints, x), ca.gradient(objective, x), objective, figures]))

    def _constraint_bounds(self, window: tuple[float, float], speed_required: bool, rated_known: bool):
        K = self.scenario_count
        lbg, ubg = [], []
        for name, lower, upper in ROW_BOUNDS + ((ENERGY_ROW,) if self.worst_case else ()):
            rows = K * self.accel_points if name == "peak" else K
            lbg.append(np.full(rows, _bound(lower, window, speed_required, rated_known)))
            ubg.append(np.full(rows, _bound(upper, window, speed_required, rated_known)))
        return np.concatenate(lbg), np.concatenate(ubg)

    def build_solvers(self) -> None:
        """Build IPOPT for both kinds of start now (a warm-up's: where the certificates take every candidate,
        a request's first IPOPT solve would otherwise build it)."""
        for near_optimum in (False, True):
            self._solver_for(near_optimum)

    def _solver_for(self, near_optimum: bool) -> ca.Function:
        """IPOPT for this NLP; built on first use for each kind of start point."""
        if near_optimum not in self._solvers:
            # Only deterministic limits (max_iter), no max_wall_time: a wall-clock stop inside a solve would
            # make the same case's answer depend on the load (the search's budget counts work: solver.work).
            options = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
                       "ipopt.tol": 1e-9, "ipopt.acceptable_tol": 1e-6, "error_on_fail": False}
            if self.worst_case:
                options.update({"ipopt.max_iter": 300, "ipopt.mu_init": 1e-2, "ipopt.honor_original_bounds": "yes"})
                name = f"robust_{self.scenario_count}_{self.segment_slots}_{self.n_steps}"
            else:
                options.update({
                    "ipopt.max_iter": 200, "ipopt.honor_original_bounds": "yes",
                    "ipopt.warm_start_init_point": "no",
                    # From an energy estimate a small initial barrier saves about a third of the
                    # iterations; from a point that solves the active constraints already, a barrier
                    # near zero and a start left on its bounds save as many again.
                    "ipopt.mu_init": 1e-3,
                })
                if near_optimum:
                    options.update({"ipopt.mu_init": 1e-6, "ipopt.bound_push": 1e-8, "ipopt.bound_frac": 1e-8})
                kind = ("speed_" if self.maximise_speed else "") + ("warm" if near_optimum else "cold")
                name = f"sizing_{self.n_steps}_{self.segment_slots}_{kind}"
            self._solvers[near_optimum] = ca.nlpsol(name, "ipopt", self._nlp, options)
        return self._solvers[near_optimum]

    def rail_end(self, x, p_launch, p_extra,
                 free: str | tuple[float, float] = "cord_length_m") -> tuple[np.ndarray, np.ndarray, float]:
        """``((s(t_F) − L)/L, v(t_F) − required)``, its Jacobian in ``(t_F, free)`` and the peak [g] at ``x``.

        ``free``: ``cord_length_m`` (b, the sizing's edge start), ``roller_displacement_m`` (d, a built
        catapult's roller setting), or a direction ``(db, dd)`` in which b and d move together (a vertex
        start along an edge of the elongation window)."""
        ends, jac, peak = self._ends(x, np.concatenate([p_launch, p_extra]))
        work.charge_nlp_evaluation(self.n_steps, self.scenario_count)
        jac = np.asarray(jac)
        if isinstance(free, str):
            column = jac[:, {"cord_length_m": 1, "roller_displacement_m": 2}[free]]
        else:
            column = jac[:, 1] * free[0] + jac[:, 2] * free[1]
        return np.asarray(ends).ravel(), np.column_stack([jac[:, 0], column]), float(peak)

    def release_acceleration(self, x, p_launch, p_extra) -> tuple[float, np.ndarray]:
        """The acceleration at release [g] at ``x`` (the NLP's first grid point) and its gradient in ``x``."""
        value, gradient = self._release(x, np.concatenate([p_launch, p_extra]))
        work.charge_nlp_evaluation(self.n_steps, self.scenario_count)
        return float(value), np.asarray(gradient).ravel()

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

        The epigraph variable ``z`` takes the peak's value; within rounding of
        its bound it is put on it (the peak limit binds). Where the objective
        ignores it (the exit speed) and the peak keeps its limit, ``z`` is a
        mere slack: it is put between the peak and the limit, and the vertex is
        one of ``(b, d, t_F)`` alone.
        """
        lbg, ubg = self._constraint_bounds(window, speed_required, rated_known)
        g, jac, grad, f, figures = (np.asarray(v) for v in self._kkt_parts(x, np.concatenate([p_launch, p_extra])))
        work.charge_nlp_evaluation(self.n_steps, self.scenario_count)
        g, grad, f = g.ravel(), grad.ravel(), float(f.ravel()[0])
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(g)) and np.all(np.isfinite(jac))
                and np.all(np.isfinite(grad))):
            return None             # a point where the model overflows (a denormal rail, say) certifies nothing
        # The epigraph variable's best value is the peak itself; g and f are linear in it.
        x = np.array(x, dtype=float)
        rise = float(np.max(g[self.peak_row:])) if self.accel_points else 0.0
        lbx, ubx = np.asarray(lbx, dtype=float), np.asarray(ubx, dtype=float)
        tol = VERTEX_ACTIVE_TOL
        peak = x[3] + rise
        if abs(peak - ubx[3]) <= tol * max(1.0, abs(ubx[3])):
            peak = ubx[3]                                   # the peak limit binds
        slack = grad[3] == 0.0 and peak < ubx[3]
        z = 0.5 * (peak + ubx[3]) if slack else peak
        g[self.peak_row:] -= z - x[3]
        f += grad[3] * (z - x[3])
        x[3] = z
        if np.any(g < lbg - tol) or np.any(g > ubg + tol) or np.any(x < lbx) or np.any(x > ubx):
            return None
        variables = [0, 1, 2] if slack else [0, 1, 2, 3]
        # Active rows: (constraint index, or −1 − variable index for a bound), gradient, sign its multiplier needs.
        rows, gradients, sides = [], [], []
        for i in range(len(g)):
            side = (0 if lbg[i] == ubg[i] else +1 if abs(g[i] - ubg[i]) <= tol
                    else -1 if abs(g[i] - lbg[i]) <= tol else None)
            if side is not None:
                rows.append(i), gradients.append(jac[i][variables]), sides.append(side)
        for j in variables:
            side = +1 if x[j] == ubx[j] else -1 if x[j] == lbx[j] else None
            if side is not None:
                rows.append(-1 - j), gradients.append(np.eye(len(x))[j][variables]), sides.append(side)
        if len(rows) != len(variables):
            return None
        active = np.array(gradients)
        if np.linalg.cond(active) > 1e10:
            return None
        lam = np.linalg.solve(active.T, -grad[variables])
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
        work.charge_ipopt_solve(int(stats.get("iter_count", 0)), self.n_steps, self.scenario_count)
        status = stats.get("return_status", "unknown")
        x = np.asarray(sol["x"]).ravel()
        v_end, stored, peak = (float(v) for v in np.asarray(self._outputs(x, p)).ravel())
        return NlpSolution(
            success=bool(stats.get("success", False)) and status in SUCCESS_STATUSES,
            return_status=status,
            cord_length_m=float(x[0]), roller_displacement_m=float(x[1]), launch_time_s=float(x[2]),
            peak_acceleration_g=peak, exit_speed_m_s=v_end, stored_energy_j=stored,
            objective=float(sol["f"]), iterations=int(stats.get("iter_count", -1)),
            x=x, lam_g=np.asarray(sol["lam_g"]).ravel(), lam_x=np.asarray(sol["lam_x"]).ravel(),
        )


    def solve_worst_case(self, x0, lbx, ubx, p_launch: np.ndarray, required_speeds: np.ndarray, p_weight: np.ndarray,
                         window: tuple[float, float], rated_known: bool) -> WorstCaseSolution:
        """IPOPT over the K scenarios (``worst_case``); ``p_launch`` has one column per scenario."""
        K = self.scenario_count
        lbg, ubg = self._constraint_bounds(window, True, rated_known)
        p = np.concatenate([np.asarray(p_launch, dtype=float).T.ravel(), required_speeds, p_weight])
        solver = self._solver_for(False)
        sol = solver(x0=x0, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg, p=p)
        stats = solver.stats()
        work.charge_ipopt_solve(int(stats.get("iter_count", 0)), self.n_steps, self.scenario_count)
        status = stats.get("return_status", "unknown")
        x = np.asarray(sol["x"]).ravel()
        return WorstCaseSolution(
            success=bool(stats.get("success", False)) and status in SUCCESS_STATUSES,
            return_status=status, cord_length_m=float(x[0]), roller_displacement_m=x[1:K + 1].copy(),
            launch_time_s=x[K + 1:2 * K + 1].copy(), worst_peak_g=float(self._peaks(x, p)),
            objective=float(sol["f"]), iterations=int(stats.get("iter_count", -1)))


#: What :meth:`solver.sizing.search.SizingRun.solve` answers once the time budget is used up: no NLP was solved.
TIMED_OUT = NlpSolution(
    success=False, return_status="time_limit", cord_length_m=math.nan, roller_displacement_m=math.nan,
    launch_time_s=math.nan, peak_acceleration_g=math.nan, exit_speed_m_s=math.nan, stored_energy_j=math.nan,
    objective=math.nan, iterations=0, x=np.full(4, math.nan), lam_g=np.zeros(0), lam_x=np.zeros(4))

_thread_nlp = per_thread(SizingNLP)


def sizing_nlp(segment_slots: int, n_steps: int = NLP_STEPS, maximise_speed: bool = False) -> SizingNLP:
    """The thread's NLP for a curve with ``segment_slots`` segments (built on first use).

    ``maximise_speed`` gives the variant whose objective is the exit speed (diagnosis, reachability).
    """
    return _thread_nlp(n_steps, segment_slots, maximise_speed)


def worst_case_nlp(scenario_count: int, segment_slots: int, n_steps: int = NLP_STEPS) -> SizingNLP:
    """The thread's worst-case NLP over ``scenario_count`` scenarios (built on first use, then reused)."""
    return _thread_nlp(n_steps, segment_slots, False, scenario_count, True)


def segment_slots_for(segment_count: int) -> int:
    """Round a curve's segment count up to a slot (at least 2) so that few NLP structures serve all cords."""
    return max(2, segment_slot(segment_count))
