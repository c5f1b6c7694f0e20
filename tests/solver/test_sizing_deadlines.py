"""Time limits hold in every phase of a sizing, and the same case gives the same status under any load.

The search's time limit is a budget of work (``solver.work``): the same case stops after exactly the same
work, quiet or under a CPU hog; nothing here times anything.

The request: the paper's rail (70 kg, L = 5 m, path 14.5 m, roller travel 1 m, T = 250 N, μ = 0.1, 15°)
asked for a stall speed of 26 m/s (29.9 m/s at the rail end) with the cord length fixed at 9 m, over the
whole built-in catalogue: infeasible (some cords fit the window at 9 m, none reaches the speed within
10 g), so the answer runs the search, a diagnosis with NLPs and the free-length alternative (a search and
a diagnosis of its own). Whether a budget has run out is asked of :class:`SearchBudget`; a budget that runs out at the
k-th question lets every phase be stopped in turn, without timing anything.
"""

from __future__ import annotations

import math
import multiprocessing
import threading
import time

import numpy as np
import pytest

import solver.sizing.search as search
from catalog import builtin_catalog
from solver.domain import Rail, Thrust, Vehicle
from solver.sizing import DesignProblem, Objective, size_catapult
from solver.sizing.problem import DesignOutcome
from solver import work
from solver.simulate import DEFAULT_STEPS, simulate
from solver.sizing.budget import SearchBudget
from solver.sizing.nlp import NLP_STEPS


def slow_infeasible_problem(**changes) -> DesignProblem:
    catalog = builtin_catalog()
    problem = DesignProblem(
        Vehicle(65.0, 5.0, 0.1, Thrust(250.0)), Rail(5.0, math.radians(15.0), 14.5, 1.0), stall_speed_m_s=26.0,
        cords=tuple(catalog.get(i) for i in sorted(catalog.ids)), objective=Objective.MIN_PEAK_ACCELERATION,
        max_cords=16, cord_length_m=9.0, alternatives=3)
    return DesignProblem(**{**problem.__dict__, **changes})


class ExpiresAtQuestion(SearchBudget):
    """A budget that runs out when asked for the ``k``-th time; it logs the phase of every question."""

    def __init__(self, k: int, phases: list[str]):
        super().__init__(None)
        self.k, self.phases, self.asked_in, self.expired_in = k, phases, [], None

    def expired(self) -> bool:
        self.asked_in.append("/".join(self.phases))
        if len(self.asked_in) >= self.k and self.expired_in is None:
            self.expired_in = self.asked_in[-1]
        return self.expired_in is not None


@pytest.fixture
def phases(monkeypatch) -> list[str]:
    """The phase a sizing is in: "search", then "diagnosis", then "alternative"."""
    current = ["search"]
    real_diagnose, real_alternative = search.diagnose, search.free_length_alternative

    def diagnose(run):
        current.append("diagnosis")
        return real_diagnose(run)

    def alternative(problem, run=None):
        current.append("alternative")
        return real_alternative(problem, run)

    monkeypatch.setattr(search, "diagnose", diagnose)
    monkeypatch.setattr(search, "free_length_alternative", alternative)
    return current


@pytest.fixture(scope="module")
def slow_case() -> tuple[DesignOutcome, int]:
    """The slow case, its answer given time (the sizing that builds its NLPs), and the work [µs] a sizing of it
    does once they are built: the same on every run (nothing counted depends on what ran before), so the tests
    that compare with them share one pair of sizings."""
    problem = slow_infeasible_problem()
    full = size_catapult(problem)
    return full, _work_of(problem)


def test_the_slow_case_is_infeasible_with_an_alternative_when_given_time(slow_case):
    outcome, _ = slow_case
    assert outcome.status == "infeasible" and not outcome.stats.timed_out
    assert "time_limit" not in outcome.diagnosis.binding
    assert outcome.stats.nlp_solves > 0


