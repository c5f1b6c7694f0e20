"""Vertex certificates (SizingNLP.certify_vertex) against IPOPT on the same NLP.

Where the edge start (SizingRun.gentlest_start) is certified as the NLP's
optimum, IPOPT started from the energy estimate, far from it, must find the
same design; points that are not KKT vertices must not be certified.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from solver.sizing import Objective
from solver.sizing.search import SizingRun
from tests.solver.test_sizing_bruteforce import random_case, service_problem


def test_every_certified_vertex_is_the_optimum_ipopt_finds():
    certified = 0
    for seed in range(40):
        objective = "min_peak_acceleration" if seed % 3 else "min_cord_count"
        problem = service_problem(random_case(7000 + seed, objective, fixed_length=seed % 5 == 0))
        run = SizingRun(problem)
        for space in (s for s in run.spaces if s.feasible):
            for count in range(1, problem.max_cords + 1):
                start = run.gentlest_start(space, count, problem.objective)
                if start is None:
                    continue
                before = run.stats.nlp_certified
                by_vertex, vertex_sol = run.solve(space, count, problem.objective, start=start)
                if run.stats.nlp_certified == before:
                    continue            # left to IPOPT: nothing to compare
                certified += 1
                by_ipopt, ipopt_sol = run.solve(space, count, problem.objective)
                assert ipopt_sol.success, (seed, space.cord.id, count, ipopt_sol.return_status)
                assert vertex_sol.objective == pytest.approx(ipopt_sol.objective, rel=1e-7), (seed, space.cord.id)
                assert vertex_sol.cord_length_m == pytest.approx(ipopt_sol.cord_length_m, rel=1e-6)
                assert vertex_sol.roller_displacement_m == pytest.approx(ipopt_sol.roller_displacement_m, abs=1e-6)
                # Multipliers of an active constraint match IPOPT's in sign (IPOPT may split one
                # between a bound and a constraint that meet at the vertex).
                for mine, theirs in ((vertex_sol.lam_g, ipopt_sol.lam_g), (vertex_sol.lam_x, ipopt_sol.lam_x)):
                    big = np.abs(mine) > 1e-3 * np.max(np.abs(mine))
                    assert np.all(np.sign(mine[big]) == np.sign(theirs[big])), (mine, theirs)
                assert (by_vertex is None) == (by_ipopt is None)
    assert certified >= 30      # the certificate is exercised, not skipped


@pytest.mark.parametrize("objective", [Objective.MIN_STORED_ENERGY, Objective.MIN_CORD_MASS],
                         ids=lambda o: o.value)
def test_every_certified_window_vertex_is_the_optimum_ipopt_finds(objective):
    # SizingRun.vertex_start: a vertex on the edges of the window and the roller's travel, certified before IPOPT.
    certified = 0
    for seed in range(40):
        problem = service_problem(random_case(7100 + seed, objective.value, fixed_length=False))
        run = SizingRun(problem)
        for space in (s for s in run.spaces if s.feasible):
            for count in range(1, problem.max_cords + 1):
                found = run.vertex_start(space, count, objective)
                if found is None:
                    continue
                start, certificate = found
                before = run.stats.nlp_certified
                by_vertex, vertex_sol = run.solve(space, count, objective, start=start)
                assert run.stats.nlp_certified == before + 1     # what vertex_start offers, the certificate takes
                assert vertex_sol.objective == certificate.objective
                certified += 1
                by_ipopt, ipopt_sol = run.solve(space, count, objective)
                assert ipopt_sol.success, (seed, space.cord.id, count, ipopt_sol.return_status)
                # IPOPT stops within its tolerance of the vertex; the vertex is never the worse of the two by more.
                assert vertex_sol.objective <= ipopt_sol.objective * (1 + 1e-7), (seed, space.cord.id, count)
                assert vertex_sol.objective == pytest.approx(ipopt_sol.objective, rel=1e-6), (seed, space.cord.id)
                assert vertex_sol.cord_length_m == pytest.approx(ipopt_sol.cord_length_m, rel=1e-6)
                assert vertex_sol.roller_displacement_m == pytest.approx(ipopt_sol.roller_displacement_m, abs=1e-6)
                assert (by_vertex is None) == (by_ipopt is None)
    assert certified >= 30      # the vertex starts are exercised, not skipped


def test_every_certified_fastest_launch_is_the_one_ipopt_finds():
    # SizingRun.fastest_start: the diagnosis's fastest allowed launch, at the strongest setting (the epigraph on
    # the peak a mere slack there) or on the roller's stop at the peak limit; certified, or IPOPT from there.
    certified = {"slack": 0, "at the limit": 0}
    for seed in range(40):
        problem = service_problem(random_case(7200 + seed, "min_peak_acceleration", fixed_length=False))
        run = SizingRun(problem)
        limit = problem.requirements.max_acceleration_g
        for space in (s for s in run.spaces if s.feasible):
            for count in range(1, problem.max_cords + 1, 3):
                start = run.fastest_start(space, count)
                if start is None:
                    continue
                before = run.stats.nlp_certified
                _, vertex_sol = run.solve(space, count, Objective.MIN_PEAK_ACCELERATION, speed_required=False,
                                          start=start)
                if run.stats.nlp_certified == before:
                    continue            # left to IPOPT: nothing to compare
                certified["at the limit" if vertex_sol.peak_acceleration_g > 0.99 * limit else "slack"] += 1
                _, ipopt_sol = run.solve(space, count, Objective.MIN_PEAK_ACCELERATION, speed_required=False)
                assert ipopt_sol.success, (seed, space.cord.id, count, ipopt_sol.return_status)
                # IPOPT stops within its tolerance of the vertex; the vertex is never the slower by more.
                assert vertex_sol.exit_speed_m_s >= ipopt_sol.exit_speed_m_s * (1 - 1e-7), (seed, space.cord.id)
                assert vertex_sol.exit_speed_m_s == pytest.approx(ipopt_sol.exit_speed_m_s, rel=1e-6)
                assert vertex_sol.cord_length_m == pytest.approx(ipopt_sol.cord_length_m, rel=1e-6)
                assert vertex_sol.roller_displacement_m == pytest.approx(ipopt_sol.roller_displacement_m, abs=1e-6)
    assert certified["slack"] >= 30 and certified["at the limit"] >= 5, certified     # both kinds are exercised


def _on_speed_edge(nlp, p_launch, extra, x):
    """Newton in (t_F, b) at x's roller: a feasible point where only travel, speed and the peak are active."""
    x = np.array(x, dtype=float)
    for _ in range(30):
        ends, jac, peak = nlp.rail_end(x, p_launch, extra)
        if np.all(np.abs(ends) < 1e-12):
            x[3] = peak
            return x
        dt, db = np.linalg.solve(jac, -ends)
        x[0] += db
        x[2] += dt
    raise AssertionError("no edge point")


