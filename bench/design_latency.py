"""Design latency of size_catapult, side by side with a vectorised brute force reaching the same accuracy.

Run: .venv/bin/python bench/design_latency.py [--repeat 50] [--cores 1] [--max-cords 16]

The reference request: a six-cord catalogue with NONLINEAR curves, aero, linear
thrust T0·(1 − v/vs), the cord-mass correction, free cord length, objective
min_peak_acceleration, 3 alternatives. The six curves are SYNTHETIC BENCHMARK
CURVES defined below (the Ø18 line 330 N + 980 N per unit strain with a mild
S-shape, scaled by (d/18)² for d = 10 … 20 mm, 5–7 points each): they are not
catalogue data.

1. size_catapult: one warm-up call (builds the NLPs), then ``--repeat`` timed
   calls; p50 and p99 of time.perf_counter wall time, and the solver's stats.
2. Brute force (bench/bruteforce.py: its own physics, nothing from solver or
   catalog), on the same request, at increasing resolution until its objective
   is as accurate as the service's. The service's answer is the NLP's optimum,
   re-simulated to 1e-4 relative (VERIFY_RTOL), and no brute-force resolution
   beats it (the run prints by how much the finest one falls short), so "as
   accurate" is taken as within 0.01 % of it: looser than the service itself,
   which favours the brute force. The same is printed for 0.5 % (the brute-force
   test's tolerance) for reference. Two variants, each timed at the first
   resolution that is accurate enough (median of a few runs at that
   resolution; the coarser, failed resolutions are not counted, which also
   favours the brute force):
   - "grid + roller root": every cord × count × length grid point, the
     gentlest roller setting by a vectorised bracketed root (exit speed =
     required), lengths zoomed around the best;
   - "plain grid": every cord × count × length × roller grid point.
   The ratio reported is against the faster of the two.

By default the process is pinned to one core (``--cores``) and BLAS/OpenMP are
limited to one thread, so that "p50 on one core" means what it says.
"""

from __future__ import annotations

import argparse
import os
import sys

# One core unless asked otherwise: set before numpy (and its BLAS) is imported.
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import math  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import bruteforce as bf  # noqa: E402

from catalog.cord import Cord  # noqa: E402
from catalog.curves import ForceCurve  # noqa: E402
from solver.domain import Rail, Thrust, Vehicle  # noqa: E402
from solver.sizing import DesignProblem, Objective, Requirements, size_catapult  # noqa: E402

# -- the reference request (SI units) ----------------------------------------------------------------------------
UAV_MASS_KG, CRADLE_MASS_KG, FRICTION = 65.0, 5.0, 0.1
THRUST_STATIC_N, THRUST_ZERO_SPEED_M_S = 300.0, 55.0
WING_AREA_M2, DRAG_COEFFICIENT, LIFT_COEFFICIENT, AIR_DENSITY_KG_M3 = 1.6, 0.06, 0.35, 1.225
STROKE_M, ELEVATION_RAD, CORD_PATH_M, ROLLER_TRAVEL_M = 5.0, math.radians(15.0), 15.5, 1.0
STALL_SPEED_M_S = 18.7
ALTERNATIVES = 3
DIAMETERS_MM = (10, 12, 14, 16, 18, 20)


def synthetic_benchmark_curve(diameter_mm: float) -> tuple[tuple[float, ...], tuple[float, ...], float]:
    """SYNTHETIC BENCHMARK CURVE, not catalogue data: (strains, forces [N], mass [kg/m]) of one cord.

    The Ø18 line F = 330 + 980·ε [N] with a mild S-shape (+45 N·sin(π(ε − 0.5)/0.35): softer below
    the middle of the window, stiffer above it; still monotone), scaled by (d/18)² in force and mass
    (0.29 kg/m at Ø18). Thin cords get 5 points, thick ones 7, between 10 % and 90 % strain.
    """
    k = (diameter_mm / 18.0) ** 2
    points = 5 if diameter_mm <= 12 else (6 if diameter_mm <= 16 else 7)
    strain = np.linspace(0.10, 0.90, points)
    force = k * (330.0 + 980.0 * strain + 45.0 * np.sin(math.pi * (strain - 0.5) / 0.35))
    return tuple(np.round(strain, 6)), tuple(np.round(force, 3)), 0.29 * k


