"""The CPU cost of each unit of work a search's budget charges (solver/work.py), measured on this machine.

Run: .venv/bin/python bench/work_unit_costs.py [--passes 2]

Sizes bench/request_family.py's 60 design requests (nominal, with their
diagnoses and free-length alternatives) and a few robust sizings of them,
after a warm-up pass that builds the NLPs, and times in the thread's CPU
time (time.thread_time) every piece of work that solver.work charges:

- each IPOPT solve, fitted by least squares as ``a + b · iterations · grid
  steps · scenarios`` -> IPOPT_SOLVE_US, IPOPT_ITERATION_PER_STEP_US;
- each evaluation of the NLP's rail-end conditions or KKT parts, per grid
  step and scenario -> NLP_EVALUATION_PER_STEP_US;
- each numeric integration (a launch function's call), fitted as ``a + b ·
  RK4 steps`` -> INTEGRATION_US, RK4_STEP_US;
- each simulation beside its integrations -> SIMULATION_US;
- the analytic bounds per (cord, count, scenario) -> CANDIDATE_BOUND_US.

It prints the fitted costs next to solver.work's constants, then the check
that matters: per request, the counted work over the CPU time actually
used (the median should be near 1; its spread is what a work count does not
see). Timing figures move with the load: the load average is printed with
them, and the constants carry the date and load of the run they came from.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections import defaultdict
from pathlib import Path

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


class Timings:
    """CPU time of each wrapped call, with the figures its cost depends on; nested calls are subtracted."""

    def __init__(self):
        self.rows: dict[str, list[tuple]] = defaultdict(list)
        self._stack: list[float] = []    # CPU time of nested timed calls, per open call

    def wrap(self, owner, name: str, kind: str, figures):
        """Time ``owner.name``; ``figures(args, out, charged_us)`` gives the row's figures (None: no row)."""
        from solver import work

        real = getattr(owner, name)
        timings = self

        def timed(*args, **kwargs):
            timings._stack.append(0.0)
            before, started = work.done_us(), time.thread_time()
            out = real(*args, **kwargs)
            spent = time.thread_time() - started
            nested = timings._stack.pop()
            if timings._stack:
                timings._stack[-1] += spent
            row = figures(args, out, work.done_us() - before)
            if row is not None:
                timings.rows[kind].append((spent - nested, *row))
            return out

        setattr(owner, name, timed)


def instrument(timings: Timings) -> None:
    from importlib import import_module

    from solver import simulate as simulate_module
    from solver.sizing import nlp, search

    setting_chart = import_module("solver.field.setting_chart")   # the package exports a function of that name

    timings.wrap(nlp.SizingNLP, "solve", "ipopt",
                 lambda a, out, _: (out.iterations, a[0].n_steps, a[0].scenario_count))
    timings.wrap(nlp.SizingNLP, "solve_worst_case", "ipopt",
                 lambda a, out, _: (out.iterations, a[0].n_steps, a[0].scenario_count))
    for name in ("rail_end", "certify_vertex"):
        timings.wrap(nlp.SizingNLP, name, "evaluation", lambda a, out, _: (a[0].n_steps, a[0].scenario_count))
    # A launch function's call integrates only when it is not the last call's repeat (then it charges).
    timings.wrap(simulate_module.LastCall, "__call__", "integration",
                 lambda a, out, charged: (a[0]._steps,) if charged else None)
    # The simulation's own work: what is left of it once its integrations are subtracted.
    for module in (simulate_module, search, setting_chart):
        timings.wrap(module, "simulate", "simulation", lambda a, out, _: ())
    timings.wrap(search.ScenarioSearch, "bounded_cases", "bounds",
                 lambda a, out, _: (len(a[1]) * a[0].problem.max_cords,))


def fit(rows, columns):
    """Least squares of CPU time [µs] on the given regressors; returns the coefficients [µs]."""
    y = np.array([r[0] for r in rows]) * 1e6
    x = np.array([columns(r) for r in rows], dtype=float)
    coefficients, *_ = np.linalg.lstsq(x, y, rcond=None)
    return coefficients


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--passes", type=int, default=2)
    args = parser.parse_args()
    from bench.request_family import problems
    from solver import work
    from solver.field import RobustProblem, size_robust
    from solver.sizing import size_catapult

    family = problems()
    robust = [RobustProblem(p.vehicle, p.rail, p.stall_speed_m_s, p.cords, uav_masses_kg=(p.vehicle.uav_mass_kg * 0.9,
                                                                                          p.vehicle.uav_mass_kg),
                            temperatures_c=(0.0, 30.0), max_cords=p.max_cords, check_grid=None)
              for p in family[:12]]

    def run_all(record_ratio=None):
        for kind, items, fn in (("nominal", family, size_catapult), ("robust", robust, size_robust)):
            for problem in items:
                w0, c0 = work.done_us(), time.thread_time()
                fn(problem)
                if record_ratio is not None:
                    record_ratio[kind].append(((work.done_us() - w0) * 1e-6, time.thread_time() - c0))

    run_all()                                                   # builds every NLP and function
    # The check first, uninstrumented: counted work against the CPU time used, per request.
    ratios: dict[str, list] = defaultdict(list)
    run_all(ratios)
    print(f"load average: {os.getloadavg()}")
    for kind, pairs in ratios.items():
        r = np.array([w / c for w, c in pairs if c > 0])
        total_w, total_c = sum(w for w, _ in pairs), sum(c for _, c in pairs)
        print(f"{kind}: {len(pairs)} requests, counted work / CPU time: median {np.median(r):.2f}, "
              f"p10 {np.percentile(r, 10):.2f}, p90 {np.percentile(r, 90):.2f}; totals {total_w:.2f} s of work "
              f"for {total_c:.2f} s of CPU")
    timings = Timings()
    instrument(timings)
    for _ in range(args.passes):
        run_all()
    rows = timings.rows
    print(f"load average after the fit: {os.getloadavg()}")
    a, b = fit(rows["ipopt"], lambda r: (1.0, r[1] * r[2] * r[3]))
    print(f"IPOPT solves: {len(rows['ipopt'])}; IPOPT_SOLVE_US = {a:.0f}, IPOPT_ITERATION_PER_STEP_US = {b:.2f}")
    (e,) = fit(rows["evaluation"], lambda r: (r[1] * r[2],))
    print(f"NLP evaluations: {len(rows['evaluation'])}; NLP_EVALUATION_PER_STEP_US = {e:.2f}")
    a, b = fit(rows["integration"], lambda r: (1.0, r[1]))
    print(f"integrations: {len(rows['integration'])}; INTEGRATION_US = {a:.0f}, RK4_STEP_US = {b:.3f}")
    (s,) = fit(rows["simulation"], lambda r: (1.0,))
    print(f"simulations: {len(rows['simulation'])}; SIMULATION_US = {s:.0f}")
    (c,) = fit(rows["bounds"], lambda r: (r[1],))
    print(f"bounded candidates: {sum(r[1] for r in rows['bounds'])}; CANDIDATE_BOUND_US = {c:.2f}")
    print("solver.work now: " + ", ".join(f"{n} = {getattr(work, n)}" for n in (
        "IPOPT_SOLVE_US", "IPOPT_ITERATION_PER_STEP_US", "NLP_EVALUATION_PER_STEP_US", "INTEGRATION_US",
        "RK4_STEP_US", "SIMULATION_US", "CANDIDATE_BOUND_US")))


if __name__ == "__main__":
    main()
