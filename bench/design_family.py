"""In-process sizing time over the seeded request family, feasible and infeasible apart, on one core.

Run: .venv/bin/python bench/design_family.py [--passes 3] [--cores 1] [--json OUT] [--no-brute-force]

The family is bench/request_family.py's 60 design requests (six synthetic
nonlinear user cords, aero, linear thrust, a free cord length; a third of
them infeasible). One warm-up pass builds the NLPs, then ``--passes`` timed
passes call ``size_catapult`` on every request. Printed, with the targets:

- p50 / p99 of the wall time (time.perf_counter) per request, feasible and
  infeasible apart, and the infeasible-to-feasible p50 ratio; the same in the
  thread's CPU time (time.thread_time), which a loaded machine disturbs less;
- the mean IPOPT solves (and KKT-certified vertices) per request of each group;
- the brute-force ratio at the service's accuracy on bench/design_latency.py's
  reference request (its own machinery: the fastest brute force reaching
  0.01 % of the service's objective, over the service's p50 on that request,
  the two timed in turn).

The process is pinned to ``--cores`` cores and BLAS/OpenMP to one thread.
"""

from __future__ import annotations

import os
import sys

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import bruteforce as bf  # noqa: E402
import design_latency  # noqa: E402
import request_family  # noqa: E402

from solver.sizing import size_catapult  # noqa: E402

#: Targets of the family (in-process, one core).
FEASIBLE_P50_TARGET_MS = 15.0
INFEASIBLE_RATIO_TARGET = 2.0
BRUTE_FORCE_RATIO_TARGET = 10.0


def pin(cores: int) -> list[int]:
    if cores and hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, set(sorted(os.sched_getaffinity(0))[:cores]))
    return sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else []


def time_family(problems: list, passes: int) -> dict:
    """Per-request times [ms] and solver counters over ``passes`` passes, after one warm-up pass."""
    feasible = [size_catapult(p).success for p in problems]     # the warm-up pass
    groups = {ok: {"ms": [], "cpu_ms": [], "solves": [], "certified": []} for ok in (True, False)}
    for _ in range(passes):
        for problem, ok in zip(problems, feasible):
            t0, c0 = time.perf_counter(), time.thread_time()
            outcome = size_catapult(problem)
            elapsed_ms, cpu_ms = (time.perf_counter() - t0) * 1e3, (time.thread_time() - c0) * 1e3
            group = groups[ok]
            group["ms"].append(elapsed_ms)
            group["cpu_ms"].append(cpu_ms)
            group["solves"].append(outcome.stats.nlp_solves)
            group["certified"].append(outcome.stats.nlp_certified)
    out = {}
    for ok, name in ((True, "feasible"), (False, "infeasible")):
        g = groups[ok]
        ms = np.asarray(g["ms"])
        out[name] = {"requests": feasible.count(ok), "p50_ms": float(np.percentile(ms, 50)),
                     "p99_ms": float(np.percentile(ms, 99)), "cpu_p50_ms": float(np.percentile(g["cpu_ms"], 50)),
                     "cpu_p99_ms": float(np.percentile(g["cpu_ms"], 99)), "mean_ipopt_solves": float(np.mean(g["solves"])),
                     "mean_certified": float(np.mean(g["certified"]))}
    out["infeasible_to_feasible_p50"] = out["infeasible"]["p50_ms"] / out["feasible"]["p50_ms"]
    out["infeasible_to_feasible_cpu_p50"] = out["infeasible"]["cpu_p50_ms"] / out["feasible"]["cpu_p50_ms"]
    return out