def test_a_budget_that_runs_out_in_any_phase_gives_a_timed_out_answer(phases):
    problem = slow_infeasible_problem()
    whole = ExpiresAtQuestion(10**9, phases)
    full = size_catapult(problem, whole)
    # The first question of each phase (the alternative's own search and diagnosis included).
    first = {path: whole.asked_in.index(path) + 1 for path in dict.fromkeys(whole.asked_in)}
    assert "search/diagnosis" in first and "search/diagnosis/alternative" in first
    for path, k in first.items():
        phases[:] = ["search"]
        budget = ExpiresAtQuestion(k, phases)
        outcome = size_catapult(problem, budget)
        assert budget.expired_in == path
        # A timed-out answer is still an answer: the diagnosis so far, marked as such.
        assert outcome.stats.timed_out and outcome.status == "time_limit" and not outcome.success
        assert outcome.diagnosis is not None and "time_limit" in outcome.diagnosis.binding
        assert "the search stopped at" in outcome.message
        # Nothing the search did not finish is claimed: only what the bounds and the NLPs solved show.
        assert "no cord set starts the cradle" not in outcome.message
        assert set(outcome.diagnosis.binding) <= set(full.diagnosis.binding) | {"time_limit"}
        # Once out of time, no more NLPs: fewer solves than the whole answer's, and no alternative.
        assert outcome.stats.nlp_solves <= full.stats.nlp_solves
        assert outcome.free_length_alternative is None
        if path == "search/diagnosis":
            assert outcome.stats.nlp_solves < full.stats.nlp_solves


def test_a_budget_that_runs_out_in_the_search_keeps_the_best_design_found(phases):
    problem = slow_infeasible_problem(stall_speed_m_s=18.7, cord_length_m=None)
    full = size_catapult(problem)
    assert full.status == "optimal"
    statuses = set()
    for k in range(1, 40):
        phases[:] = ["search"]
        budget = ExpiresAtQuestion(k, phases)
        outcome = size_catapult(problem, budget)
        if budget.expired_in is None:
            break
        assert outcome.stats.timed_out
        statuses.add(outcome.status)
        if outcome.success:
            # The best found so far, verified like any other, and said to be not proven optimal.
            assert outcome.status == "feasible" and "not proven optimal" in outcome.message
            assert outcome.best.objective_value >= full.best.objective_value * (1 - 1e-9)
        else:
            assert outcome.status == "time_limit" and "time_limit" in outcome.diagnosis.binding
            assert budget.expired_in in ("search", "diagnosis")
    assert statuses == {"time_limit", "feasible"}


def test_a_deadline_already_past_stops_before_any_nlp():
    outcome = size_catapult(slow_infeasible_problem(deadline_monotonic_s=time.monotonic() - 1.0))
    assert outcome.status == "time_limit" and outcome.stats.timed_out
    assert outcome.stats.nlp_solves == 0 and outcome.free_length_alternative is None
    assert "time_limit" in outcome.diagnosis.binding and "deadline" in outcome.diagnosis.message


def test_a_tiny_limit_stops_before_any_nlp():
    outcome = size_catapult(slow_infeasible_problem(time_limit_s=1e-6))
    assert outcome.status == "time_limit" and outcome.stats.nlp_solves == 0
    assert "1e-06 s time limit" in outcome.diagnosis.message


def _hog(stop: threading.Event) -> None:
    x = 0
    while not stop.is_set():
        x += 1


def _burn(seconds: float) -> None:
    # A separate process: competes for the cores and their caches, not for the interpreter.
    end = time.monotonic() + seconds
    x = 0
    while time.monotonic() < end:
        x += 1


class CpuHog:
    """Three threads of this process and two processes burning CPU while the block runs."""

    def __enter__(self):
        self.stop = threading.Event()
        self.threads = [threading.Thread(target=_hog, args=(self.stop,), daemon=True) for _ in range(3)]
        self.processes = [multiprocessing.get_context("spawn").Process(target=_burn, args=(120.0,), daemon=True)
                          for _ in range(2)]
        for worker in (*self.threads, *self.processes):
            worker.start()
        return self

    def __exit__(self, *exc):
        self.stop.set()
        for thread in self.threads:
            thread.join()
        for process in self.processes:
            process.terminate()
            process.join()


def _run(problem: DesignProblem):
    """(status, timed out, NLP solves, message, binding requirements, work done [µs]) of one sizing."""
    before = work.done_us()
    outcome = size_catapult(problem)
    binding = tuple(outcome.diagnosis.binding) if outcome.diagnosis is not None else ()
    return (outcome.status, outcome.stats.timed_out, outcome.stats.nlp_solves, outcome.message, binding,
            work.done_us() - before)


def _work_of(problem: DesignProblem) -> int:
    before = work.done_us()
    size_catapult(problem)
    return work.done_us() - before


