"""Robust sizing: one cord set for every scenario of a set, a roller setting per scenario.

A customer buys one catapult and flies it with many payloads, in winter and
summer, and perhaps with the engine failing at launch. The scenarios are the
product of a set of UAV masses, a set of cord temperatures and, optionally,
thrust on/lost. The answer is one cord type, count and length, with the
gentlest roller setting for each scenario, chosen so that the *worst*
scenario is as good as possible (by default: the least worst-case peak g).

Method
------
1. Bounds. For every cord and count, each scenario's rigorous bounds of
   :mod:`solver.sizing.space` (energy the cords can store at that
   temperature against the energy that scenario needs; the least release
   acceleration) prune pairs; the robust peak is at least the largest
   scenario bound, which orders the rest best-bound first (the candidates
   of :class:`solver.sizing.search.ScenarioSearch`, the nominal sizing's).
2. One multi-scenario NLP per pair (:class:`solver.sizing.nlp.SizingNLP`, worst case), built once per
   process, thread and structure (scenario count, curve segments, steps)
   from the very :func:`solver.integrator.trajectory_expressions` and force
   model the simulator uses. Decision ``x = [b, d_1…d_K, t_F,1…t_F,K, z, e]``:
   the shared cord length, per-scenario roller setting and launch time, and
   epigraph variables for the worst peak acceleration ``z ≥ a_k,i`` (every
   grid point of every scenario) and the worst stored energy. Each scenario
   meets ``s_k(t_F,k) = L``, its required speed, the window and the
   rated load.
3. Verification. For the NLP's length, every scenario's gentlest setting is
   found on the fine grid by :func:`solver.field.setting_chart.roller_setting`
   and re-simulated by :func:`solver.simulate.simulate`; a design is returned
   only if every scenario meets every requirement (to
   :data:`solver.sizing.search.VERIFY_RTOL`). A chart over a finer
   mass × temperature grid then checks the scenarios' interior.
4. Where nothing works, each scenario is sized alone with
   :func:`solver.sizing.size_catapult`: those impossible even alone are
   named with its diagnosis; otherwise the pair of scenarios that conflict
   (the one needing the most energy against the one most prone to high g)
   is named.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from catalog.cord import Cord
from solver.domain import G, Rail, Thrust, Vehicle
from solver.field.design import FieldDesign, invalid
from solver.field.setting_chart import SettingChart, roller_setting, setting_chart, value_grid
from solver.forces import CORD_MASS_FRACTION, pack_parameters
from solver.limits import MAX_CHECK_CELLS, MAX_SCENARIOS
from solver.geometry import roller_ceiling_m, roller_floor_m, start_strain
from solver.simulate import LaunchResult, linearised_launch_time
from solver.sizing.budget import SearchBudget
from solver.sizing.nlp import WorstCaseSolution, objective_weights, segment_slots_for, worst_case_nlp
from solver.sizing.problem import ConstraintMargin, DesignProblem, Objective, Requirements, SolverStats
from solver.sizing.search import (BACKOFF, NOT_PROVEN_NOTE, Candidate, Case, ScenarioSearch, branch_and_bound,
                                  check_search, checked_launch, decision_box, nlp_scales, nlp_window,
                                  pruned_by_bounds, size_catapult, stored_energy_j, top_speed_m_s,
                                  worst_objective_value, worst_rated_load_n)
from solver.sizing.space import build_space, launch_demand

#: The thread's worst-case NLP for K scenarios and a curve's segment slots (built on first use).
robust_nlp = worst_case_nlp

#: Weight of the least-preload term (relative to the objective's own, which is ~1).
ROLLER_WEIGHT = 1e-4


# -- the request -------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Scenario:
    """One case the catapult must launch.

    Attributes
    ----------
    uav_mass_kg : float
        UAV mass [kg] (the cradle's is added).
    temperature_c : float or None
        Cord temperature [°C]; None: the catalogue force.
    thrust_lost : bool
        Launched with zero thrust (engine out at launch).
    """

    uav_mass_kg: float
    temperature_c: float | None
    thrust_lost: bool = False

    @property
    def label(self) -> str:
        """Short name, e.g. ``"m = 75 kg, T = -20 °C, thrust lost"``."""
        t = "catalogue force" if self.temperature_c is None else f"T = {self.temperature_c:g} °C"
        return f"m = {self.uav_mass_kg:g} kg, {t}" + (", thrust lost" if self.thrust_lost else "")


@dataclass(frozen=True)
class RobustProblem:
    """A robust sizing request: one cord set for every (mass, temperature, thrust) scenario.

    Parameters
    ----------
    vehicle : Vehicle
        The UAV and cradle; ``uav_mass_kg`` is replaced by each scenario's.
    rail : Rail
        Stroke, elevation, cord path [m], roller travel [m].
    stall_speed_m_s : float
        Stall speed [m/s] (at ``stall_speed_reference_mass_kg`` when given).
    cords : tuple of Cord
        The cord types to choose from.
    uav_masses_kg : tuple of float
        UAV masses [kg]; the range's ends are enough where the response is
        monotone, interior points may be added.
    temperatures_c : tuple of float
        Cord temperatures [°C] (ends of the range, or more points).
    include_thrust_lost : bool, default False
        Add every (mass, temperature) again with zero thrust.
    requirements : Requirements
        Speed margin, acceleration limit [g], elongation window: the same for every scenario.
    objective : Objective
        Over the worst case: ``min_peak_acceleration`` (worst peak), ``min_cord_count`` (ties by
        worst peak), ``min_cord_mass``, ``min_stored_energy`` (worst stored energy).
    max_cords : int, default 16
    cord_length_m : float or None
        Fixed un-stretched length [m]; None: chosen by the optimiser (shared by all scenarios).
    alternatives : int, default 3
    derating : float, default 1
        Ageing factor on the cord force [-].
    include_cord_mass : bool, default True
    stall_speed_reference_mass_kg : float or None
        If given, each scenario's stall speed is ``stall_speed_m_s·√(m_UAV / this)``.
    check_grid : tuple of int or None, default (5, 3)
        Masses × temperatures of the interior check chart of the best design (None: no check).
    time_limit_s : float or None
        Work of the search, the blame included, in seconds of the reference machine (:mod:`solver.sizing.budget`).
    deadline_monotonic_s : float or None
        The request's hard stop, a :func:`time.monotonic` instant [s].
    """

    vehicle: Vehicle
    rail: Rail
    stall_speed_m_s: float
    cords: tuple[Cord, ...]
    uav_masses_kg: tuple[float, ...]
    temperatures_c: tuple[float, ...]
    include_thrust_lost: bool = False
    requirements: Requirements = field(default_factory=Requirements)
    objective: Objective = Objective.MIN_PEAK_ACCELERATION
    max_cords: int = 16
    cord_length_m: float | None = None
    alternatives: int = 3
    derating: float = 1.0
    include_cord_mass: bool = True
    stall_speed_reference_mass_kg: float | None = None
    check_grid: tuple[int, int] | None = (5, 3)
    time_limit_s: float | None = None
    deadline_monotonic_s: float | None = None

    def __post_init__(self) -> None:
        masses = value_grid(self.uav_masses_kg, "robust_problem.uav_masses_kg", "kg", positive=True)
        temps = value_grid(self.temperatures_c, "robust_problem.temperatures_c", "°C", positive=False)
        object.__setattr__(self, "uav_masses_kg", masses)
        object.__setattr__(self, "temperatures_c", temps)
        object.__setattr__(self, "cords", tuple(self.cords))
        count = len(masses) * len(temps) * (2 if self.include_thrust_lost else 1)
        if count > MAX_SCENARIOS:
            raise invalid("robust_problem.uav_masses_kg", f"{count} scenarios exceed the {MAX_SCENARIOS} allowed: "
                                                  "give fewer masses or temperatures (the range's ends suffice)")
        check_search(self, length_note=", or omitted", owner="robust_problem")
        if self.include_thrust_lost and self.vehicle.thrust.static_n == 0:
            raise invalid("robust_problem.include_thrust_lost", "the vehicle has no thrust to lose: leave it False")
        if self.check_grid is not None and (len(self.check_grid) != 2 or min(self.check_grid) < 1
                                            or self.check_grid[0] * self.check_grid[1] > MAX_CHECK_CELLS):
            raise invalid("robust_problem.check_grid", f"must be (masses, temperatures), each >= 1, at most "
                                               f"{MAX_CHECK_CELLS} cells, or None")
        ref = self.stall_speed_reference_mass_kg
        if ref is not None and not (math.isfinite(ref) and ref > 0):
            raise invalid("robust_problem.stall_speed_reference_mass_kg", "must be finite and > 0 kg, or omitted")
        for cord in self.cords:
            for t in temps:
                try:
                    cord.force_scale(t, self.derating)
                except ValueError as exc:
                    raise invalid("robust_problem.temperatures_c", f"{exc}: narrow the temperature range") from None

    @property
    def scenarios(self) -> tuple[Scenario, ...]:
        """Every (mass, temperature[, thrust lost]) combination, masses fastest."""
        thrust = (False, True) if self.include_thrust_lost else (False,)
        return tuple(Scenario(m, t, lost) for lost in thrust for t in self.temperatures_c for m in self.uav_masses_kg)

    def stall_speed_at(self, uav_mass_kg: float) -> float:
        ref = self.stall_speed_reference_mass_kg
        return self.stall_speed_m_s if ref is None else self.stall_speed_m_s * math.sqrt(uav_mass_kg / ref)

    def required_speed_m_s(self, uav_mass_kg: float) -> float:
        return (1.0 + self.requirements.speed_margin) * self.stall_speed_at(uav_mass_kg)

    def vehicle_for(self, scenario: Scenario) -> Vehicle:
        thrust = Thrust() if scenario.thrust_lost else self.vehicle.thrust
        return dataclasses.replace(self.vehicle, uav_mass_kg=scenario.uav_mass_kg, thrust=thrust)

    def field_design(self, cord: Cord, count: int, cord_length_m: float, scenario: Scenario | None = None,
                     roller_displacement_m: float = 0.0) -> FieldDesign:
        """The design as a :class:`FieldDesign` (for charts, sensitivities, engine-out), at ``scenario``."""
        vehicle = self.vehicle if scenario is None else self.vehicle_for(scenario)
        return FieldDesign(vehicle, self.rail, cord, count, cord_length_m, self.stall_speed_m_s,
                           roller_displacement_m, self.requirements,
                           None if scenario is None else scenario.temperature_c, self.derating,
                           self.include_cord_mass, self.stall_speed_reference_mass_kg)

    def field_design_for(self, design: "RobustDesign", scenario: Scenario | None = None) -> FieldDesign:
        """A robust answer as a :class:`FieldDesign` at ``scenario`` (its own roller setting), or at the
        request's vehicle with the roller at home (None): for charts, sensitivities and engine-out."""
        cord = next(c for c in self.cords if c.id == design.cord_id)
        roller = 0.0 if scenario is None else design.setting_for(scenario).roller_displacement_m
        return self.field_design(cord, design.count, design.cord_length_m, scenario, roller)


# -- the answer --------------------------------------------------------------------------------------

@dataclass
class ScenarioSetting:
    """One scenario of a robust design: its gentlest roller setting, verified by re-simulation.

    Attributes
    ----------
    scenario : Scenario
    force_scale : float
        Cord force factor at the scenario's temperature [-].
    required_speed_m_s : float
    roller_displacement_m : float
        Gentlest setting meeting the scenario's speed [m].
    set_by : str
        ``exit_speed``, ``end_elongation`` (window floor), ``roller_home``, or ``nlp`` where the
        fine grid put the gentlest setting a hair past a limit and the NLP's own setting was
        verified instead.
    performance : LaunchResult
        The re-simulation at that setting (accelerations in g = 9.81 m/s²).
    margins : list of ConstraintMargin
        Every requirement, positive when met.
    """

    scenario: Scenario
    force_scale: float
    required_speed_m_s: float
    roller_displacement_m: float
    set_by: str
    performance: LaunchResult
    margins: list[ConstraintMargin]

    # -- the re-simulation's headline figures, as the scenario's own ------------------------------------
    @property
    def exit_speed_m_s(self) -> float:
        return self.performance.exit_speed_m_s

    @property
    def peak_acceleration_g(self) -> float:
        return self.performance.peak_acceleration_g

    @property
    def launch_time_s(self) -> float:
        return self.performance.launch_time_s

    @property
    def start_elongation(self) -> float:
        return self.performance.start_elongation

    @property
    def end_elongation(self) -> float:
        return self.performance.end_elongation

    @property
    def max_cord_force_n(self) -> float:
        return self.performance.max_cord_force_n

    @property
    def stored_energy_j(self) -> float:
        return self.performance.stored_energy_j

    @property
    def warnings(self) -> list[str]:
        return list(self.performance.warnings)


@dataclass
class RobustDesign:
    """One cord set that meets every scenario, with each scenario's setting.

    Attributes
    ----------
    cord_id : str
    diameter_mm : float or None
    count : int
    cord_length_m : float
        Shared un-stretched length [m].
    worst_peak_acceleration_g : float
        Largest re-simulated peak over the scenarios [g].
    worst_scenario : Scenario
        The scenario with that peak.
    least_speed_margin_m_s : float
        Smallest ``v_F − v_req`` over the scenarios [m/s].
    objective_value : float
        What the design is ranked by (the worst peak [g], the count, cord mass [kg] or the
        worst stored energy [J]).
    settings : list of ScenarioSetting
        One per scenario, in the problem's order.
    nlp_worst_peak_g : float
        The NLP's own worst peak (its coarse grid) [g].
    interior_check : SettingChart or None
        The design charted over ``check_grid`` masses × temperatures (thrust on).
    interior_feasible : bool or None
        Every cell of that chart is feasible (None: not checked).
    """

    cord_id: str
    diameter_mm: float | None
    count: int
    cord_length_m: float
    worst_peak_acceleration_g: float
    worst_scenario: Scenario
    least_speed_margin_m_s: float
    objective_value: float
    settings: list[ScenarioSetting]
    nlp_worst_peak_g: float
    interior_check: SettingChart | None = None
    interior_feasible: bool | None = None

    def setting_for(self, scenario: Scenario) -> ScenarioSetting:
        for s in self.settings:
            if s.scenario == scenario:
                return s
        raise KeyError(f"scenario {scenario.label} is not one of this design's")


@dataclass(frozen=True)
class ScenarioVerdict:
    """A scenario that makes the request impossible.

    Attributes
    ----------
    scenario : Scenario
    reason : str
        ``impossible_alone`` (no cord set of the request launches it even by itself) or
        ``conflict`` (it can be met alone, but not with the other scenario named in the message).
    message : str
    binding : tuple of str
        The limits the diagnosis found binding (``exit_speed``, ``peak_acceleration``, ...).
    """

    scenario: Scenario
    reason: str
    message: str
    binding: tuple[str, ...] = ()


@dataclass
class RobustOutcome:
    """The answer to a :class:`RobustProblem` (like SciPy's ``OptimizeResult``: always ``success``, ``status``,
    ``message``).

    Attributes
    ----------
    success : bool
    status : str
        ``optimal``, ``feasible`` (time limit hit with a design), ``infeasible`` or ``time_limit``.
    message : str
        The design, or which scenario makes the request impossible and why.
    scenarios : tuple of Scenario
    best : RobustDesign or None
    alternatives : list of RobustDesign
    impossible_scenarios : list of ScenarioVerdict
        Where infeasible: the scenarios to blame.
    stats : SolverStats
    warnings : list of str
    """

    success: bool
    status: str
    message: str
    scenarios: tuple[Scenario, ...]
    best: RobustDesign | None
    alternatives: list[RobustDesign]
    impossible_scenarios: list[ScenarioVerdict]
    stats: SolverStats
    warnings: list[str] = field(default_factory=list)


# -- the search --------------------------------------------------------------------------------------

class RobustRun(ScenarioSearch):
    """One call of :func:`size_robust`: one :class:`~solver.sizing.search.Case` per scenario and cord,
    searched by :func:`solver.sizing.search.branch_and_bound` with the candidates and bounds of
    :class:`~solver.sizing.search.ScenarioSearch`.

    What stays its own (a nominal :class:`~solver.sizing.search.SizingRun` does it differently, and folding
    either into the other would move answers): each case's bounds (:meth:`case_bounds`: the start bound of
    the peak only, the energy without the cords' kinetic energy, a demand not capped by the acceleration
    limit); the start point, a length scan with each scenario's least-energy roller setting; the K-scenario
    worst-case NLP with its stored-energy epigraph and least-preload weight, with no edge start, vertex
    certificate or reachability screen; and the verification at each scenario's gentlest setting on the
    fine grid (:func:`~solver.field.setting_chart.roller_setting`), not at the NLP's.
    """

    def __init__(self, problem: RobustProblem, scenarios: Sequence[Scenario] | None = None,
                 budget: SearchBudget | None = None):
        super().__init__(problem, budget)
        self.scenarios = tuple(problem.scenarios if scenarios is None else scenarios)
        self.blocked: dict[str, str] = {}
        p = problem
        for cord in p.cords:
            cases = []
            for sc in self.scenarios:
                v_req = p.required_speed_m_s(sc.uav_mass_kg)
                space = build_space(cord, p.rail, p.requirements, p.cord_length_m, sc.temperature_c, p.derating,
                                    v_req, p.include_cord_mass)
                cases.append(Case(sc, p.vehicle_for(sc), space.force_scale, v_req, space, None))
            if not cases[0].space.feasible:
                self.blocked[cord.id] = cases[0].space.blocked
                continue
            self.cases[cord.id] = cases
        for i, sc in enumerate(self.scenarios):
            veh = p.vehicle_for(sc)
            v_max = top_speed_m_s([cases[i].space.max_energy_per_cord_j for cases in self.cases.values()],
                                  p.max_cords, veh, p.rail.stroke_m)
            for cases in self.cases.values():
                case = cases[i]
                case.demand = launch_demand(veh, p.rail, case.required_speed_m_s, v_max)

    # -- bounds ------------------------------------------------------------------------------------------
    def case_bounds(self, case: Case, counts: np.ndarray, objective: Objective) -> tuple[list, np.ndarray]:
        """One scenario's :func:`pruned_by_bounds`; the peak bounded at the start only, the stored energy by
        the scenario's need without the cords' kinetic energy (both at least 0)."""
        p, space = self.problem, case.space
        reasons, peak_lb = pruned_by_bounds(space, counts, case.vehicle, p.rail, case.demand,
                                            p.requirements.max_acceleration_g, p.include_cord_mass)
        if objective is Objective.MIN_PEAK_ACCELERATION:
            bounds = np.maximum(peak_lb, 0.0)
        elif objective is Objective.MIN_CORD_COUNT:
            bounds = counts.astype(float)
        elif objective is Objective.MIN_STORED_ENERGY:
            bounds = np.maximum(np.maximum(case.demand.lower_bound_j, counts * space.min_energy_per_cord_j), 0.0)
        else:
            bounds = counts * space.length_range_m[0] * space.mass_kg_per_m
        return reasons, bounds

    def rank_key(self, design: RobustDesign) -> tuple[float, float]:
        return (design.objective_value, design.worst_peak_acceleration_g)

    def attempt(self, cand: Candidate, objective: Objective, rank_limit=None) -> RobustDesign | None:
        if self.out_of_time():
            return None
        design, _ = self.solve(cand)
        return design

    # -- one candidate ------------------------------------------------------------------------------------
    def start_point(self, cand: Candidate) -> np.ndarray:
        """A start for IPOPT from energy estimates: the length whose worst estimated peak is least."""
        p = self.problem
        rail, n, cases = p.rail, cand.count, cand.cases
        L, P0, dmax = rail.stroke_m, rail.cord_path_length_m, rail.roller_travel_m
        lo, hi = cases[0].space.window
        b_lo, b_hi = cases[0].space.length_range_m
        curve = cand.cord.launch_curve()
        mu = cand.cord.mass_kg_per_m or 0.0
        lengths = np.linspace(b_lo, b_hi, 1 if b_hi - b_lo < 1e-9 else 15)
        best, best_score, fallback, fallback_score = None, math.inf, None, -math.inf
        for b in lengths:
            d_floor = max(0.0, roller_floor_m(b, lo, L, P0))
            d_ceil = min(dmax, roller_ceiling_m(b, hi, P0))
            if d_ceil < d_floor:
                continue
            D = np.linspace(d_floor, d_ceil, 40)
            eps0 = np.clip(start_strain(b, D, P0), curve.strain_min, curve.strain_max)
            epsL = np.clip(eps0 - L / b, curve.strain_min, curve.strain_max)
            stored_unit = stored_energy_j(curve, n, b, eps0, epsL)
            cord_ke_mass = CORD_MASS_FRACTION * n * b * mu if p.include_cord_mass else 0.0
            settings, peaks, worst_ratio = [], [], math.inf
            for case in cases:
                need = case.demand.estimate_j + 0.5 * cord_ke_mass * case.required_speed_m_s**2
                stored = case.force_scale * stored_unit
                worst_ratio = min(worst_ratio, stored[-1] / max(need, 1e-9))
                ok = np.flatnonzero(stored >= need)
                i = int(ok[0]) if ok.size else len(D) - 1
                m_eff = case.vehicle.mass_kg + cord_ke_mass
                start = n * case.force_scale * float(curve.force_n(eps0[i]))
                end = n * case.force_scale * float(curve.force_n(epsL[i]))
                net0 = start - case.demand.resist_at_rest_n
                t0 = linearised_launch_time(max(net0, 1e-3), end - case.demand.resist_at_rest_n, L, m_eff)
                settings.append((float(D[i]), t0))
                peaks.append(max(net0, 0.0) / m_eff / G)
            point = (b, settings, max(peaks))
            if worst_ratio >= 1.0:
                score = {Objective.MIN_CORD_MASS: b}.get(p.objective, max(peaks))
                if score < best_score:
                    best, best_score = point, score
            elif worst_ratio > fallback_score:
                fallback, fallback_score = point, worst_ratio
        b0, settings, peak0 = best or fallback or (b_lo, [(0.0, 0.5)] * len(cases), 1.0)
        K = len(cases)
        x0 = np.zeros(2 * K + 3)
        x0[0] = b0
        x0[1:K + 1] = [s[0] for s in settings]
        x0[K + 1:2 * K + 1] = [s[1] for s in settings]
        x0[2 * K + 1] = max(peak0, 0.1)
        x0[2 * K + 2] = 1.0
        return x0

    def solve(self, cand: Candidate) -> tuple[RobustDesign | None, WorstCaseSolution]:
        """The robust NLP for one (cord, count), then every scenario verified by simulation."""
        p = self.problem
        req = p.requirements
        cases, n, K = cand.cases, cand.count, len(cand.cases)
        slots = segment_slots_for(cand.cord.launch_curve().segment_count)
        nlp = worst_case_nlp(K, slots)
        x0 = self.start_point(cand)
        b_lo, b_hi = cases[0].space.length_range_m
        p_launch = np.column_stack([
            pack_parameters(p.field_design(cand.cord, n, float(x0[0]), c.scenario).launch(), slots) for c in cases])
        speeds = np.array([c.required_speed_m_s for c in cases]) * (1 + BACKOFF)
        # The rated load holds at lock on the loading branch; carried over to each scenario's launch branch.
        rated = worst_rated_load_n(cases)
        w = objective_weights(p.objective, rated, *nlp_scales(cases, n),
                              roller_scale_m=max(p.rail.roller_travel_m, 0.1), roller_weight=ROLLER_WEIGHT)
        lbx, ubx = decision_box((b_lo, b_hi), p.rail.roller_travel_m, x0[K + 1:2 * K + 1], req.max_acceleration_g)
        # The worst stored energy's epigraph variable, last.
        lbx, ubx = np.append(lbx, 0.0), np.append(ubx, 1e3)
        x0 = np.clip(x0, lbx, ubx)
        sol = nlp.solve_worst_case(x0, lbx, ubx, p_launch, speeds, w, nlp_window(cases[0].space), rated is not None)
        self.stats.nlp_solves += 1
        if not sol.success:
            self.reject(cand, f"IPOPT {sol.return_status}")
            return None, sol
        b = float(np.clip(sol.cord_length_m, b_lo, b_hi))
        return self.verify(cand, b, sol), sol

    def verify(self, cand: Candidate, b: float, sol: WorstCaseSolution) -> RobustDesign | None:
        """Every scenario's gentlest setting at length ``b``, re-simulated; None if any breaks a requirement."""
        p = self.problem
        settings = []
        for k, case in enumerate(cand.cases):
            design = p.field_design(cand.cord, cand.count, b, case.scenario)
            cell = roller_setting(design)
            d = cell.roller_displacement_m
            if d is None:
                # The fine grid puts this scenario just past a limit at its gentlest setting: try the NLP's own.
                d = float(np.clip(sol.roller_displacement_m[k], 0.0, p.rail.roller_travel_m))
                set_by = "nlp"
            else:
                set_by = cell.set_by
            try:
                launch = design.launch(roller_displacement_m=d)
            except ValueError as err:  # LaunchError (a ValueError): not a launch the cords can give
                checked = f"re-simulation failed: {err}"
            else:
                checked = checked_launch(launch, case.space, case.required_speed_m_s,
                                         p.requirements.max_acceleration_g, p.rail.roller_travel_m)
            if isinstance(checked, str):
                self.reject(cand, f"{case.scenario.label}: {checked}")
                return None
            result, margins = checked
            settings.append(ScenarioSetting(case.scenario, case.force_scale, case.required_speed_m_s, d, set_by,
                                            result, margins))
        peaks = [s.performance.peak_acceleration_g for s in settings]
        worst = int(np.argmax(peaks))
        mass = cand.count * b * (cand.cord.mass_kg_per_m or 0.0)
        value = worst_objective_value(p.objective, cand.count, [s.performance for s in settings], mass)
        return RobustDesign(
            cord_id=cand.cord.id, diameter_mm=cand.cord.diameter_mm, count=cand.count, cord_length_m=b,
            worst_peak_acceleration_g=peaks[worst], worst_scenario=settings[worst].scenario,
            least_speed_margin_m_s=min(s.performance.exit_speed_m_s - s.required_speed_m_s for s in settings),
            objective_value=value, settings=settings, nlp_worst_peak_g=sol.worst_peak_g)

    def interior_check(self, design: RobustDesign) -> None:
        p = self.problem
        if p.check_grid is None:
            return
        cord = next(c for c in p.cords if c.id == design.cord_id)
        nm, nt = p.check_grid
        masses = np.linspace(min(p.uav_masses_kg), max(p.uav_masses_kg), nm) if nm > 1 else [p.uav_masses_kg[0]]
        temps = np.linspace(min(p.temperatures_c), max(p.temperatures_c), nt) if nt > 1 else [p.temperatures_c[0]]
        chart = setting_chart(p.field_design(cord, design.count, design.cord_length_m),
                              [float(m) for m in masses], [float(t) for t in temps])
        design.interior_check = chart
        design.interior_feasible = chart.all_feasible
        for cell in chart.impossible:
            self.notes.append(f"between the scenarios, m = {cell.uav_mass_kg:g} kg at {cell.temperature_c:g} °C is "
                              f"impossible with this design: {cell.message}; add it as a scenario")


def size_robust(problem: RobustProblem) -> RobustOutcome:
    """One cord set (type, count, length) for every scenario of ``problem``, or the scenario that forbids it.

    Parameters
    ----------
    problem : RobustProblem

    Returns
    -------
    RobustOutcome
        ``best`` carries every scenario's gentlest roller setting, each
        re-simulated and meeting every requirement (to ``VERIFY_RTOL``
        relative, ``VERIFY_STRAIN_TOL`` on elongations); where infeasible,
        ``impossible_scenarios`` names the scenarios to blame.
    """
    run = RobustRun(problem)
    found = branch_and_bound(run, problem.objective, keep=1 + problem.alternatives)
    scenarios = run.scenarios
    if found:
        best = found[0]
        run.interior_check(best)
        cord = next(c for c in problem.cords if c.id == best.cord_id)
        notes = list(cord.assumption_notes(problem.temperatures_c[0]))
        for s in best.settings:
            notes.extend(s.performance.warnings)
        status = run.outcome_status(True)
        message = (f"{best.count} × {best.cord_id}, b = {best.cord_length_m:.3f} m for all {len(scenarios)} "
                   f"scenarios: worst peak {best.worst_peak_acceleration_g:.2f} g ({best.worst_scenario.label}); "
                   f"roller " + ", ".join(f"{s.roller_displacement_m:.3f} m" for s in best.settings))
        if run.stats.timed_out:
            message += NOT_PROVEN_NOTE
        outcome = RobustOutcome(True, status, message, scenarios, best, found[1:], [], run.stats,
                                list(dict.fromkeys(notes + run.notes)))
    else:
        verdicts, message = _blame(run)
        status = run.outcome_status(False)
        outcome = RobustOutcome(False, status, message, scenarios, None, [], verdicts, run.stats,
                                list(dict.fromkeys(run.notes)))
    run.stats.wall_time_ms = (time.perf_counter() - run.started) * 1e3
    return outcome


def _blame(run: RobustRun) -> tuple[list[ScenarioVerdict], str]:
    """Which scenarios make the request impossible: alone, or as a conflicting pair."""
    p = run.problem
    if run.blocked and not run.cases:
        text = "; ".join(run.blocked.values())
        return ([ScenarioVerdict(s, "impossible_alone", text, ("elongation_window",)) for s in run.scenarios],
                f"No cord of the request fits the rail: {text}.")
    verdicts = []
    for sc in run.scenarios:
        # The per-request budget covers the whole answer, the blame included.
        if run.out_of_time():
            break
        single = DesignProblem(p.vehicle_for(sc), p.rail, p.stall_speed_at(sc.uav_mass_kg), p.cords, p.requirements,
                               Objective.MIN_PEAK_ACCELERATION, p.max_cords, p.cord_length_m, alternatives=0,
                               include_cord_mass=p.include_cord_mass, temperature_c=sc.temperature_c,
                               derating=p.derating, time_limit_s=p.time_limit_s,
                               deadline_monotonic_s=p.deadline_monotonic_s)
        outcome = size_catapult(single, run.budget)
        run.stats.nlp_solves += outcome.stats.nlp_solves
        if outcome.stats.timed_out:
            run.stats.timed_out = True
            break
        if not outcome.success:
            binding = tuple(outcome.diagnosis.binding) if outcome.diagnosis is not None else ()
            verdicts.append(ScenarioVerdict(sc, "impossible_alone", outcome.message, binding))
    if run.stats.timed_out and not verdicts:
        return [], _out_of_time_text(run)
    if verdicts:
        names = "; ".join(f"scenario {v.scenario.label} is impossible even alone: {v.message.rstrip('.')}"
                          for v in verdicts)
        return verdicts, f"No single cord set works for every scenario: {names}"
    # Every scenario alone is possible: find the pair that conflicts.
    cases = next(iter(run.cases.values()))
    hungry = max(range(len(cases)), key=lambda i: cases[i].demand.lower_bound_j / cases[i].force_scale)
    lively = min(range(len(cases)), key=lambda i: (cases[i].vehicle.mass_kg / cases[i].force_scale,
                                                   -cases[i].vehicle.thrust.static_n))
    pair = [run.scenarios[hungry], run.scenarios[lively]] if hungry != lively else [run.scenarios[hungry]]
    sub = RobustRun(dataclasses.replace(p, check_grid=None), pair, run.budget)
    found_pair = branch_and_bound(sub, sub.problem.objective, keep=1) if len(pair) == 2 else None
    if sub.stats.timed_out:
        run.stats.timed_out = True
        return [], _out_of_time_text(run)
    if len(pair) == 2 and not found_pair:
        a, b = pair
        why = _prune_summary(sub, p.requirements.max_acceleration_g)
        text = (f"scenarios {a.label} (it needs the most cord energy) and {b.label} (it is the most prone to high "
                f"acceleration) cannot be met by one cord set" + (f" ({why})" if why else "")
                + ": narrow the mass or temperature range, allow more acceleration, or a longer stroke")
        return [ScenarioVerdict(a, "conflict", text, ("exit_speed",)),
                ScenarioVerdict(b, "conflict", text, ("peak_acceleration",))], f"No single cord set works: {text}"
    text = ("each scenario can be met alone, and the two extreme ones together, but no cord set meets all "
            f"{len(run.scenarios)} together within max_cords = {p.max_cords}")
    if run.rejections:
        text += "; " + "; ".join(run.rejections[:3])
    return [], f"No single cord set works: {text}"


def _out_of_time_text(run: RobustRun) -> str:
    return (f"{run.budget.describe()} ran out before a cord set or the scenario to blame was found: "
            "narrow the catalogue (search.cord_ids) or the scenario set")


def _prune_summary(run: RobustRun, a_max: float) -> str:
    """Per cord, which counts each scenario's bound excluded, e.g. ``sandow-18: 1–4 cords store too little
    for m = 90 kg, …; 5–16 cords exceed 10 g for m = 20 kg, …``."""
    words = {"energy": "store too little energy for", "acceleration": f"exceed {a_max:g} g at release for",
             "rated_load": "exceed the rated load for"}
    parts = []
    by_cord: dict[str, list[Candidate]] = {}
    for cand in run.considered:
        by_cord.setdefault(cand.cord.id, []).append(cand)
    for cord_id, cands in by_cord.items():
        runs: list[list] = []
        for cand in sorted(cands, key=lambda c: c.count):
            key = (cand.pruned, cand.blame)
            if runs and runs[-1][0] == key and runs[-1][2] == cand.count - 1:
                runs[-1][2] = cand.count
            else:
                runs.append([key, cand.count, cand.count])
        text = []
        for (reason, blame), first, last in runs:
            counts = f"{first}" if first == last else f"{first}–{last}"
            if reason is None:
                text.append(f"{counts} cords failed in the NLP or its verification")
            else:
                text.append(f"{counts} cords {words.get(reason, reason)} {blame.label}")
        parts.append(f"{cord_id}: " + ", ".join(text))
    return "; ".join(parts)
