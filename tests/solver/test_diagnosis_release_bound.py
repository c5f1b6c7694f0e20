"""The diagnosis skips the fastest-set NLP only for sets that really jerk the cradle over the limit.

Where the release-acceleration bound over the UAV and cradle's mass rules a
(cord, count) out, every setting of that set is simulated on a grid over the
cord's length range and roller travel: each one that keeps the elongation
window must release above the acceleration limit (the simulator's own
release acceleration, net force over UAV + cradle the instant the lock
opens), so the skipped NLP could not have found a design.
"""

import sys
from pathlib import Path

import numpy as np

from solver.domain import LaunchError
from solver.simulate import simulate
from solver.sizing import size_catapult
from solver.sizing.diagnosis import RELEASE_BOUND_RTOL
from solver.sizing.search import SizingRun
from solver.sizing.space import start_acceleration_lower_bound_g

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
import request_family  # noqa: E402

GRID = 9


def skipped_sets(problem):
    """(run, space, count) that the diagnosis of ``problem`` skips by the release bound."""
    run = SizingRun(problem)
    p, req = problem, problem.requirements
    out = []
    for space in (s for s in run.spaces if s.feasible):
        counts = [n for n in range(1, p.max_cords + 1)
                  if start_acceleration_lower_bound_g(space, n, p.vehicle, p.rail, run.demand, p.include_cord_mass,
                                                      energy_needed_j=0.0) <= req.max_acceleration_g]
        if not counts:
            continue
        n_top = max(counts)
        bound = start_acceleration_lower_bound_g(space, n_top, p.vehicle, p.rail, run.demand, p.include_cord_mass,
                                                 energy_needed_j=0.0, over_rest_mass=True)
        if bound > req.max_acceleration_g * (1 + RELEASE_BOUND_RTOL):
            out.append((run, space, n_top))
    return out


def test_every_skipped_set_releases_over_the_limit_at_every_setting_in_the_window():
    problems = request_family.problems()
    infeasible = [p for p in problems[:30] if not size_catapult(p).success]
    checked = 0
    for problem in infeasible:
        for run, space, n in skipped_sets(problem):
            lo, hi = space.window
            b_lo, b_hi = space.length_range_m
            for b in np.linspace(b_lo, b_hi, GRID):
                for d in np.linspace(0.0, problem.rail.roller_travel_m, GRID):
                    launch = run._launch(space, n, float(b), float(d))
                    if not (launch.end_strain >= lo and launch.start_strain <= hi):
                        continue
                    try:
                        release_g = simulate(launch, n_steps=40, compare_without_cord_mass=False).release_acceleration_g
                    except LaunchError:
                        continue     # no launch at all: no design either
                    assert release_g > problem.requirements.max_acceleration_g, (space.cord.id, n, b, d)
                    checked += 1
    # The rule must have fired on the family, or this test proves nothing.
    assert checked > 0


def test_the_bound_over_the_rest_mass_is_at_least_the_bound_over_the_moving_mass():
    problem = request_family.problems()[0]
    run = SizingRun(problem)
    space = next(s for s in run.spaces if s.feasible)
    counts = np.arange(1, problem.max_cords + 1)
    args = (space, counts, problem.vehicle, problem.rail, run.demand, problem.include_cord_mass)
    over_rest = start_acceleration_lower_bound_g(*args, energy_needed_j=0.0, over_rest_mass=True)
    over_moving = start_acceleration_lower_bound_g(*args, energy_needed_j=0.0)
    assert np.all(over_rest >= over_moving)