def test_the_same_case_gives_the_same_status_under_a_cpu_hog(slow_case):
    full, need_us = slow_case
    # A limit a little above the work the case needs: it fits, quiet or loaded, since nothing counted moves.
    limited = slow_infeasible_problem(time_limit_s=1.01 * need_us * 1e-6)
    quiet = _run(limited)
    with CpuHog():
        loaded = _run(limited)
    assert quiet == loaded
    assert quiet[:3] == ("infeasible", False, full.stats.nlp_solves)
    assert quiet[5] == need_us


@pytest.mark.parametrize("fraction", [0.15, 0.5, 0.9])
def test_a_tight_limit_stops_after_exactly_the_same_work_quiet_or_under_a_cpu_hog(fraction, slow_case):
    full, need_us = slow_case
    limited = slow_infeasible_problem(time_limit_s=fraction * need_us * 1e-6)
    quiet = _run(limited)
    with CpuHog():
        loaded = _run(limited)
    # The same point of the work, the same answer: status, solves, diagnosis, work, to the microsecond.
    assert quiet == loaded
    status, timed_out, solves, message, binding, used_us = quiet
    # A limit that binds gives the diagnosis so far, marked as timed out.
    assert status == "time_limit" and timed_out and "time_limit" in binding
    assert "the search stopped at the" in message and "s time limit" in message
    assert solves <= full.stats.nlp_solves and used_us < need_us
    # It stopped at its limit: past it by at most the piece of work under way (an IPOPT solve of at most
    # max_iter iterations, or a verification's simulation), by hand from the unit costs.
    one_solve_us = work.IPOPT_SOLVE_US + 200 * work.IPOPT_ITERATION_PER_STEP_US * NLP_STEPS
    one_check_us = 3 * (work.SIMULATION_US + 12 * (work.INTEGRATION_US + work.RK4_STEP_US * DEFAULT_STEPS))
    assert fraction * need_us <= used_us <= fraction * need_us + one_solve_us + one_check_us


CHARGES = ("charge_ipopt_solve", "charge_nlp_evaluation", "charge_integration", "charge_simulation",
           "charge_candidate_bounds")


def count_charges(monkeypatch, phases: list[str]) -> dict[str, dict[str, int]]:
    """phase -> charge function -> how many times it was called, filled in as the sizing runs."""
    charged: dict[str, dict[str, int]] = {}
    for name in CHARGES:
        real = getattr(work, name)

        def counting(*args, _real=real, _name=name):
            where = charged.setdefault("/".join(phases), {})
            where[_name] = where.get(_name, 0) + 1
            return _real(*args)

        monkeypatch.setattr(work, name, counting)
    return charged


def test_a_limit_of_no_work_does_no_work(phases, monkeypatch):
    charged = count_charges(monkeypatch, phases)
    outcome = size_catapult(slow_infeasible_problem(time_limit_s=0.0))
    assert outcome.status == "time_limit" and outcome.stats.timed_out
    assert outcome.stats.nlp_solves == 0 and outcome.free_length_alternative is None
    assert "time_limit" in outcome.diagnosis.binding and "0 s time limit" in outcome.diagnosis.message
    # Only the candidates' analytic bounds, which come before the first question: no NLP, no integration.
    assert {name for calls in charged.values() for name in calls} == {"charge_candidate_bounds"}


def test_every_phase_charges_its_work(phases, monkeypatch):
    """The search, the diagnosis and the alternative each charge IPOPT solves, evaluations and integrations."""
    charged = count_charges(monkeypatch, phases)
    outcome = size_catapult(slow_infeasible_problem())
    assert outcome.status == "infeasible"
    # Every IPOPT solve of the answer's own stats charges (the alternative's run keeps stats of its own).
    ipopt = sum(c.get("charge_ipopt_solve", 0) for path, c in charged.items() if "alternative" not in path)
    assert ipopt == outcome.stats.nlp_solves > 0
    # Here the bounds prune every candidate of the search (and of the alternative's): the NLPs and the
    # integrations are the diagnoses'.
    for search_phase in ("search", "search/diagnosis/alternative"):
        assert charged[search_phase].get("charge_candidate_bounds", 0) > 0, charged
    for diagnosis in ("search/diagnosis", "search/diagnosis/alternative/diagnosis"):
        # Its NLPs: IPOPT solves, or vertex certificates (NLP evaluations) where its starts are the optima.
        nlp_work = charged[diagnosis].get("charge_ipopt_solve", 0) + charged[diagnosis].get("charge_nlp_evaluation", 0)
        assert nlp_work > 0, charged
        assert charged[diagnosis].get("charge_integration", 0) > 0, charged
    # A feasible case: its search steps along the edge and certifies vertices (NLP evaluations), solves what
    # it cannot certify and verifies by simulation.
    charged.clear()
    phases[:] = ["search"]
    feasible = size_catapult(slow_infeasible_problem(stall_speed_m_s=18.7, cord_length_m=None))
    assert feasible.status == "optimal" and set(charged) == {"search"}
    calls = charged["search"]
    assert calls.get("charge_ipopt_solve", 0) == feasible.stats.nlp_solves
    assert calls["charge_nlp_evaluation"] >= feasible.stats.nlp_certified > 0
    assert calls["charge_integration"] > 0 and calls["charge_simulation"] > 0 and calls["charge_candidate_bounds"] > 0