def test_points_that_are_not_kkt_vertices_are_not_certified():
    problem = service_problem(random_case(7002, "min_peak_acceleration", fixed_length=False))
    run = SizingRun(problem)
    tried = 0
    for space in (s for s in run.spaces if s.feasible):
        for count in range(1, problem.max_cords + 1):
            start = run.gentlest_start(space, count, Objective.MIN_PEAK_ACCELERATION)
            if start is None:
                continue
            nlp, p_launch, extra = run.nlp_inputs(space, count, Objective.MIN_PEAK_ACCELERATION)
            lo, hi = space.window
            lbx = [space.length_range_m[0], 0.0, 1e-4, 0.0]
            ubx = [space.length_range_m[1], problem.rail.roller_travel_m, 10.0, 100.0]
            window = (lo + 2e-7, hi - 2e-7)
            certify = functools.partial(nlp.certify_vertex, lbx=lbx, ubx=ubx, p_launch=p_launch, p_extra=extra,
                                        window=window, rated_known=space.cord.rated_load_n is not None)
            if certify(start) is None:
                continue            # not a vertex of this structure (a rated load, say): IPOPT's case
            # Infeasible: a shorter cord at the same launch time misses the rail end.
            off = np.clip(start * np.array([1 - 1e-3, 1, 1, 1]), lbx, ubx)
            assert certify(off) is None
            # Feasible but not a vertex: the roller off its stop, the length re-solved for the speed.
            inside = start.copy()
            inside[1] -= 0.02 * problem.rail.roller_travel_m
            inside = _on_speed_edge(nlp, p_launch, extra, inside)
            assert certify(inside) is None
            tried += 1
    assert tried > 0
