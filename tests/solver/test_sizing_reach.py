"""The exit-speed bound that rules cord sets out without an NLP (solver/sizing/reach.py).

Checked against settings integrated by the independent reference
(``bench/bruteforce.py``, its own physics and integrator): on a grid of every
admissible length and roller setting, no setting may beat the bound, the
strongest setting must stretch the cords at least as much as any other at
every point of the stroke, and a set declared unable to reach the speed must
have no grid setting that does.
"""

from __future__ import annotations

import numpy as np
import pytest

from solver.sizing.reach import exit_speed_upper_bound_m_s, set_cannot_reach, strongest_setting
from solver.sizing.search import REACH_BOUND_RTOL, SizingRun
from tests.solver.test_sizing_bruteforce import bf, random_case, reference_request, service_problem

GRID = 9
#: The reference's travel-domain RK4 steps, and the relative error its speeds are allowed.
REFERENCE_STEPS = 1000
REFERENCE_RTOL = 1e-5


def _admissible_grid(space, rail):
    """(b, d) pairs [m] inside the window, the path and the roller travel."""
    lo, hi = space.window
    L, P0, dmax = rail.stroke_m, rail.cord_path_length_m, rail.roller_travel_m
    b_lo, b_hi = space.length_range_m
    out = []
    for b in np.linspace(b_lo, b_hi, GRID):
        d_lo = max(0.0, ((1 + lo) * b + L - P0) / 2)
        d_hi = min(dmax, ((1 + hi) * b - P0) / 2)
        if d_hi >= d_lo - 1e-12:
            out.extend((float(b), float(d)) for d in np.linspace(d_lo, max(d_hi, d_lo), GRID))
    return out


def _grid_speeds(request, cord_id: str, count: int, grid) -> np.ndarray:
    """Exit speeds [m/s] of the grid's settings by the reference's vectorised integrator (nan: no launch)."""
    models = [bf.cord_model(c, request) for c in request.cords]
    i = next(k for k, c in enumerate(request.cords) if c.id == cord_id)
    lengths = np.array([b for b, _ in grid])
    batch = bf.make_batch(models, np.full(len(grid), i), np.full(len(grid), count), lengths)
    res = bf.launch_batch(request, batch, np.array([d for _, d in grid]), REFERENCE_STEPS)
    return np.where(res.started & res.moving, res.exit_speed_m_s, np.nan)


def _cases():
    for seed in range(14):
        case = random_case(9000 + seed, "min_peak_acceleration", fixed_length=seed % 4 == 0)
        yield pytest.param(case, id=f"seed{9000 + seed}")


@pytest.mark.parametrize("case", list(_cases()))
def test_no_admissible_setting_beats_the_bound_or_out_stretches_the_strongest(case):
    problem = service_problem(case)
    request = reference_request(case)
    run = SizingRun(problem)
    rail = problem.rail
    checked = 0
    for space in run.spaces:
        if not space.feasible:
            continue
        b_top, d_top = strongest_setting(space.window, space.length_range_m, rail.cord_path_length_m,
                                         rail.roller_travel_m)
        grid = _admissible_grid(space, rail)
        travel = np.array([0.0, 0.5, 1.0]) * rail.stroke_m
        top_strain = (rail.cord_path_length_m + 2 * d_top - travel) / b_top - 1
        for b, d in grid:
            assert np.all((rail.cord_path_length_m + 2 * d - travel) / b - 1 <= top_strain + 1e-12), (b, d)
        for count in sorted({1, max(1, problem.max_cords // 2), problem.max_cords}):
            bound = exit_speed_upper_bound_m_s(run._launch(space, count, b_top, d_top), space.length_range_m)
            speeds = _grid_speeds(request, space.cord.id, count, grid)
            if np.any(np.isfinite(speeds)):
                assert np.nanmax(speeds) <= bound * (1 + REFERENCE_RTOL), (space.cord.id, count, np.nanmax(speeds), bound)
                checked += 1
    assert checked > 0 or not any(s.feasible for s in run.spaces)


def test_a_set_ruled_out_has_no_setting_that_reaches_the_speed():
    """Sets whose strongest setting falls short: ruled out only when no grid setting reaches the speed."""
    ruled_out_sets = 0
    for param in _cases():
        case = param.values[0]
        problem = service_problem(case)
        request = reference_request(case)
        run = SizingRun(problem)
        rail = problem.rail
        for space in (s for s in run.spaces if s.feasible):
            b_top, d_top = strongest_setting(space.window, space.length_range_m, rail.cord_path_length_m,
                                             rail.roller_travel_m)
            for count in range(1, problem.max_cords + 1):
                top = bf.evaluate(request, space.cord.id, count, b_top, d_top, n_steps=REFERENCE_STEPS)
                if top.started and top.moving and top.exit_speed_m_s >= run.required_speed:
                    continue
                bound = set_cannot_reach(lambda b, d: run._launch(space, count, b, d), space.window,
                                         space.length_range_m, rail.cord_path_length_m, rail.roller_travel_m,
                                         run.required_speed, top.exit_speed_m_s if top.moving else 0.0, REACH_BOUND_RTOL)
                if bound is None:
                    continue
                ruled_out_sets += 1
                speeds = _grid_speeds(request, space.cord.id, count, _admissible_grid(space, rail))
                assert not np.any(speeds >= run.required_speed * (1 + REFERENCE_RTOL)), (
                    case.name, space.cord.id, count, np.nanmax(speeds), bound)
    assert ruled_out_sets >= 10   # not vacuous


@pytest.mark.parametrize("cord_path_m, roller_travel_m, window_hi", [(21.0, 1.729, 0.8), (21.0, 1.2, 0.75),
                                                                     (21.0, 0.811, 0.75)])
def test_where_the_travel_binds_the_strongest_setting_has_the_roller_at_its_travel_exactly(cord_path_m,
                                                                                          roller_travel_m, window_hi):
    # At these rails the roller taken from the start-strain ceiling came out a few ulps short of its travel
    # (1.7289999999999992 for 1.729 m), and the sizing's edge start, which needs it at its travel, gave up.
    window = (0.2, window_hi)
    meet = (cord_path_m + 2 * roller_travel_m) / (1 + window_hi)     # where the ceiling meets the travel
    for length_range in ((0.9 * meet, 1.1 * meet), (1.05 * meet, 1.2 * meet)):
        b, d = strongest_setting(window, length_range, cord_path_m, roller_travel_m)
        assert d == roller_travel_m
        assert b == max(meet, length_range[0])
    # Shorter than the meeting point, the ceiling binds: the start strain is the window's top.
    b, d = strongest_setting(window, (0.95 * meet, 0.98 * meet), cord_path_m, roller_travel_m)
    assert b == 0.98 * meet and 0 < d < roller_travel_m
    assert (cord_path_m + 2 * d - b) / b == pytest.approx(window_hi, rel=1e-12)