def brute_force_ratio(max_cords: int = 16, repeat: int = 30, brute_runs: int = 3, accuracy: float = 1e-4) -> dict:
    """bench/design_latency.py's brute-force ratio at the service's accuracy, on its reference request.

    The ladders of resolutions find the coarsest brute force as accurate as the service; that one and the
    service are then timed in turn (a brute-force run, then ``repeat // brute_runs`` service calls, ``brute_runs``
    times), so that a slow spell of the host falls on both sides of the ratio rather than on one."""
    problem = design_latency.service_problem(max_cords)
    request = design_latency.reference_request(max_cords)
    outcome = size_catapult(problem)
    d = outcome.best.design
    target = bf.evaluate(request, d.cord_id, d.count, d.cord_length_m, d.roller_displacement_m).peak_acceleration_g
    root_levels = [(f"{nb} lengths, {z} zooms", dict(n_lengths=nb, zoom_levels=z))
                   for nb, z in ((3, 0), (5, 0), (9, 0), (17, 0), (9, 1), (9, 2), (17, 2), (17, 3), (25, 4))]
    grid_levels = [(f"{nb} lengths x {nd} rollers", dict(n_lengths=nb, n_rollers=nd))
                   for nb, nd in ((5, 5), (9, 9), (17, 17), (33, 33), (65, 65))]
    ladders = [("brute force, grid + roller root", root_levels, lambda **kw: bf.reference_optimum(request, **kw)),
               ("brute force, plain grid", grid_levels, lambda **kw: bf.grid_optimum(request, **kw))]
    found = []
    for name, levels, run in ladders:
        seconds, label, _ = design_latency.time_brute_force(name, levels, run, target, 1, accuracy)   # timed below
        if label is not None:
            found.append((seconds, name, label, run, dict(levels)[label]))
    if not found:
        return {"service_p50_ms": float("nan"), "brute_force_s": math.inf, "ratio": None}
    _, name, label, run, kwargs = min(found, key=lambda item: item[0])
    service_s, brute_s = [], []
    for _ in range(max(1, brute_runs)):
        t0 = time.perf_counter()
        run(**kwargs)
        brute_s.append(time.perf_counter() - t0)
        for _ in range(max(1, repeat // max(1, brute_runs))):
            t0 = time.perf_counter()
            size_catapult(problem)
            service_s.append(time.perf_counter() - t0)
    p50, brute = float(np.percentile(service_s, 50)), float(np.median(brute_s))
    print(f"\nside by side: {name} ({label}) median {1e3 * brute:.2f} ms over {len(brute_s)} runs, "
          f"the service p50 {1e3 * p50:.2f} ms over {len(service_s)} calls between them")
    return {"service_p50_ms": p50 * 1e3, "brute_force_s": brute, "brute_force": f"{name}, {label}",
            "ratio": brute / p50}


def _mark(ok: bool) -> str:
    return "met" if ok else "NOT met"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--passes", type=int, default=3, help="timed passes over the family")
    parser.add_argument("--cores", type=int, default=1, help="pin to this many cores (0: leave as is)")
    parser.add_argument("--json", metavar="OUT", help="also write the figures to this JSON file")
    parser.add_argument("--no-brute-force", action="store_true", help="skip the brute-force ratio")
    args = parser.parse_args()
    cpus = pin(args.cores)
    load = os.getloadavg() if hasattr(os, "getloadavg") else None

    problems = request_family.problems()
    print(f"request family: {len(problems)} requests (bench/request_family.py); CPUs {cpus}; "
          f"load average {load}")
    figures = time_family(problems, args.passes)
    figures["brute_force"] = None if args.no_brute_force else brute_force_ratio()
    figures["passes"], figures["cpus"], figures["load_average"] = args.passes, cpus, load

    print(f"\nin-process size_catapult over {args.passes} passes (wall time per request):")
    for name in ("feasible", "infeasible"):
        g = figures[name]
        print(f"  {name:10s} ({g['requests']:2d} requests): p50 {g['p50_ms']:8.2f} ms   p99 {g['p99_ms']:8.2f} ms   "
              f"(CPU p50 {g['cpu_p50_ms']:8.2f} ms, p99 {g['cpu_p99_ms']:8.2f} ms)   "
              f"IPOPT solves/request {g['mean_ipopt_solves']:5.1f}   KKT-certified/request {g['mean_certified']:5.1f}")
    f50 = figures["feasible"]["p50_ms"]
    ratio = figures["infeasible_to_feasible_p50"]
    print(f"  feasible p50 {f50:.2f} ms            target <= {FEASIBLE_P50_TARGET_MS:g} ms on one core: "
          f"{_mark(f50 <= FEASIBLE_P50_TARGET_MS)}")
    print(f"  infeasible / feasible p50 {ratio:.2f}x (CPU time: {figures['infeasible_to_feasible_cpu_p50']:.2f}x)   target <= {INFEASIBLE_RATIO_TARGET:g}x: "
          f"{_mark(ratio <= INFEASIBLE_RATIO_TARGET)}")
    bfr = figures["brute_force"]
    if bfr is not None:
        if bfr["ratio"] is None:
            print("  brute force: not as accurate as the service at the resolutions tried")
        else:
            print(f"  brute-force ratio at the service's accuracy (reference request, service p50 "
                  f"{bfr['service_p50_ms']:.2f} ms): {bfr['ratio']:.1f}x   target >= {BRUTE_FORCE_RATIO_TARGET:g}x: "
                  f"{_mark(bfr['ratio'] >= BRUTE_FORCE_RATIO_TARGET)}")
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=2))


if __name__ == "__main__":
    main()
