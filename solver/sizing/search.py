"""Sizing: bound the discrete space, solve few NLPs, verify every answer by simulation.

1. For every cord, the feasible lengths and stored-energy bounds
   (:mod:`solver.sizing.space`); for every count, rigorous lower bounds on the
   energy needed and on the peak acceleration prune pairs that cannot work.
2. The rest are taken best-bound first and pruned as soon as their bound
   cannot beat the designs already found. Sets that cannot reach the speed
   are ruled out by an exit-speed bound (:mod:`solver.sizing.reach`).
3. Each surviving (cord, count) is solved with the parametric NLP
   (:mod:`solver.sizing.nlp`): for the gentlest launch the start is the
   roller-stop edge point that meets the rail-end conditions, and where the
   NLP's KKT conditions hold there at a vertex it is taken without IPOPT;
   otherwise IPOPT is started from it or from an energy estimate.
4. Each NLP answer that could be returned is re-simulated by
   :func:`solver.simulate.simulate` on its fine grid; an answer that breaks a
   requirement by more than :data:`VERIFY_RTOL` is never returned as feasible.

The candidates, their bounds over a list of scenarios (:class:`Case`) and
:func:`branch_and_bound` also serve the robust sizing
(:class:`solver.field.robust.RobustRun`), with the NLP's box
(:func:`decision_box`) and the re-simulation check (:func:`checked_launch`).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from solver import work
from solver.domain import CordSet, G, Launch, LaunchError
from solver.forces import CORD_MASS_FRACTION, pack_parameters
from solver.limits import MAX_ALTERNATIVES, MAX_CORD_COUNT
from solver.geometry import roller_floor_m, start_strain
from solver.simulate import LaunchResult, exit_speed, linearised_launch_time, simulate
from solver.sizing.budget import SearchBudget
from solver.sizing.diagnosis import diagnose, note_time_limit
from solver.sizing.nlp import EXTRA, TIMED_OUT, objective_weights, segment_slots_for, sizing_nlp
from solver.sizing.problem import (ConstraintMargin, DesignCandidate, DesignChoice, DesignOutcome, DesignProblem,
                                   Objective, SolverStats)
from solver.sizing import vertex
from solver.sizing.reach import exit_speed_upper_bound_m_s, moving_cord_mass_per_m, set_cannot_reach
from solver.sizing.space import (CordSpace, LaunchDemand, build_space, launch_demand,
                                 release_acceleration_lower_bound_g, start_acceleration_lower_bound_g)

#: Relative tolerance on speed and acceleration when a design is re-simulated [-].
VERIFY_RTOL = 1e-4
#: Absolute tolerance on elongation limits when a design is re-simulated [-].
VERIFY_STRAIN_TOL = 1e-7
#: The NLP aims this far inside its speed and acceleration limits (relative), and
#: this far inside the window (absolute), so that its coarser grid still verifies.
BACKOFF = 2e-5
STRAIN_BACKOFF = 2e-7
#: Sets storing this much more than a typical launch needs skip the reachability screen.
COMFORTABLE_ENERGY_RATIO = 1.3
#: RK4 steps of the screening simulation.
SCREEN_STEPS = 40
#: A set is out when its exit-speed bound falls this far (relative) below the requirement:
#: a hundred times the bound's integration error.
REACH_BOUND_RTOL = 1e-5
#: Newton steps, and tolerances on travel and speed (relative), of the edge start.
EDGE_NEWTON_STEPS = 12
EDGE_CLOSE_RTOL = 1e-5
#: Lengths on which the edge start's energy estimate is tabulated.
EDGE_ESTIMATE_POINTS = 16
#: The vertices a least-energy or lightest set is offered to the certificate at before IPOPT is asked: two
#: conditions besides the rail end and the peak, the exit speed or an edge of :mod:`solver.sizing.vertex`, in the
#: order tried (the most frequent optima of bench/request_family.py's requests first).
VERTEX_PAIRS = {
    Objective.MIN_STORED_ENERGY: (("exit_speed", "end_elongation"), ("exit_speed", "start_elongation"),
                                  ("end_elongation", "roller_travel"), ("exit_speed", "roller_home"),
                                  ("exit_speed", "roller_travel"), ("start_elongation", "end_elongation")),
    Objective.MIN_CORD_MASS: (("exit_speed", "start_elongation"), ("start_elongation", "roller_home"),
                              ("start_elongation", "end_elongation"), ("exit_speed", "end_elongation"),
                              ("exit_speed", "roller_travel"), ("exit_speed", "roller_home")),
}
#: Said of a design the time limit stopped the search at.
NOT_PROVEN_NOTE = " (time limit reached: best found, not proven optimal)"
#: A constraint counts as binding when its relative margin is below this [-].
BINDING_RTOL = 1e-3


@dataclass
class Case:
    """What one scenario of a search contributes for one cord type.

    A nominal sizing has one case per cord (``scenario`` None); a robust one
    has one per scenario (mass, temperature, thrust).
    """

    scenario: object
    vehicle: object
    force_scale: float
    required_speed_m_s: float
    space: CordSpace
    demand: LaunchDemand | None


@dataclass
class Candidate:
    """One (cord, count) of a search, over every case (scenario) of its cord."""

    cases: list[Case]
    count: int
    bound: float                  # lower bound on the objective (the worst case's)
    pruned: str | None = None     # why the bounds exclude it: "energy", "acceleration" or "rated_load"
    blame: object = None          # the scenario whose bound pruned it (None for a nominal sizing)

    @property
    def space(self) -> CordSpace:
        """The first case's space (a nominal sizing's only one)."""
        return self.cases[0].space

    @property
    def cord(self):
        return self.cases[0].space.cord

    @property
    def cord_id(self) -> str:
        return self.cord.id


def bounded_over_cases(cases: list[Case], counts: np.ndarray, per_case: list[tuple[list, np.ndarray]]
                       ) -> list[Candidate]:
    """Every count of one cord: pruned by the first case whose reason excludes it, else bounded by the
    worst (largest) of the cases' bounds.

    ``per_case`` holds, for each case, (reason or None per count, lower bound on the objective per count).
    """
    out = []
    for i, n in enumerate(counts):
        blamed = next(((reasons[i], case) for (reasons, _), case in zip(per_case, cases) if reasons[i]), None)
        if blamed is not None:
            out.append(Candidate(cases, int(n), 0.0, blamed[0], blamed[1].scenario))
        else:
            out.append(Candidate(cases, int(n), max(float(bounds[i]) for _, bounds in per_case)))
    return out


def top_speed_m_s(max_energy_per_cord_j: list[float], max_cords: int, vehicle, stroke_m: float) -> float:
    """No launch is faster [m/s]: ``max_cords`` of the most energetic cord and the static thrust, all into the
    vehicle's kinetic energy."""
    top_energy = max(max_energy_per_cord_j or [0.0]) * max_cords
    return math.sqrt(2 * (top_energy + vehicle.thrust.static_n * stroke_m) / vehicle.mass_kg)


