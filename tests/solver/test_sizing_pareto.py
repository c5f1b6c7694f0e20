"""The Pareto front against the independent brute force of ``bench/bruteforce.py``.

On the paper's rail with two cords (the Ø18 sandow and a synthetic Ø12 scaled from it), the front must

- hold no design that another of its designs dominates (exact comparison);
- hold only designs that meet every requirement when re-launched by the reference's own integrator, with
  the objectives the service reports (peak, cord mass, stored energy) agreeing with the reference's;
- hold no design that a grid brute force over every cord × count × length × roller setting beats: no
  feasible grid point is at least as good in all four objectives and better by 0.1 % in one.
"""

from __future__ import annotations

import numpy as np
import pytest

from solver.sizing.pareto import PARETO_OBJECTIVES, pareto_front
from tests.solver.test_sizing_bruteforce import (SANDOW_18, _synthetic_scaled_cord, bf, paper_case,
                                                  reference_request, service_problem)

BETTER_RTOL = 1e-3            # a grid point must beat a front design by this much in one objective to count
AGREE_RTOL = 1e-3             # service vs reference objectives of the same design
GRID_LENGTHS = 41
GRID_ROLLERS = 41


@pytest.fixture(scope="module")
def case():
    return paper_case(cords=(_synthetic_scaled_cord(12.0), SANDOW_18), max_cords=8)


@pytest.fixture(scope="module")
def front(case):
    answer = pareto_front(service_problem(case))
    assert answer.success and answer.status == "optimal", answer.message
    assert len(answer.points) >= 3, "a front of one design is no front"
    return answer


def reference_objectives(case, point) -> dict[str, float]:
    d = point.candidate.design
    perf = bf.evaluate(reference_request(case), d.cord_id, d.count, d.cord_length_m, d.roller_displacement_m)
    assert perf.violations(reference_request(case)) == [], (d, perf)
    return {"peak_acceleration_g": perf.peak_acceleration_g, "cord_count": float(d.count),
            "cord_mass_kg": perf.cord_mass_kg, "stored_energy_j": perf.stored_energy_j}


def beats(a: dict[str, float], b: dict[str, float], rtol: float) -> bool:
    """``a`` no worse than ``b`` everywhere and better by ``rtol`` (relative) somewhere."""
    return all(a[k] <= b[k] for k in PARETO_OBJECTIVES) and any(a[k] < b[k] * (1 - rtol) for k in PARETO_OBJECTIVES)


def test_no_front_design_dominates_another(front):
    for p in front.points:
        for q in front.points:
            assert not beats(q.objectives, p.objectives, 0.0), (q.objectives, p.objectives)


def test_front_designs_verify_independently(case, front):
    for point in front.points:
        reference = reference_objectives(case, point)
        for name in PARETO_OBJECTIVES:
            assert point.objectives[name] == pytest.approx(reference[name], rel=AGREE_RTOL), (name, point.objectives)
        assert all(m.relative_margin >= -1e-4 or m.unit == "-" for m in point.candidate.margins)


def grid_designs(case) -> dict[str, np.ndarray]:
    """Every feasible point of a cord × count × length × roller grid, with its four objectives (reference model)."""
    request = reference_request(case)
    models = [bf.cord_model(c, request) for c in request.cords]
    rows = {"cord": [], "count": [], "length": [], "roller": []}
    for i, model in enumerate(models):
        span = bf.length_range(model, request)
        if span is None:
            continue
        lengths = np.linspace(span[0], span[1], GRID_LENGTHS)
        d_lo, d_hi = bf._roller_bounds(model, request, lengths)
        d_hi = np.maximum(d_hi, d_lo)
        rollers = d_lo[:, None] + (d_hi - d_lo)[:, None] * np.linspace(0.0, 1.0, GRID_ROLLERS)[None, :]
        for n in range(1, request.max_cords + 1):
            rows["cord"].append(np.full(rollers.size, i))
            rows["count"].append(np.full(rollers.size, n))
            rows["length"].append(np.repeat(lengths, GRID_ROLLERS))
            rows["roller"].append(rollers.ravel())
    cord, count, length, roller = (np.concatenate(rows[k]) for k in ("cord", "count", "length", "roller"))
    out = {k: [] for k in ("count", "peak", "mass", "energy")}
    for start in range(0, cord.size, 4096):
        sl = slice(start, start + 4096)
        batch = bf.make_batch(models, cord[sl], count[sl], length[sl])
        launched = bf.launch_batch(request, batch, roller[sl])
        energy = np.empty(len(batch))
        for i in set(cord[sl].tolist()):
            mine = cord[sl] == i
            energy[mine] = count[sl][mine] * length[sl][mine] * models[i].work_per_unit_length_n(
                launched.end_strain[mine], launched.start_strain[mine])
        feasible = (launched.moving & (launched.exit_speed_m_s >= request.required_speed_m_s * (1 + bf.TIGHTEN))
                    & (launched.peak_acceleration_g <= request.max_acceleration_g * (1 - bf.TIGHTEN)))
        out["count"].append(count[sl][feasible])
        out["peak"].append(launched.peak_acceleration_g[feasible])
        out["mass"].append((count[sl] * length[sl] * batch.cord_mass_kg_per_m)[feasible])
        out["energy"].append(energy[feasible])
    return {k: np.concatenate(v) for k, v in out.items()}


def test_brute_force_finds_nothing_that_dominates_a_front_design(case, front):
    grid = grid_designs(case)
    assert grid["count"].size > 1000, "the grid should hold many feasible designs"
    for point in front.points:
        ref = reference_objectives(case, point)
        no_worse = ((grid["count"] <= ref["cord_count"]) & (grid["peak"] <= ref["peak_acceleration_g"])
                    & (grid["mass"] <= ref["cord_mass_kg"]) & (grid["energy"] <= ref["stored_energy_j"]))
        better = ((grid["count"] < ref["cord_count"])
                  | (grid["peak"] < ref["peak_acceleration_g"] * (1 - BETTER_RTOL))
                  | (grid["mass"] < ref["cord_mass_kg"] * (1 - BETTER_RTOL))
                  | (grid["energy"] < ref["stored_energy_j"] * (1 - BETTER_RTOL)))
        beaten = np.flatnonzero(no_worse & better)
        assert beaten.size == 0, (point.candidate.design, ref, {k: v[beaten[:3]] for k, v in grid.items()})


def test_the_front_spans_the_trade_off(case, front):
    """Its ends are the single-objective optima: the gentlest launch and the lightest set are both on it."""
    from solver.sizing import Objective, size_catapult

    problem = service_problem(case)
    for objective, name in ((Objective.MIN_PEAK_ACCELERATION, "peak_acceleration_g"),
                            (Objective.MIN_CORD_MASS, "cord_mass_kg"),
                            (Objective.MIN_STORED_ENERGY, "stored_energy_j")):
        best = size_catapult(type(problem)(**{**problem.__dict__, "objective": objective, "alternatives": 0})).best
        value = {"peak_acceleration_g": best.performance.peak_acceleration_g,
                 "cord_mass_kg": best.performance.cords_mass_kg,
                 "stored_energy_j": best.performance.stored_energy_j}[name]
        assert min(p.objectives[name] for p in front.points) == pytest.approx(value, rel=1e-3), name