def service_problem(max_cords: int) -> DesignProblem:
    vehicle = Vehicle(UAV_MASS_KG, CRADLE_MASS_KG, FRICTION, Thrust(THRUST_STATIC_N, THRUST_ZERO_SPEED_M_S),
                      WING_AREA_M2, DRAG_COEFFICIENT, LIFT_COEFFICIENT, AIR_DENSITY_KG_M3)
    rail = Rail(STROKE_M, ELEVATION_RAD, CORD_PATH_M, ROLLER_TRAVEL_M)
    cords = []
    for d in DIAMETERS_MM:
        strain, force, mass = synthetic_benchmark_curve(d)
        cords.append(Cord(f"synthetic-{d}", ForceCurve.from_points(strain, force), name=f"synthetic Ø{d}",
                          diameter_mm=float(d), mass_kg_per_m=mass))
    return DesignProblem(vehicle, rail, STALL_SPEED_M_S, tuple(cords), Requirements(),
                         Objective.MIN_PEAK_ACCELERATION, max_cords=max_cords, cord_length_m=None,
                         alternatives=ALTERNATIVES, include_cord_mass=True)


def reference_request(max_cords: int) -> bf.RefRequest:
    cords = []
    for d in DIAMETERS_MM:
        strain, force, mass = synthetic_benchmark_curve(d)
        cords.append(bf.RefCord(f"synthetic-{d}", bf.CurveData(strain, force), mass))
    return bf.RefRequest(
        mass_kg=UAV_MASS_KG + CRADLE_MASS_KG, elevation_rad=ELEVATION_RAD, friction_coefficient=FRICTION,
        stroke_m=STROKE_M, cord_path_length_m=CORD_PATH_M, roller_travel_m=ROLLER_TRAVEL_M,
        required_speed_m_s=1.15 * STALL_SPEED_M_S, max_acceleration_g=10.0, cords=tuple(cords),
        max_cords=max_cords, objective="min_peak_acceleration", thrust_static_n=THRUST_STATIC_N,
        thrust_zero_speed_m_s=THRUST_ZERO_SPEED_M_S, air_density_kg_m3=AIR_DENSITY_KG_M3,
        wing_area_m2=WING_AREA_M2, drag_coefficient=DRAG_COEFFICIENT, lift_coefficient=LIFT_COEFFICIENT,
        include_cord_mass=True)


def _ms(seconds: float) -> str:
    return f"{seconds * 1e3:9.2f} ms"


#: A brute-force variant stops refining once one resolution takes longer than this [s].
BRUTE_FORCE_BUDGET_S = 20.0


#: The best objective any brute-force run of this process found [g].
BRUTE_FORCE_BEST: list[float] = []