def decision_box(length_range_m: tuple[float, float], roller_travel_m: float, launch_times_s,
                 peak_limit_g: float) -> tuple[np.ndarray, np.ndarray]:
    """(lbx, ubx) of the NLP's decision ``[b, d_1…d_K, t_F,1…t_F,K, z]`` for K scenarios.

    ``launch_times_s`` are the start point's launch times [s]: the time bound is twenty times the longest
    (at least 5 s); ``z``, the (worst) peak, stays :data:`BACKOFF` inside ``peak_limit_g``.
    """
    times = np.atleast_1d(np.asarray(launch_times_s, dtype=float))
    K = times.size
    t_hi = max(20.0 * float(np.max(times)), 5.0)
    lbx = np.concatenate([[length_range_m[0]], np.zeros(K), np.full(K, 1e-4), [0.0]])
    ubx = np.concatenate([[length_range_m[1]], np.full(K, roller_travel_m), np.full(K, t_hi),
                          [peak_limit_g * (1 - BACKOFF)]])
    return lbx, ubx


def worst_rated_load_n(cases: list[Case]) -> float | None:
    """The least of the cases' rated loads carried over to their launch branch [N]
    (:func:`rated_load_on_launch_branch`); None when the cord has no rated load."""
    if cases[0].space.cord.rated_load_n is None:
        return None
    return min(rated_load_on_launch_branch(case.space) for case in cases)


def nlp_scales(cases: list[Case], count: int) -> tuple[float, float]:
    """(energy [J], cord mass [kg]) the NLP's objective is scaled by: the most energy a case's launch is
    estimated to need, and the mass of ``count`` cords of the shortest length (each at least a floor)."""
    space = cases[0].space
    return (max(max(case.demand.estimate_j for case in cases), 1.0),
            max(count * space.length_range_m[0] * space.mass_kg_per_m, 1e-3))


def nlp_window(space: CordSpace) -> tuple[float, float]:
    """The elongation window the NLP keeps: :data:`STRAIN_BACKOFF` inside the space's, so the fine grid verifies."""
    lo, hi = space.window
    return lo + STRAIN_BACKOFF, hi - STRAIN_BACKOFF


def stored_energy_j(curve, count, length_m, start_strain_, end_strain) -> np.ndarray:
    """Energy [J] ``count`` cords of ``length_m`` give up from ``start_strain_`` to ``end_strain`` (clipped
    to the curve's data), element-wise."""
    start = np.clip(start_strain_, curve.strain_min, curve.strain_max)
    end = np.clip(end_strain, curve.strain_min, curve.strain_max)
    shape = np.shape(start)
    return count * length_m * (curve.antiderivative_n(np.ravel(start)) - curve.antiderivative_n(np.ravel(end))
                               ).reshape(shape)


def checked_launch(launch: Launch, space: CordSpace, required_speed_m_s: float, max_acceleration_g: float,
                   roller_travel_m: float, speed_required: bool = True,
                   launch_time_guess_s: float | None = None) -> tuple[LaunchResult, list[ConstraintMargin]] | str:
    """Re-simulate one launch on the fine grid: (result, margins) when it meets every requirement to the
    verification tolerances, else why not (a text)."""
    try:
        result = simulate(launch, working_window=space.window, compare_without_cord_mass=False,
                          launch_time_guess_s=launch_time_guess_s)
    except ValueError as err:   # LaunchError (a ValueError): cannot start, stops, leaves the curve
        return f"re-simulation failed: {err}"
    margins = launch_margins(space, launch, result, required_speed_m_s, max_acceleration_g, roller_travel_m)
    broken = broken_margins(margins, speed_required)
    if broken:
        return breaks_text(broken)
    return result, margins


def pruned_by_bounds(space: CordSpace, counts: np.ndarray, vehicle, rail, demand: LaunchDemand,
                     max_acceleration_g: float, include_cord_mass: bool) -> tuple[list[str | None], np.ndarray]:
    """Why each count of one cord cannot work for one scenario by the rigorous bounds (None: it may),
    and the release-acceleration lower bounds [g] of :func:`start_acceleration_lower_bound_g`.

    ``energy``: even the best length stores less, net of the cords' own kinetic energy, than the launch
    needs; ``acceleration``: the least pull at release exceeds the limit; ``rated_load``: the least
    start force of one cord exceeds its rated load (carried over to the launch branch).
    """
    accel_lb = start_acceleration_lower_bound_g(space, counts, vehicle, rail, demand, include_cord_mass)
    rated = rated_load_on_launch_branch(space)
    over_rated = rated is not None and float(
        space.curve.force_n(min(space.lowest_start_strain, space.curve.strain_max))) > rated
    reasons: list[str | None] = []
    for i, n in enumerate(counts):
        if n * space.max_net_energy_per_cord_j < demand.lower_bound_j:
            reasons.append("energy")
        elif accel_lb[i] > max_acceleration_g * (1 + VERIFY_RTOL):
            reasons.append("acceleration")
        elif over_rated:
            reasons.append("rated_load")
        else:
            reasons.append(None)
    return reasons, accel_lb


def broken_margins(margins: list[ConstraintMargin], speed_required: bool = True) -> list[ConstraintMargin]:
    """The margins a re-simulated design breaks by more than the verification tolerances."""
    return [m for m in margins if m.relative_margin < -margin_tolerance(m) and
            (speed_required or m.name != "exit_speed")]


def margin_tolerance(margin: ConstraintMargin) -> float:
    return VERIFY_STRAIN_TOL if margin.unit == "-" else VERIFY_RTOL


def breaks_text(broken: list[ConstraintMargin]) -> str:
    return "re-simulation breaks " + ", ".join(f"{m.name} ({m.value:.6g} vs {m.limit:.6g} {m.unit})" for m in broken)


def objective_value(objective: Objective, count: int, result: LaunchResult, cords_mass_kg: float) -> float:
    """The number a design is ranked by (lower is better)."""
    return worst_objective_value(objective, count, [result], cords_mass_kg)


def worst_objective_value(objective: Objective, count: int, results: list[LaunchResult],
                          cords_mass_kg: float) -> float:
    """The number a design is ranked by over its scenarios' launches: the worst peak or stored energy."""
    if objective is Objective.MIN_STORED_ENERGY:
        return max(r.stored_energy_j for r in results)
    if objective is Objective.MIN_CORD_MASS:
        return cords_mass_kg
    if objective is Objective.MIN_CORD_COUNT:
        return float(count)
    return max(r.peak_acceleration_g for r in results)


def _rank_key(candidate: DesignCandidate) -> tuple[float, float]:
    return (candidate.objective_value, candidate.performance.peak_acceleration_g)


#: The NLP's figures may differ from the re-simulation's by its grid error: rank them this much better.
NLP_RANK_SLACK = 1e-4


def _nlp_rank_key(objective: Objective, count: int, sol, space: CordSpace) -> tuple[float, float]:
    """An optimistic :func:`_rank_key` from the NLP's own figures (before re-simulation)."""
    better = 1 - NLP_RANK_SLACK
    peak = sol.peak_acceleration_g * better
    if objective is Objective.MIN_CORD_COUNT:
        return (float(count), peak)
    if objective is Objective.MIN_STORED_ENERGY:
        return (sol.stored_energy_j * better, peak)
    if objective is Objective.MIN_CORD_MASS:
        return (count * sol.cord_length_m * space.mass_kg_per_m * better, peak)
    return (peak, peak)


