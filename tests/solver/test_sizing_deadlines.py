"""Time limits hold in every phase of a sizing, and the same case gives the same status under any load.

The request: the paper's rail (70 kg, L = 5 m, path 14.5 m, roller travel 1 m, T = 250 N, μ = 0.1, 15°)
asked for a stall speed of 26 m/s (29.9 m/s at the rail end) with the cord length fixed at 9 m, over the
whole built-in catalogue: infeasible (some cords fit the window at 9 m, none reaches the speed within
10 g), so the answer runs the search, a diagnosis with NLPs and the free-length alternative (a search and
a diagnosis of its own). Whether a budget has run out is asked of :class:`SearchBudget`; a budget that runs out at the
k-th question lets every phase be stopped in turn, without timing anything.
"""

from __future__ import annotations

import math
import threading
import time

import pytest

import solver.sizing.search as search
from catalog import builtin_catalog
from solver.domain import Rail, Thrust, Vehicle
from solver.sizing import DesignProblem, Objective, size_catapult
from solver.sizing.budget import SearchBudget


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


def test_the_slow_case_is_infeasible_with_an_alternative_when_given_time():
    outcome = size_catapult(slow_infeasible_problem())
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


def _status(problem: DesignProblem):
    outcome = size_catapult(problem)
    return outcome.status, outcome.stats.timed_out, outcome.stats.nlp_solves, outcome.message


def test_the_same_case_gives_the_same_status_under_a_cpu_hog():
    problem = slow_infeasible_problem()
    size_catapult(problem)                                     # builds the NLPs
    started = time.thread_time()
    alone = size_catapult(problem)
    cpu_s = time.thread_time() - started
    # A limit a few times the CPU time the case needs: the case fits. Three threads competing for the
    # interpreter stretch its wall time several-fold, so a wall-clock limit would not hold it; the margin
    # covers the CPU time the contention itself adds (thread switches, cold caches), measured up to 3x on CI.
    limited = slow_infeasible_problem(time_limit_s=6 * cpu_s)
    quiet = _status(limited)
    stop = threading.Event()
    hogs = [threading.Thread(target=_hog, args=(stop,), daemon=True) for _ in range(3)]
    for hog in hogs:
        hog.start()
    try:
        loaded = _status(limited)
    finally:
        stop.set()
        for hog in hogs:
            hog.join()
    assert quiet == loaded
    assert quiet[:3] == ("infeasible", False, alone.stats.nlp_solves)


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
