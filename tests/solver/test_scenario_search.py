"""The candidates nominal and robust sizing share: one case per scenario, pruned by the first, bounded by the worst.

The combination rule and the NLP's box are checked against hand-written
values; the bounds themselves against the designs both sizings return: a
lower bound on the objective may never exceed the re-simulated objective of
a verified design of the same cord and count.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from solver.field.robust import RobustRun, size_robust
from solver.sizing import DesignProblem, Objective, size_catapult
from solver.sizing.search import BACKOFF, Case, SizingRun, bounded_over_cases, decision_box, worst_objective_value
from tests.solver.test_field_robust import RAIL, STALL_M_S, VEHICLE, cord, problem

OBJECTIVES = list(Objective)


def _case(name: str) -> Case:
    return Case(name, None, 1.0, 20.0, None, None)


def test_pruned_by_the_first_case_that_excludes_a_count_else_bounded_by_the_worst():
    cases = [_case("light"), _case("heavy")]
    per_case = [([None, "energy", None, None], np.array([1.0, 2.0, 3.0, 5.0])),
                ([None, None, "acceleration", "rated_load"], np.array([4.0, 0.5, 1.0, 0.0]))]
    out = bounded_over_cases(cases, np.arange(1, 5), per_case)
    assert [(c.count, c.pruned, c.blame) for c in out] == [(1, None, None), (2, "energy", "light"),
                                                            (3, "acceleration", "heavy"), (4, "rated_load", "heavy")]
    assert out[0].bound == 4.0      # the heavier case's bound
    assert all(c.cases is cases for c in out)


def test_decision_box_for_two_scenarios():
    lbx, ubx = decision_box((2.0, 3.0), 1.5, [0.1, 0.4], 10.0)
    # [b, d1, d2, t1, t2, z]: the time bound is 20 × the longest start time (8 s), else 5 s.
    assert lbx.tolist() == [2.0, 0.0, 0.0, 1e-4, 1e-4, 0.0]
    assert ubx.tolist() == [3.0, 1.5, 1.5, 8.0, 8.0, 10.0 * (1 - BACKOFF)]
    lbx, ubx = decision_box((2.0, 2.0), 0.0, 0.1, 10.0)
    assert lbx.tolist() == [2.0, 0.0, 1e-4, 0.0] and ubx[2] == 5.0


def test_worst_objective_value_takes_the_worst_launch():
    launches = [SimpleNamespace(peak_acceleration_g=6.0, stored_energy_j=900.0),
                SimpleNamespace(peak_acceleration_g=7.5, stored_energy_j=800.0)]
    assert worst_objective_value(Objective.MIN_PEAK_ACCELERATION, 3, launches, 4.2) == 7.5
    assert worst_objective_value(Objective.MIN_STORED_ENERGY, 3, launches, 4.2) == 900.0
    assert worst_objective_value(Objective.MIN_CORD_MASS, 3, launches, 4.2) == 4.2
    assert worst_objective_value(Objective.MIN_CORD_COUNT, 3, launches, 4.2) == 3.0


def _bound_of(candidates, cord_id: str, count: int):
    [cand] = [c for c in candidates if c.cord_id == cord_id and c.count == count]
    return cand


@pytest.mark.parametrize("objective", OBJECTIVES, ids=[o.value for o in OBJECTIVES])
def test_robust_bounds_never_exceed_a_verified_design(objective):
    request = problem(objective=objective, max_cords=10, check_grid=None)
    outcome = size_robust(request)
    assert outcome.success, outcome.message
    candidates = RobustRun(request).candidates(objective)
    assert len(candidates) == request.max_cords   # one cord, every count
    for design in [outcome.best, *outcome.alternatives]:
        cand = _bound_of(candidates, design.cord_id, design.count)
        assert cand.pruned is None
        assert cand.bound <= design.objective_value * (1 + 1e-9)


@pytest.mark.parametrize("objective", OBJECTIVES, ids=[o.value for o in OBJECTIVES])
def test_nominal_bounds_never_exceed_a_verified_design(objective):
    request = DesignProblem(VEHICLE, RAIL, STALL_M_S, (cord(),), objective=objective, max_cords=10, alternatives=2)
    outcome = size_catapult(request)
    assert outcome.success, outcome.message
    run = SizingRun(request)
    candidates = run.candidates(objective)
    assert all(len(c.cases) == 1 and c.cases[0].scenario is None for c in candidates)
    for design in [outcome.best, *outcome.alternatives]:
        cand = _bound_of(candidates, design.design.cord_id, design.design.count)
        assert cand.pruned is None
        assert cand.bound <= design.objective_value * (1 + 1e-9)


def test_a_robust_candidate_is_pruned_by_the_scenario_that_prunes_it_alone():
    request = problem(max_cords=16, check_grid=None)
    both = RobustRun(request).candidates(request.objective)
    alone = {sc: RobustRun(request, [sc]).candidates(request.objective) for sc in request.scenarios}
    for cand in both:
        single = {sc: _bound_of(cands, cand.cord_id, cand.count) for sc, cands in alone.items()}
        if cand.pruned is None:
            assert all(s.pruned is None for s in single.values())
            assert cand.bound == max(s.bound for s in single.values())
        else:
            first = next(sc for sc in request.scenarios if single[sc].pruned is not None)
            assert (cand.blame, cand.pruned) == (first, single[first].pruned)
    assert any(c.pruned for c in both) and any(c.pruned is None for c in both)