class ScenarioSearch:
    """What :func:`branch_and_bound` needs of a sizing run, for one scenario or several.

    A run holds, per usable cord, one :class:`Case` per scenario (a nominal
    sizing: one). It lists its candidates (one per cord and count), each
    pruned by the first case whose rigorous bound excludes it or bounded by
    the worst case's (:meth:`case_bounds` says how one case bounds the
    objective); says how a design ranks; may prune a candidate by a bound of
    its own once ``keep`` designs are known; and attempts a candidate: an
    NLP, then verification by simulation of every scenario.
    """

    def __init__(self, problem, budget: SearchBudget | None = None):
        self.problem = problem
        self.started = time.perf_counter()
        #: The work limit and the request's deadline; shared with the searches this one starts.
        self.budget = budget if budget is not None else SearchBudget(
            problem.time_limit_s, getattr(problem, "deadline_monotonic_s", None))
        self.stats = SolverStats()
        self.notes: list[str] = []
        self.rejections: list[str] = []
        #: cord id -> one case per scenario, for the cords whose space is feasible (in the catalogue's order)
        self.cases: dict[str, list[Case]] = {}
        self.massless: list[str] = []   # cords left out of a lightest-set search
        #: The candidates of the last :meth:`candidates`, pruned or not.
        self.considered: list[Candidate] = []

    def elapsed_s(self) -> float:
        return time.perf_counter() - self.started

    def outcome_status(self, found: bool) -> str:
        """``optimal`` or ``infeasible``; ``feasible`` or ``time_limit`` once the time limit stopped the search."""
        if found:
            return "feasible" if self.stats.timed_out else "optimal"
        return "time_limit" if self.stats.timed_out else "infeasible"

    def out_of_time(self) -> bool:
        """True (and noted in the stats) once the search's work limit is used up or its request's deadline is past."""
        if self.budget.expired():
            self.stats.timed_out = True
            return True
        return False

    def candidates(self, objective: Objective) -> list[Candidate]:
        """Every (cord, count) of the usable cords, bounded over the cases or pruned."""
        out: list[Candidate] = []
        for cord_id, cases in self.cases.items():
            if objective is Objective.MIN_CORD_MASS and not cases[0].space.cord.mass_kg_per_m:
                self.notes.append(f"cord {cord_id}: no mass per metre known, left out of the lightest-set search")
                self.massless.append(cord_id)
                continue
            out.extend(self.bounded_cases(cases, objective))
        self.considered = out
        return out

    def bounded_cases(self, cases: list[Case], objective: Objective) -> list[Candidate]:
        """Every count of one cord, with its lower bound on the objective or the reason (and case) it is pruned."""
        counts = np.arange(1, self.problem.max_cords + 1)
        work.charge_candidate_bounds(len(counts) * len(cases))
        return bounded_over_cases(cases, counts, [self.case_bounds(case, counts, objective) for case in cases])

    def case_bounds(self, case: Case, counts: np.ndarray, objective: Objective) -> tuple[list, np.ndarray]:
        """(reason each count is pruned or None, lower bound on the objective per count) for one case."""
        raise NotImplementedError

    def reject(self, cand: Candidate, why: str) -> None:
        """Note why a candidate's design is not returned."""
        self.rejections.append(f"{cand.cord_id} × {cand.count}: {why}")

    def rank_key(self, design) -> tuple[float, float]:
        """Designs rank by this (lower is better)."""
        raise NotImplementedError

    def cannot_beat(self, cand, objective: Objective, threshold: float) -> bool:
        """A bound beyond the candidate's own that proves it cannot enter below ``threshold``."""
        return False

    def attempt(self, cand, objective: Objective, rank_limit: tuple[float, float] | None):
        """The verified design of one candidate, or None."""
        raise NotImplementedError