def test_a_unit_of_work_is_charged_by_what_it_is_not_by_its_time():
    """One IPOPT solve charges its iterations times the NLP's size; one integration its RK4 steps (by hand)."""
    problem = slow_infeasible_problem(stall_speed_m_s=18.7, cord_length_m=None, alternatives=0)
    best = size_catapult(problem).best.design
    run = search.SizingRun(problem)
    space = next(s for s in run.spaces if s.cord.id == best.cord_id)
    objective = Objective.MIN_PEAK_ACCELERATION
    x0 = run.start_point(space, best.count, objective)
    nlp, p_launch, extra = run.nlp_inputs(space, best.count, objective)
    lbx, ubx = search.decision_box(space.length_range_m, problem.rail.roller_travel_m, x0[2],
                                   problem.requirements.max_acceleration_g)
    before = work.done_us()
    sol = nlp.solve(np.clip(x0, lbx, ubx), lbx, ubx, p_launch, extra, search.nlp_window(space))
    assert sol.iterations > 0      # solved or proven infeasible: the charge is its iterations either way
    assert work.done_us() - before == round(work.IPOPT_SOLVE_US +
                                            sol.iterations * work.IPOPT_ITERATION_PER_STEP_US * NLP_STEPS)
    launch = run._launch(space, best.count, best.cord_length_m, best.roller_displacement_m)
    before = work.done_us()
    simulate(launch, n_steps=80, compare_without_cord_mass=False)
    spent = work.done_us() - before - round(work.SIMULATION_US)
    one = round(work.INTEGRATION_US + 80 * work.RK4_STEP_US)
    assert spent > 0 and spent % one == 0      # a whole number of 80-step integrations (the shooting's steps)


def test_robust_sizing_and_its_blame_stop_at_a_past_deadline():
    from solver.field import RobustProblem, size_robust

    problem = slow_infeasible_problem()
    robust = RobustProblem(problem.vehicle, problem.rail, problem.stall_speed_m_s, problem.cords,
                           uav_masses_kg=(55.0, 70.0), temperatures_c=(-10.0, 30.0), max_cords=16,
                           check_grid=None, deadline_monotonic_s=time.monotonic() - 1.0)
    outcome = size_robust(robust)
    assert outcome.status == "time_limit" and outcome.stats.timed_out and outcome.stats.nlp_solves == 0
    assert "deadline" in outcome.message


def test_a_pareto_front_stops_at_a_past_deadline():
    from solver.sizing.pareto import pareto_front

    problem = slow_infeasible_problem(stall_speed_m_s=18.7, cord_length_m=None,
                                      deadline_monotonic_s=time.monotonic() - 1.0)
    front = pareto_front(problem)
    assert front.status == "time_limit" and front.stats.timed_out and front.stats.nlp_solves == 0


def test_a_robust_sizing_stops_after_the_same_work_quiet_or_under_a_cpu_hog():
    from solver.field import RobustProblem, size_robust

    problem = slow_infeasible_problem(stall_speed_m_s=18.7, cord_length_m=None)

    def robust(limit_s):
        return RobustProblem(problem.vehicle, problem.rail, problem.stall_speed_m_s, problem.cords,
                             uav_masses_kg=(55.0, 70.0), temperatures_c=(-10.0, 30.0), max_cords=16,
                             check_grid=None, time_limit_s=limit_s)

    def run(p):
        before = work.done_us()
        outcome = size_robust(p)
        return outcome.status, outcome.stats.timed_out, outcome.stats.nlp_solves, outcome.message, \
            work.done_us() - before

    whole = run(robust(None))
    limited = robust(0.3 * whole[4] * 1e-6)
    quiet = run(limited)
    with CpuHog():
        loaded = run(limited)
    assert quiet == loaded
    assert quiet[1] and quiet[0] in ("feasible", "time_limit") and quiet[2] <= whole[2]