def time_brute_force(name: str, levels, run, target: float, runs: int, tolerance: float):
    """First resolution whose objective is within ``tolerance`` of ``target``; its median time over ``runs``."""
    print(f"\n{name}, to within {tolerance:.2%} of the service:")
    for label, kwargs in levels:
        t0 = time.perf_counter()
        out = run(**kwargs)
        first = time.perf_counter() - t0
        value = out.best.objective_value if out.best else math.inf
        BRUTE_FORCE_BEST.append(value)
        gap = value / target - 1.0
        ok = gap <= tolerance
        print(f"  {label:28s} objective {value:9.5f} g ({gap:+.4%})  {_ms(first)}  "
              f"{out.launches:8d} launches{'  <- accurate enough' if ok else ''}")
        if ok:
            times = [first]
            for _ in range(runs - 1):
                t0 = time.perf_counter()
                run(**kwargs)
                times.append(time.perf_counter() - t0)
            return statistics.median(times), label, out
        if first > BRUTE_FORCE_BUDGET_S:
            print(f"  (stopped: one run took more than {BRUTE_FORCE_BUDGET_S:g} s)")
            break
    return math.inf, None, None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=50)
    parser.add_argument("--cores", type=int, default=1, help="pin to this many cores (0: leave as is)")
    parser.add_argument("--max-cords", type=int, default=16)
    parser.add_argument("--brute-runs", type=int, default=3, help="timed runs at the accepted brute-force level")
    parser.add_argument("--accuracy", type=float, default=1e-4,
                        help="relative accuracy the brute force must reach: the service's (default 0.01 %%)")
    parser.add_argument("--loose-tolerance", type=float, default=5e-3,
                        help="a looser accuracy the brute force is also timed to, for reference (0.5 %%)")
    args = parser.parse_args()
    if args.cores and hasattr(os, "sched_setaffinity"):
        available = sorted(os.sched_getaffinity(0))
        os.sched_setaffinity(0, set(available[: args.cores]))
    cpus = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else "?"

    problem = service_problem(args.max_cords)
    request = reference_request(args.max_cords)
    print(f"reference request: {len(problem.cords)} synthetic nonlinear cords "
          f"(Ø{DIAMETERS_MM[0]}–Ø{DIAMETERS_MM[-1]}, synthetic benchmark curves, not catalogue data), aero, "
          f"linear thrust, cord mass, free length, min_peak_acceleration, {ALTERNATIVES} alternatives, "
          f"max_cords {args.max_cords}; CPUs {cpus}")

    t0 = time.perf_counter()
    outcome = size_catapult(problem)
    warm_up = time.perf_counter() - t0
    times = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        outcome = size_catapult(problem)
        times.append(time.perf_counter() - t0)
    t = np.asarray(times)
    p50, p99 = float(np.percentile(t, 50)), float(np.percentile(t, 99))
    best = outcome.best
    d = best.design
    own = bf.evaluate(request, d.cord_id, d.count, d.cord_length_m, d.roller_displacement_m)
    print(f"\nsize_catapult ({outcome.status}): {d.count} × {d.cord_id}, b = {d.cord_length_m:.4f} m, "
          f"roller {d.roller_displacement_m:.4f} m -> {best.performance.exit_speed_m_s:.3f} m/s, "
          f"peak {best.objective_value:.5f} g (brute-force integrator on that design: {own.peak_acceleration_g:.5f} g, "
          f"{own.exit_speed_m_s:.3f} m/s; violations: {own.violations(request) or 'none'})")
    print(f"  binding: {[m.name for m in best.margins if m.binding]}; alternatives: "
          + ", ".join(f"{a.design.count}×{a.design.cord_id} {a.objective_value:.4f} g" for a in outcome.alternatives))
    s = outcome.stats
    print(f"  stats: candidates {s.candidates}, pruned {s.pruned}, nlp_solves {s.nlp_solves}, "
          f"wall_time_ms {s.wall_time_ms:.2f}")
    print(f"  warm-up (builds the NLPs) {_ms(warm_up)}")
    print(f"  latency over {args.repeat} calls: p50 {_ms(p50)}   p99 {_ms(p99)}   "
          f"(min {_ms(float(t.min()))}, max {_ms(float(t.max()))})")
    target = own.peak_acceleration_g

    root_levels = [(f"{nb} lengths, {z} zooms", dict(n_lengths=nb, zoom_levels=z))
                   for nb, z in ((3, 0), (5, 0), (9, 0), (17, 0), (9, 1), (9, 2), (17, 2), (17, 3), (25, 4))]
    grid_levels = [(f"{nb} lengths x {nd} rollers", dict(n_lengths=nb, n_rollers=nd))
                   for nb, nd in ((5, 5), (9, 9), (17, 17), (33, 33), (65, 65))]
    results = {}
    for tolerance in (args.accuracy, args.loose_tolerance):
        t_root, label_root, out_root = time_brute_force(
            "brute force, grid + roller root (bench/bruteforce.py reference_optimum)", root_levels,
            lambda **kw: bf.reference_optimum(request, **kw), target, args.brute_runs, tolerance)
        t_grid, label_grid, out_grid = time_brute_force(
            "brute force, plain grid (bench/bruteforce.py grid_optimum)", grid_levels,
            lambda **kw: bf.grid_optimum(request, **kw), target, args.brute_runs, tolerance)
        results[tolerance] = ((t_root, label_root, out_root), (t_grid, label_grid, out_grid))

    t0 = time.perf_counter()
    fine = bf.reference_optimum(request, n_lengths=33, zoom_levels=5)
    print(f"\nfinest reference (33 lengths, 5 zooms, {time.perf_counter() - t0:.1f} s): "
          f"{fine.best.count} x {fine.best.cord_id}, {fine.best.objective_value:.6f} g")
    BRUTE_FORCE_BEST.append(fine.best.objective_value)

    print("\nsummary (wall time; the brute force: median at its first accurate-enough resolution):")
    print(f"  size_catapult p50 {_ms(p50)}  p99 {_ms(p99)}   target p50 <= 25 ms on one core: "
          f"{'met' if p50 <= 25e-3 else 'NOT met'}")
    finest = min(BRUTE_FORCE_BEST, default=math.inf)
    print(f"  the service's objective {target:.6f} g; the best brute-force answer of every resolution tried "
          f"{finest:.6f} g ({finest / target - 1:+.4%})")
    for tolerance, variants in results.items():
        label = "the service's accuracy" if tolerance == args.accuracy else "for reference only"
        print(f"  to within {tolerance:.2%} of the service's objective ({label}):")
        for name, (tb, label, out) in zip(("grid + roller root", "plain grid"), variants):
            if label is None:
                print(f"    brute force, {name:18s}: not reached at the resolutions tried "
                      "(the slowest one's time is a lower bound)")
            else:
                print(f"    brute force, {name:18s}: {_ms(tb)} at {label} "
                      f"({out.best.count} x {out.best.cord_id}, {out.best.objective_value:.5f} g)")
        fastest = min(v[0] for v in variants)
        if math.isfinite(fastest):
            ratio = fastest / p50
            line = f"    ratio (fastest brute force / service p50): {ratio:.1f}x"
            if tolerance == args.accuracy:
                line += f"   target >= 10x: {'met' if ratio >= 10 else 'NOT met'}"
            print(line)


if __name__ == "__main__":
    main()