class SizingRun(ScenarioSearch):
    """One call of :func:`size_catapult`; holds the problem and what was learnt so far."""

    def __init__(self, problem: DesignProblem, budget: SearchBudget | None = None):
        super().__init__(problem, budget)
        p = problem
        self.required_speed = p.required_speed_m_s
        self.spaces = [build_space(c, p.rail, p.requirements, p.cord_length_m, p.temperature_c, p.derating,
                                   self.required_speed, p.include_cord_mass)
                       for c in p.cords]
        max_speed = top_speed_m_s([s.max_energy_per_cord_j for s in self.spaces if s.feasible], p.max_cords,
                                  p.vehicle, p.rail.stroke_m)
        self.max_speed_m_s = max_speed
        # Any feasible launch keeps its acceleration under the limit: the demand bound may use that.
        self.demand: LaunchDemand = launch_demand(p.vehicle, p.rail, self.required_speed, max_speed,
                                                  p.requirements.max_acceleration_g)
        self.cases = {s.cord.id: [self.case_of(s)] for s in self.spaces if s.feasible}
        self._demand_below: dict[float, LaunchDemand] = {}
        self.nlp_failures: list[str] = []
        #: (cord, count) -> exit speed of the strongest setting, where :meth:`gentlest_start` found it short [m/s]
        self.strongest_speed_estimates: dict[tuple[str, int], float] = {}
        # Per-run caches of what depends only on the space (and count, objective): the edge start and the
        # NLP ask for the same inputs, and every launch of a space carries the same scaled loading curve.
        self._loading_curves: dict[int, object] = {}
        self._rated_loads: dict[int, float | None] = {}
        self._nlp_inputs: dict[tuple, tuple] = {}

    # -- candidates ----------------------------------------------------------
    def case_of(self, space: CordSpace) -> Case:
        """The request's one scenario for one cord."""
        return Case(None, self.problem.vehicle, space.force_scale, self.required_speed, space, self.demand)

    def rank_key(self, design: DesignCandidate) -> tuple[float, float]:
        return _rank_key(design)

    def cannot_beat(self, cand: "Candidate", objective: Objective, threshold: float) -> bool:
        return objective is Objective.MIN_PEAK_ACCELERATION and self.cannot_beat_peak(cand, threshold)

    def attempt(self, cand: "Candidate", objective: Objective, rank_limit: tuple[float, float] | None):
        start, certified = self.gentlest_start(cand.space, cand.count, objective), None
        if start is None:
            start, certified = self.vertex_start(cand.space, cand.count, objective) or (None, None)
        if start is None and not self.speed_reachable(cand.space, cand.count):
            return None
        design, _ = self.solve(cand.space, cand.count, objective, start=start, certified=certified,
                               rank_limit=rank_limit)
        return design

    def cannot_beat_peak(self, cand: "Candidate", threshold_g: float) -> bool:
        """True when no setting of this set releases below ``threshold_g`` and still reaches the speed.

        A launch that peaks below the threshold needs at least the energy bound
        for that lower acceleration, and storing it costs a release pull; if
        that pull already exceeds the threshold, the set cannot beat it.
        """
        bound = self.peak_lower_bounds_g(cand.space, cand.count, self.demand_below(threshold_g))
        return float(np.max(bound)) >= threshold_g

    def demand_below(self, peak_limit_g: float) -> LaunchDemand:
        """The launch demand of a launch that never exceeds ``peak_limit_g`` (cached per limit)."""
        demand = self._demand_below.get(peak_limit_g)
        if demand is None:
            p = self.problem
            demand = self._demand_below[peak_limit_g] = launch_demand(
                p.vehicle, p.rail, self.required_speed, self.max_speed_m_s, peak_limit_g)
        return demand

    def peak_lower_bounds_g(self, space: CordSpace, counts, demand: LaunchDemand):
        """No setting of ``counts`` cords that meets ``demand`` peaks lower [g] (one bound per count)."""
        p = self.problem
        return np.maximum(start_acceleration_lower_bound_g(space, counts, p.vehicle, p.rail, demand,
                                                           p.include_cord_mass),
                          release_acceleration_lower_bound_g(space, counts, p.vehicle, demand, p.include_cord_mass))

    def speed_upper_bound_m_s(self, space: CordSpace, n: int) -> float:
        """No setting of ``n`` cords of this space leaves the rail faster [m/s] (:mod:`solver.sizing.reach`)."""
        return exit_speed_upper_bound_m_s(self._launch(space, n, space.strongest_length_m, space.strongest_roller_m),
                                          space.length_range_m)

    def bounded(self, space: CordSpace, objective: Objective) -> list[Candidate]:
        """Every count of one cord, with its lower bound on the objective or the reason it is pruned."""
        return self.bounded_cases([self.case_of(space)], objective)

    def case_bounds(self, case: Case, counts: np.ndarray, objective: Objective) -> tuple[list, np.ndarray]:
        """The rigorous bounds of :func:`pruned_by_bounds`; the peak is bounded at the start and at release,
        the stored energy with the cords' own kinetic energy."""
        p, demand, space = self.problem, case.demand, case.space
        b_lo = space.length_range_m[0]
        cord_mass_lb = CORD_MASS_FRACTION * counts * b_lo * space.mass_kg_per_m if p.include_cord_mass else 0 * counts
        energy_needed = demand.lower_bound_j + 0.5 * cord_mass_lb * case.required_speed_m_s**2
        reasons, accel_lb = pruned_by_bounds(space, counts, case.vehicle, p.rail, demand,
                                             p.requirements.max_acceleration_g, p.include_cord_mass)
        if objective is Objective.MIN_PEAK_ACCELERATION:
            bounds = np.maximum(accel_lb, release_acceleration_lower_bound_g(space, counts, case.vehicle, demand,
                                                                             p.include_cord_mass))
        elif objective is Objective.MIN_CORD_COUNT:
            bounds = counts.astype(float)
        elif objective is Objective.MIN_STORED_ENERGY:
            bounds = np.maximum(energy_needed, counts * space.min_energy_per_cord_j)
        else:
            bounds = counts * b_lo * space.mass_kg_per_m
        return reasons, bounds

    # -- one candidate ---------------------------------------------------------
    def start_point(self, space: CordSpace, n: int, objective: Objective) -> np.ndarray:
        """A start for IPOPT: the best point of a small (b, d) grid by an energy estimate."""
        p = self.problem
        rail, veh = p.rail, p.vehicle
        L, P0, dmax = rail.stroke_m, rail.cord_path_length_m, rail.roller_travel_m
        lo, hi = space.window
        b_lo, b_hi = space.length_range_m
        lengths = np.linspace(b_lo, b_hi, 1 if b_lo == b_hi else 12)
        rollers = np.linspace(0.0, dmax, 1 if dmax == 0 else 12)
        B, D = np.meshgrid(lengths, rollers)
        eps0 = start_strain(B, D, P0)
        epsL = eps0 - L / B
        ok = (eps0 <= hi) & (epsL >= lo)
        if not np.any(ok):
            # The window is a narrow band: put εL on its floor at each length.
            D = np.clip(roller_floor_m(B, lo, L, P0), 0, dmax)
            eps0 = start_strain(B, D, P0)
            epsL = eps0 - L / B
            ok = (eps0 <= hi + 1e-9) & (epsL >= lo - 1e-9)
        curve = space.curve
        e0c = np.clip(eps0, curve.strain_min, curve.strain_max)
        eLc = np.clip(epsL, curve.strain_min, curve.strain_max)
        stored = stored_energy_j(curve, n, B, e0c, eLc)
        m_eff = veh.mass_kg + (CORD_MASS_FRACTION * n * B * space.mass_kg_per_m if p.include_cord_mass else 0)
        need = self.demand.estimate_j + 0.5 * (m_eff - veh.mass_kg) * self.required_speed**2
        start_force = n * curve.force_n(e0c.ravel()).reshape(B.shape)
        peak = (start_force - self.demand.resist_at_rest_n) / m_eff / G
        enough = ok & (stored >= need)
        if objective is Objective.MIN_STORED_ENERGY:
            score = stored
        elif objective is Objective.MIN_CORD_MASS:
            score = B + 1e-3 * peak
        else:
            score = peak
        if np.any(enough):
            idx = np.unravel_index(np.argmin(np.where(enough, score, np.inf)), B.shape)
        else:
            idx = np.unravel_index(np.argmax(np.where(ok, stored, -np.inf)), B.shape)
        b0, d0 = float(B[idx]), float(D[idx])
        net0 = float(start_force[idx]) - self.demand.resist_at_rest_n
        net_end = n * float(curve.force_n(float(eLc[idx]))) - self.demand.resist_at_rest_n
        t0 = linearised_launch_time(max(net0, 1e-3), net_end, L, float(m_eff[idx]) if np.ndim(m_eff) else m_eff)
        return np.array([b0, d0, t0, max(float(peak[idx]), 0.1)])

    def nlp_inputs(self, space: CordSpace, n: int, objective: Objective, speed_required: bool = True):
        """(the thread's NLP for this curve, launch parameters, extra parameters) of one (cord, count).

        Cached for the run: callers must not modify the arrays.
        """
        key = (id(space), n, objective, speed_required)
        cached = self._nlp_inputs.get(key)
        if cached is not None:
            return cached
        slots = segment_slots_for(space.curve.segment_count)
        # The NLP's own decision replaces this launch's length and roller setting.
        launch = self._launch(space, n, space.strongest_length_m, space.strongest_roller_m)
        weights = objective_weights(objective, self.rated_load(space), *nlp_scales([self.case_of(space)], n),
                                    max(self.required_speed, 1.0), maximise_speed=not speed_required)
        extra = np.concatenate([[self.required_speed * (1 + BACKOFF)], weights])
        inputs = sizing_nlp(slots, maximise_speed=not speed_required), pack_parameters(launch, slots), extra
        self._nlp_inputs[key] = inputs
        return inputs

    def rated_load(self, space: CordSpace) -> float | None:
        """:func:`rated_load_on_launch_branch` of one space, computed once per run."""
        key = id(space)
        if key not in self._rated_loads:
            self._rated_loads[key] = worst_rated_load_n([self.case_of(space)])
        return self._rated_loads[key]

    def gentlest_start(self, space: CordSpace, n: int, objective: Objective,
                       acceleration_limit_g: float | None = None) -> np.ndarray | None:
        """A start on the edge where the gentlest launch usually lies, or None when there is none.

        ``acceleration_limit_g``: the peak limit of the NLP it starts (default: the request's; the
        diagnosis's gentlest launch has none).

        At a given start strain, a longer cord with the roller further back
        pulls the same at release but keeps more strain all along the stroke,
        so the gentlest launch tends to have the roller at the strongest
        setting's and the longest cord that still reaches the required speed.
        A Newton iteration in (t_F, b) on the NLP's own grid finds that cord
        length; None when this edge cannot reach the speed (or the objective
        ranks by something else).
        """
        if objective not in (Objective.MIN_PEAK_ACCELERATION, Objective.MIN_CORD_COUNT) or self.out_of_time():
            return None
        roller = space.strongest_roller_m
        rail = self.problem.rail
        lo, hi = space.window
        # The lengths on this edge that keep the NLP's (backed-off) window.
        # The lengths whose start and end strains are the backed-off window's (solver.geometry, inverted).
        b_top = max(space.strongest_length_m, (rail.cord_path_length_m + 2 * roller) / (1 + hi - STRAIN_BACKOFF))
        b_hi = min(space.length_range_m[1],
                   (rail.cord_path_length_m + 2 * roller - rail.stroke_m) / (1 + lo + STRAIN_BACKOFF))
        if roller < rail.roller_travel_m or b_hi <= b_top:
            return None
        nlp, p_launch, extra = self.nlp_inputs(space, n, objective)
        b = self._energy_match_length(space, n, np.linspace(b_top, b_hi, EDGE_ESTIMATE_POINTS), roller)
        t_final = self._launch_time_estimate(space, n, b, roller)
        if t_final is None:
            return None
        x = np.array([b, roller, t_final, 0.0])
        for _ in range(EDGE_NEWTON_STEPS):
            ends, jac, peak = nlp.rail_end(x, p_launch, extra)
            at_longest_with_speed = x[0] >= b_hi and ends[1] >= 0
            if at_longest_with_speed:
                step = np.array([-ends[0] / jac[0, 0], 0.0])   # the speed has margin: settle the time only
            else:
                try:
                    step = np.linalg.solve(jac, -ends)
                except np.linalg.LinAlgError:
                    return None
            # Newton converges quadratically: from this close, the step lands on the root.
            close = abs(ends[0]) <= EDGE_CLOSE_RTOL and (at_longest_with_speed or
                                                         abs(ends[1]) <= EDGE_CLOSE_RTOL * self.required_speed)
            if x[0] <= b_top and step[1] < 0:
                # Even the strongest setting falls short: note its exit speed (to first order in t_F).
                self.strongest_speed_estimates[(space.cord.id, n)] = float(
                    extra[EXTRA["required_speed_m_s"]] + ends[1] + jac[1, 0] * step[0])
                return None
            x[2] += step[0]
            x[0] = min(max(x[0] + step[1], b_top), b_hi)
            if not x[2] > 0:
                return None
            if close:
                x[3] = peak * (1 + 10 * EDGE_CLOSE_RTOL)
                limit = self.problem.requirements.max_acceleration_g if acceleration_limit_g is None else \
                    acceleration_limit_g
                return x if x[3] <= limit * (1 - BACKOFF) else None
        return None

    def _energy_match_length(self, space: CordSpace, n: int, lengths: np.ndarray, rollers) -> float:
        """The length along an edge (``lengths`` [m], ascending, at ``rollers`` [m]) whose stored energy matches the
        launch's estimated need [m]: the first where the surplus runs out, interpolated; the last length when none
        falls short, the first when it already does."""
        rail, curve = self.problem.rail, space.curve
        start = np.clip((rail.cord_path_length_m + 2 * rollers) / lengths - 1, curve.strain_min, curve.strain_max)
        end = np.clip(start - rail.stroke_m / lengths, curve.strain_min, curve.strain_max)
        surplus = n * lengths * (curve.antiderivative_n(start) - curve.antiderivative_n(end)) - self.demand.estimate_j
        if self.problem.include_cord_mass:
            surplus -= 0.5 * CORD_MASS_FRACTION * n * lengths * space.mass_kg_per_m * self.required_speed**2
        short = np.flatnonzero(surplus < 0)
        if short.size == 0:
            return float(lengths[-1])
        k = int(short[0])
        if k == 0:
            return float(lengths[0])
        return float(lengths[k - 1] + (lengths[k] - lengths[k - 1]) * surplus[k - 1] / (surplus[k - 1] - surplus[k]))

    def vertex_start(self, space: CordSpace, n: int, objective: Objective):
        """(a vertex of a least-energy or lightest set's NLP that its certificate accepts, the certificate's
        solution there), or None.

        Tries the active sets of :data:`VERTEX_PAIRS` in turn: on one edge with
        the exit speed, Newton in (t_F, b) along the edge; where two edges meet,
        Newton in t_F alone. The first point that passes
        :meth:`~solver.sizing.nlp.SizingNLP.certify_vertex` is the answer
        (:meth:`solve` verifies it); with none, IPOPT sizes the set as before.
        A fixed cord length has no such vertices here.
        """
        pairs = VERTEX_PAIRS.get(objective)
        b_lo, b_hi = space.length_range_m
        if pairs is None or b_hi <= b_lo or self.out_of_time():
            return None
        rail = self.problem.rail
        window = nlp_window(space)
        plane = vertex.edges(window, rail.stroke_m, rail.cord_path_length_m, rail.roller_travel_m)
        nlp, p_launch, extra = self.nlp_inputs(space, n, objective)
        a_limit = self.problem.requirements.max_acceleration_g
        for first, second in pairs:
            if first == "exit_speed":
                x = self._speed_on_edge(space, n, plane[second], plane, nlp, p_launch, extra)
            else:
                point = vertex.meeting_point(plane[first], plane[second], plane, space.length_range_m)
                x = None if point is None else self._rail_end_at(space, n, *point, nlp, p_launch, extra)
            if x is None:
                continue
            lbx, ubx = decision_box(space.length_range_m, rail.roller_travel_m, x[2], a_limit)
            x = np.clip(x, lbx, ubx)        # as solve() offers a start
            sol = nlp.certify_vertex(x, lbx, ubx, p_launch, extra, window,
                                     rated_known=space.cord.rated_load_n is not None)
            if sol is not None:
                return x, sol
        return None

    def fastest_start(self, space: CordSpace, n: int) -> np.ndarray | None:
        """A start for the NLP maximising exit speed (the diagnosis's fastest allowed launch), or None.

        Where that launch usually lies: the strongest setting, when its peak
        keeps the limit; else, with the roller on its stop, the length whose
        release pull is the limit (a bungee launch peaks at release, as a
        rule), by Newton on the NLP's own release acceleration. Either at the
        launch time that reaches the rail end.
        """
        if self.out_of_time():
            return None
        nlp, p_launch, extra = self.nlp_inputs(space, n, Objective.MIN_PEAK_ACCELERATION, speed_required=False)
        rail = self.problem.rail
        plane = vertex.edges(nlp_window(space), rail.stroke_m, rail.cord_path_length_m, rail.roller_travel_m)
        # The strongest setting of the NLP's (backed-off) window, where that window's top meets the stop.
        strongest = vertex.meeting_point(plane["start_elongation"], plane["roller_travel"], plane,
                                         space.length_range_m) or (space.strongest_length_m, space.strongest_roller_m)
        x = self._rail_end_at(space, n, *strongest, nlp, p_launch, extra)
        limit = self.problem.requirements.max_acceleration_g * (1 - BACKOFF)
        if x is None or x[3] <= limit:
            return x
        if space.strongest_roller_m < rail.roller_travel_m:
            return None
        interval = vertex.lengths_along(plane["roller_travel"], plane, space.length_range_m)
        if interval is None:
            return None
        lo, hi = interval
        for _ in range(EDGE_NEWTON_STEPS):
            release, gradient = nlp.release_acceleration(x, p_launch, extra)
            if abs(release - limit) <= 1e-12 * limit:
                return self._rail_end_at(space, n, float(x[0]), float(x[1]), nlp, p_launch, extra)
            if not gradient[0] < 0:
                return None     # a longer cord must pull less at release
            x[0] = min(max(x[0] - (release - limit) / gradient[0], lo), hi)
        return None

    def _launch_time_estimate(self, space: CordSpace, n: int, b: float, d: float) -> float | None:
        """:func:`linearised_launch_time` of the setting (b, d) [s]; None when its cords cannot start the cradle."""
        launch = self._launch(space, n, b, d)
        net0 = n * float(space.curve.force_n(launch.start_strain)) - self.demand.resist_at_rest_n
        net_end = n * float(space.curve.force_n(launch.end_strain)) - self.demand.resist_at_rest_n
        if net0 <= 0:
            return None
        moving_mass = launch.vehicle.mass_kg + moving_cord_mass_per_m(launch) * b
        return linearised_launch_time(net0, net_end, self.problem.rail.stroke_m, moving_mass)

    def _speed_on_edge(self, space: CordSpace, n: int, edge: vertex.Edge, plane: dict, nlp, p_launch,
                       extra) -> np.ndarray | None:
        """The point of ``edge`` where the launch reaches the rail end at the required speed, or None."""
        interval = vertex.lengths_along(edge, plane, space.length_range_m)
        if interval is None or interval[1] <= interval[0]:
            return None
        lo, hi = interval
        travel = self.problem.rail.roller_travel_m

        def roller(b):          # the interval's ends meet the roller's bounds to rounding: keep it inside them
            return np.clip(edge.roller_at(b), 0.0, travel)

        lengths = np.linspace(lo, hi, EDGE_ESTIMATE_POINTS)
        b = self._energy_match_length(space, n, lengths, roller(lengths))
        t_final = self._launch_time_estimate(space, n, b, float(roller(b)))
        if t_final is None:
            return None
        return self._newton_to_rail_end(np.array([b, roller(b), t_final, 0.0]), nlp, p_launch, extra,
                                        along=(edge.roller_per_length, roller, lo, hi))

    def _rail_end_at(self, space: CordSpace, n: int, b: float, d: float, nlp, p_launch, extra) -> np.ndarray | None:
        """The setting (b, d) with the launch time that reaches the rail end, or None."""
        t_final = self._launch_time_estimate(space, n, b, d)
        if t_final is None:
            return None
        return self._newton_to_rail_end(np.array([b, d, t_final, 0.0]), nlp, p_launch, extra)

    def _newton_to_rail_end(self, x: np.ndarray, nlp, p_launch, extra, along=None) -> np.ndarray | None:
        """Newton from ``x`` = [b, d, t_F, ·] to the rail end: in t_F alone, or, ``along`` an edge (its dd/db, its
        roller at a length, its lengths lo … hi), in (t_F, b) to the required speed too. ``x`` with the peak in
        its last place, or None."""
        held = 0
        for _ in range(EDGE_NEWTON_STEPS):
            if along is None:
                ends, jac, peak = nlp.rail_end(x, p_launch, extra)
                close = abs(ends[0]) <= EDGE_CLOSE_RTOL
                if not jac[0, 0] != 0:      # a degenerate rail (a denormal stroke): no Newton step, no vertex
                    return None
                x[2] -= ends[0] / jac[0, 0]
            else:
                slope, roller, lo, hi = along
                ends, jac, peak = nlp.rail_end(x, p_launch, extra, free=(1.0, slope))
                try:
                    step = np.linalg.solve(jac, -ends)
                except np.linalg.LinAlgError:
                    return None
                close = abs(ends[0]) <= EDGE_CLOSE_RTOL and abs(ends[1]) <= EDGE_CLOSE_RTOL * self.required_speed
                x[2] += step[0]
                length = x[0] + step[1]
                # Held at an end of the edge twice running: the speed is met beyond it, where another edge binds.
                held = held + 1 if not lo <= length <= hi else 0
                if held == 2:
                    return None
                x[0] = min(max(length, lo), hi)
                x[1] = roller(x[0])
            if not x[2] > 0:
                return None
            # Newton converges quadratically: from this close, the step lands on the root.
            if close:
                x[3] = peak
                return x
        return None

    def solve(self, space: CordSpace, n: int, objective: Objective, *, speed_required: bool = True,
              acceleration_limit_g: float | None = None, start: np.ndarray | None = None,
              certified=None, rank_limit: tuple[float, float] | None = None) -> tuple[DesignCandidate | None, "object"]:
        """NLP for one (cord, count), then its verification. Returns (candidate or None, NLP solution).

        ``start`` is a point that already meets the rail-end conditions
        (:meth:`gentlest_start`, :meth:`vertex_start`); without one IPOPT starts
        from the energy estimate. ``certified``: the certificate's solution at
        ``start``, already computed (:meth:`vertex_start`). A solution that
        ranks behind ``rank_limit`` (the last design kept) is not verified: it
        could not be returned anyway.
        """
        if self.out_of_time():
            return None, TIMED_OUT
        p = self.problem
        req = p.requirements
        b_lo, b_hi = space.length_range_m
        nlp, p_launch, extra = self.nlp_inputs(space, n, objective, speed_required)
        x0 = start if start is not None else self.start_point(space, n, objective)
        a_limit = req.max_acceleration_g if acceleration_limit_g is None else acceleration_limit_g
        lbx, ubx = decision_box(space.length_range_m, p.rail.roller_travel_m, x0[2], a_limit)
        x0 = np.clip(x0, lbx, ubx)
        rated = space.cord.rated_load_n
        window = nlp_window(space)
        sol = None
        if start is not None:
            # A start that solves the active constraints may already be the optimum: check before IPOPT.
            sol = certified if certified is not None else nlp.certify_vertex(
                x0, lbx, ubx, p_launch, extra, window, speed_required=speed_required, rated_known=rated is not None)
            self.stats.nlp_certified += int(sol is not None)
        if sol is None:
            sol = nlp.solve(x0, lbx, ubx, p_launch, extra, window, speed_required=speed_required,
                            rated_known=rated is not None, near_optimum=start is not None)
            self.stats.nlp_solves += 1
        if not sol.success and start is not None:
            # The edge was the wrong guess: start again from the energy estimate.
            return self.solve(space, n, objective, speed_required=speed_required,
                              acceleration_limit_g=acceleration_limit_g, rank_limit=rank_limit)
        if not sol.success:
            self.nlp_failures.append(f"{space.cord.id} × {n}: IPOPT {sol.return_status}")
            return None, sol
        if rank_limit is not None and _nlp_rank_key(objective, n, sol, space) > rank_limit:
            return None, sol
        b = float(np.clip(sol.cord_length_m, b_lo, b_hi))
        d = float(np.clip(sol.roller_displacement_m, 0.0, p.rail.roller_travel_m))
        return self.verify(space, n, b, d, objective, speed_required, a_limit, sol.launch_time_s), sol

    def speed_reachable(self, space: CordSpace, n: int) -> bool:
        """Whether this set can reach the required speed within the limits: a cheap look first.

        The set's strongest setting is simulated (or its speed taken from
        :meth:`gentlest_start`); if it falls short, the exit-speed bound of
        :func:`~solver.sizing.reach.set_cannot_reach` may rule the set out, and
        only when that cannot decide is the question settled by an NLP
        maximising exit speed. This saves IPOPT's slow proof of infeasibility
        on the main problem.
        """
        a_max = self.problem.requirements.max_acceleration_g
        if n * space.max_net_energy_per_cord_j >= COMFORTABLE_ENERGY_RATIO * self.demand.estimate_j:
            return True
        if self.out_of_time():
            return True     # not ruled out; the NLP that follows answers nothing either
        launch = self._launch(space, n, space.strongest_length_m, space.strongest_roller_m)
        strongest_speed = self.strongest_speed_estimates.get((space.cord.id, n))
        if strongest_speed is None:
            strongest_speed = 0.0
            try:
                # A coarse grid is enough for a yes/no that the NLP settles either way.
                result = simulate(launch, n_steps=SCREEN_STEPS, compare_without_cord_mass=False)
                if result.exit_speed_m_s >= self.required_speed and result.peak_acceleration_g <= a_max:
                    return True
                strongest_speed = result.exit_speed_m_s
            except LaunchError:
                pass
        if strongest_speed < self.required_speed:
            rail = self.problem.rail
            bound = set_cannot_reach(lambda b, d: self._launch(space, n, b, d), space.window, space.length_range_m,
                                     rail.cord_path_length_m, rail.roller_travel_m, self.required_speed,
                                     strongest_speed, REACH_BOUND_RTOL)
            if bound is not None:
                self.rejections.append(f"{space.cord.id} × {n}: no setting reaches {self.required_speed:.2f} m/s "
                                       f"(the strongest, b = {launch.cords.length_m:.3f} m and roller "
                                       f"{launch.roller_displacement_m:.3f} m, gives {strongest_speed:.2f} m/s; "
                                       f"no setting exceeds {bound:.2f} m/s)")
                return False
        _, sol = self.solve(space, n, Objective.MIN_PEAK_ACCELERATION, speed_required=False)
        if sol.success and sol.exit_speed_m_s < self.required_speed * (1 - VERIFY_RTOL):
            self.rejections.append(f"{space.cord.id} × {n}: reaches at most {sol.exit_speed_m_s:.2f} m/s "
                                   f"within the limits")
            return False
        return True

    def _launch(self, space: CordSpace, n: int, b: float, d: float) -> Launch:
        p = self.problem
        key = id(space)
        if key not in self._loading_curves:
            self._loading_curves[key] = (None if space.cord.unloading is None
                                         else space.cord.loading.scaled(space.force_scale))
        loading = self._loading_curves[key]
        cords = CordSet(space.curve, n, b, mass_kg_per_m=space.mass_kg_per_m, strain_limit=space.cord.strain_limit,
                        loading_curve=loading)
        return Launch(p.vehicle, p.rail, cords, d, include_cord_mass=p.include_cord_mass)

    def verify(self, space: CordSpace, n: int, b: float, d: float, objective: Objective,
               speed_required: bool = True, a_limit: float | None = None,
               launch_time_guess_s: float | None = None) -> DesignCandidate | None:
        """Re-simulate a design on the fine grid; None (with the reason noted) if it breaks a requirement."""
        launch = self._launch(space, n, b, d)
        p = self.problem
        a_max = p.requirements.max_acceleration_g if a_limit is None else a_limit
        checked = checked_launch(launch, space, self.required_speed, a_max, p.rail.roller_travel_m, speed_required,
                                 launch_time_guess_s)
        if isinstance(checked, str):
            self.rejections.append(f"{space.cord.id} × {n}: {checked}")
            return None
        result, margins = checked
        choice = DesignChoice(
            cord_id=space.cord.id, diameter_mm=space.cord.diameter_mm, count=n, cord_length_m=b,
            roller_displacement_m=d,
            preload_force_n=float(n * space.curve.force_n(launch.end_strain)),
        )
        value = objective_value(objective, n, result, launch.cords.cords_mass_kg)
        return DesignCandidate(choice, result, value, margins)

    def add_light_exit_speed(self, candidate: DesignCandidate) -> None:
        """Report the exit speed with the cord mass neglected too (the paper's Assumption 2)."""
        perf = candidate.performance
        if perf.cord_mass_included:
            space = next(s for s in self.spaces if s.cord.id == candidate.design.cord_id)
            d = candidate.design
            launch = self._launch(space, d.count, d.cord_length_m, d.roller_displacement_m)
            light = Launch(launch.vehicle, launch.rail, launch.cords, launch.roller_displacement_m,
                           include_cord_mass=False)
            # Without the cords' moving mass the same work is done about sqrt(m / m_eff) faster.
            guess = perf.launch_time_s * math.sqrt(launch.vehicle.mass_kg / perf.effective_mass_kg)
            perf.exit_speed_without_cord_mass_m_s = exit_speed(light, guess)


def rated_load_on_launch_branch(space: CordSpace) -> float | None:
    """The rated load [N] carried over to the launch branch, where the NLP and the bounds take the start force.

    The rated load holds at lock, on the loading branch. Both branches rise with
    strain, so ``loading(ε0) ≤ R`` exactly when ``launch(ε0) ≤ launch(ε*)`` with
    ``loading(ε*) = R``. None when the cord has no rated load.
    """
    rated, cord = space.cord.rated_load_n, space.cord
    if rated is None or cord.unloading is None:
        return rated
    loading = cord.loading
    target = rated / space.force_scale
    lo = max(loading.strain_min, space.curve.strain_min)
    hi = min(loading.strain_max, space.curve.strain_max)
    if float(loading.force_n(hi)) <= target:
        return float(space.curve.force_n(hi)) + rated      # never reached inside the data: no bound
    if float(loading.force_n(lo)) >= target:
        return 0.0                                        # exceeded everywhere
    strain = brentq(lambda e: float(loading.force_n(e)) - target, lo, hi, xtol=1e-12)
    return float(space.curve.force_n(strain))


def launch_margins(space: CordSpace, launch: Launch, result: LaunchResult, required_speed_m_s: float,
                   max_acceleration_g: float, roller_travel_m: float) -> list[ConstraintMargin]:
    """Every requirement's margin for one simulated launch (positive when met, in the constraint's unit)."""
    lo, hi = space.window
    rows = [
        ("exit_speed", result.exit_speed_m_s, required_speed_m_s, "m/s", +1),
        ("peak_acceleration", result.peak_acceleration_g, max_acceleration_g, "g", -1),
        ("end_elongation", result.end_elongation, lo, "-", +1),
        ("start_elongation", result.start_elongation, hi, "-", -1),
        ("roller_travel", launch.roller_displacement_m, roller_travel_m, "m", -1),
    ]
    if space.cord.rated_load_n is not None:
        # At lock, on the loading branch: the highest force the cords carry.
        rows.append(("rated_load", result.lock_tension_per_cord_n, space.cord.rated_load_n, "N", -1))
    out = []
    for name, value, limit, unit, sense in rows:
        margin = sense * (value - limit)
        relative = margin / max(abs(limit), 1e-9)   # a zero (or denormal) limit: the margin in its own unit
        out.append(ConstraintMargin(name, float(value), float(limit), unit, float(margin), float(relative),
                                    binding=abs(relative) < BINDING_RTOL))
    return out


def size_catapult(problem: DesignProblem, budget: SearchBudget | None = None) -> DesignOutcome:
    """Find the best catapult configuration for ``problem``, or say why there is none.

    Every returned design has been re-simulated and meets every requirement to
    :data:`VERIFY_RTOL` (relative) and :data:`VERIFY_STRAIN_TOL` (elongation).
    ``budget`` is the time budget of a search this sizing is part of (default: a
    new one from ``problem.time_limit_s`` and ``problem.deadline_monotonic_s``);
    past it the answer is the best design found, or the diagnosis so far, with
    ``stats.timed_out`` set.
    """
    check_search(problem)
    run = SizingRun(problem, budget)
    objective = problem.objective
    found = branch_and_bound(run, objective, keep=1 + max(problem.alternatives, 0))
    if found:
        run.add_light_exit_speed(found[0])
    if found:
        best, alternatives = found[0], found[1: 1 + problem.alternatives]
        chosen = next(c for c in problem.cords if c.id == best.design.cord_id)
        run.notes[:0] = chosen.assumption_notes(problem.temperature_c) + best.performance.warnings
    warnings = list(dict.fromkeys(run.notes))
    if found:
        status = run.outcome_status(True)
        message = (f"{best.design.count} × {best.design.cord_id}, b = {best.design.cord_length_m:.3f} m, "
                   f"roller {best.design.roller_displacement_m:.3f} m: "
                   f"{best.performance.exit_speed_m_s:.2f} m/s at {best.performance.peak_acceleration_g:.2f} g peak")
        if run.stats.timed_out:
            message += NOT_PROVEN_NOTE
        outcome = DesignOutcome(True, status, message, run.required_speed, best, alternatives, None,
                                run.stats, warnings)
    else:
        diagnosis = diagnose(run)
        outcome = DesignOutcome(False, "infeasible", diagnosis.message, run.required_speed, None, [], diagnosis,
                                run.stats, warnings)
        if problem.cord_length_m is not None:
            outcome.free_length_alternative = free_length_alternative(problem, run)
        # The diagnosis or the alternative may have used up the budget too.
        note_time_limit(diagnosis, run)
        outcome.message = diagnosis.message
        outcome.status = run.outcome_status(False)
    run.stats.wall_time_ms = run.elapsed_s() * 1e3
    return outcome


def free_length_alternative(problem: DesignProblem, run: ScenarioSearch | None = None) -> DesignCandidate | None:
    """The best design for the same request with the cord length left to the optimiser (a re-sizing).

    Within ``run``'s budget when given: None (and ``run`` timed out) when it runs out first.
    """
    if run is not None and run.out_of_time():
        return None
    free = dataclasses.replace(problem, cord_length_m=None, alternatives=0)
    outcome = size_catapult(free, None if run is None else run.budget)
    if run is not None and outcome.stats.timed_out:
        run.stats.timed_out = True
    return outcome.best


def branch_and_bound(run: ScenarioSearch, objective: Objective, keep: int) -> list:
    """Attempt candidates best-bound first; stop when no bound can enter the ``keep`` best.

    The one search of nominal and robust sizing: ``run`` (a :class:`SizingRun`
    for one scenario, a :class:`solver.field.robust.RobustRun` for several)
    supplies the candidates, their bounds and the attempt of one candidate.
    """
    candidates = run.candidates(objective)
    run.stats.candidates += len(candidates)
    live = [c for c in candidates if c.pruned is None]
    run.stats.pruned += len(candidates) - len(live)
    live.sort(key=lambda c: (c.bound, c.count, c.cord_id))
    found: list = []
    for cand in live:
        if len(found) >= keep:
            threshold = found[keep - 1].objective_value
            if cannot_enter(objective, cand.bound, threshold) or run.cannot_beat(cand, objective, threshold):
                run.stats.pruned += 1
                continue
        if run.out_of_time():
            run.stats.timed_out = True
            break
        rank_limit = run.rank_key(found[keep - 1]) if len(found) >= keep else None
        design = run.attempt(cand, objective, rank_limit)
        if design is not None:
            found.append(design)
            found.sort(key=run.rank_key)
    return found[:keep]


def cannot_enter(objective: Objective, bound: float, threshold: float) -> bool:
    """Whether a candidate whose objective is at least ``bound`` cannot beat ``threshold``."""
    # Equal cord counts tie and are ranked by peak acceleration, so only a larger count is out.
    if objective is Objective.MIN_CORD_COUNT:
        return bound > threshold
    return bound >= threshold * (1 - 1e-9)


def check_search(problem, length_note: str = "", owner: str = "design_problem") -> None:
    """Refuse a sizing request (nominal or robust) whose search is not one the solver takes.

    ``problem`` has ``stall_speed_m_s``, ``cords``, ``max_cords``, ``cord_length_m`` and ``alternatives``;
    errors name them as ``<owner>.<attribute>``.
    """
    def bad(field: str, message: str):
        raise LaunchError("invalid_input", f"{field}: {message}", field=field)

    if not (math.isfinite(problem.stall_speed_m_s) and problem.stall_speed_m_s > 0):
        bad(f"{owner}.stall_speed_m_s", "must be finite and > 0 m/s")
    if not problem.cords:
        bad(f"{owner}.cords", "needs at least one cord to choose from")
    if not 1 <= problem.max_cords <= MAX_CORD_COUNT:
        bad(f"{owner}.max_cords", f"must lie in [1, {MAX_CORD_COUNT}]")
    if problem.cord_length_m is not None and not (math.isfinite(problem.cord_length_m) and problem.cord_length_m > 0):
        bad(f"{owner}.cord_length_m", "must be finite and > 0 m" + length_note)
    if not 0 <= problem.alternatives <= MAX_ALTERNATIVES:
        bad(f"{owner}.alternatives", f"must lie in [0, {MAX_ALTERNATIVES}]")
