"""A solver worker's memory and time over many user cords, half of them with many points.

Run:
    .venv/bin/python bench/memory.py                      # the target: 1 000 designs over 100 cords
    .venv/bin/python bench/memory.py --designs 40 --cords 8 --max-points 1000   # a quick run

One process does what a solver worker does (``app.services.jobs``): it warms up,
then runs design jobs one after another, exactly as the pool would hand them
over (``designs.prepare`` then ``designs.job_for``: sizing, diagnosis,
engine-out, sensitivities). The requests are :mod:`bench.request_family`'s
(seeded), each searching ONE user cord; the cords are SYNTHETIC BENCHMARK
CURVES: the family's Ø-scaled 330 N + 980 N per unit strain line, bent by a
seeded S-shape and a small seeded ripple, in pairs of one diameter: one with
5–9 points ("few"), one
with 200 … ``--max-points`` points ("many", the last exactly that many); a third
of the pairs with an unloading branch. Design ``i`` sends request ``i // 2`` to cord
``i mod --cords`` (so each request goes to a few-point and a many-point cord),
every cord is used ``designs / cords`` times, and a cord's first design pays for
whatever its curve's structure needs built.

It prints the resident set size (``/proc/self/statm``) after the warm-up, at
the end and its peak (sampled every 20 ms during the designs; the process's ``ru_maxrss``, warm-up
included, beside it),
the solver cache's figures, and the per-design time of few-point and
many-point cords (median and mean; first use of a cord apart), with the
targets beside them. Exit status 1 if a target is missed.
"""

from __future__ import annotations

import argparse
import math
import os
import resource
import statistics
import sys
import threading
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from bench.request_family import DIAMETERS_MM, family  # noqa: E402

SEED = 1919
#: The worker's memory target [MB of RSS].
RSS_LIMIT_MB = 600.0
#: Many-point cords may cost at most this much more time per design than few-point ones (timing noise
#: of a shared machine) [-].
TIME_RATIO_LIMIT = 1.25
FEW_POINTS = (5, 10)          # 5 … 9
MANY_POINTS_MIN = 200


def rss_mb() -> float:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


class PeakSampler:
    """The largest RSS seen, sampled every ``interval_s`` by a thread (builds peak inside a design)."""

    def __init__(self, interval_s: float = 0.02):
        self.peak_mb = rss_mb()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, args=(interval_s,), daemon=True)
        self._thread.start()

    def _run(self, interval_s: float) -> None:
        while not self._stop.wait(interval_s):
            self.peak_mb = max(self.peak_mb, rss_mb())

    def stop(self) -> float:
        self._stop.set()
        self._thread.join()
        return self.peak_mb


def max_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def bench_cords(count: int, max_points: int, seed: int = SEED) -> list[dict]:
    """``count`` POST /api/v1/cords bodies, even ones with few points, odd ones with many (SYNTHETIC)."""
    rng = np.random.default_rng(seed)
    many_count = count // 2
    cords = []
    for i in range(count):
        diameter_mm = float(DIAMETERS_MM[(i // 2) % len(DIAMETERS_MM)])   # a pair's two cords alike
        scale = (diameter_mm / 18.0) ** 2
        if i % 2 == 0:
            points = int(rng.integers(*FEW_POINTS))
        else:
            k = i // 2
            points = (max_points if k == many_count - 1 else
                      int(rng.integers(MANY_POINTS_MIN, max(max_points, MANY_POINTS_MIN + 1))))
        bend_n = float(rng.uniform(20.0, 60.0))
        ripple_n = float(rng.uniform(0.0, 4.0))
        phase = float(rng.uniform(0, 2 * math.pi))
        strains = np.linspace(0.1, 0.9, points)
        force = scale * (330.0 + 980.0 * strains
                         + bend_n * np.sin(math.pi * (strains - 0.5) / 0.35).clip(-1, 1)
                         + ripple_n * np.sin(40.0 * strains + phase))
        force = np.maximum.accumulate(force + np.arange(points) * 1e-3)   # strictly rising
        body = {"id": f"mem-{i:03d}-{points}pt", "name": f"Memory bench cord {i} (synthetic, {points} points)",
                "manufacturer": "", "diameter_mm": diameter_mm,
                "elongation": [round(float(s), 6) for s in strains],
                "force_n": [round(float(f), 3) for f in force],
                "mass_kg_per_m": round(0.29 * scale, 4)}
        if (i // 2) % 3 == 0:
            loss = float(rng.uniform(0.08, 0.20))
            body["unloading_force_n"] = [round(float(f) * (1 - loss), 3) for f in force]
        cords.append(body)
    return cords


def cache_figures() -> str:
    try:
        from solver.per_thread import cache_info
    except ImportError:
        return "solver cache: unbounded (no figures)"
    info = cache_info()
    return (f"solver cache: {info['entries']} objects, ~{info['bytes'] / 2**20:.0f} MB "
            f"(bounds {info['max_entries']} objects, {info['max_bytes'] / 2**20:.0f} MB), "
            f"{info['builds']} built, {info['evictions']} evicted")


def summary(label: str, times: list[float]) -> str:
    if not times:
        return f"{label:28s} -"
    return (f"{label:28s} n = {len(times):4d}  median {1e3 * statistics.median(times):8.0f} ms  "
            f"mean {1e3 * statistics.fmean(times):8.0f} ms  max {1e3 * max(times):8.0f} ms")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--designs", type=int, default=1000)
    parser.add_argument("--cords", type=int, default=100)
    parser.add_argument("--max-points", type=int, default=1000)
    parser.add_argument("--limit-mb", type=float, default=RSS_LIMIT_MB)
    parser.add_argument("--time-limit-s", type=float, default=30.0, help="the search's time limit per design")
    args = parser.parse_args(argv)
    if args.cords < 2 or args.cords % 2:
        parser.error("--cords must be even and >= 2 (as many few-point as many-point ones)")

    from app.schemas.designs import DesignRequest
    from app.services import designs, jobs
    from bench.request_family import catalog_with

    started = rss_mb()
    t0 = time.perf_counter()
    jobs.warm_up()
    print(f"RSS at start {started:.0f} MB; after the worker's warm-up {rss_mb():.0f} MB "
          f"({time.perf_counter() - t0:.1f} s)", flush=True)

    bodies = bench_cords(args.cords, args.max_points)
    catalog = catalog_with(bodies)
    fits = []
    for body in bodies:
        cord = catalog.get(body["id"])
        fits.extend((body["id"], f) for f in getattr(cord, "curve_fit", ()))
    if fits:
        worst = max(fits, key=lambda item: item[1].max_relative_error)
        print(f"{len(fits)} curves fitted onto at most {max(f.segments for _, f in fits)} segments; worst fit "
              f"{worst[1].max_force_error_n:.3g} N ({100 * worst[1].max_relative_error:.3g} % of the largest "
              f"force), {worst[0]} {worst[1].branch}")
    # Designs 2k and 2k+1 send the same request, to a few-point and to a many-point cord in turn, so the
    # two groups' times compare like with like.
    requests = family((args.designs + 1) // 2)
    baseline = rss_mb()
    print(f"{args.cords} cords ({args.cords - args.cords // 2} with 5–9 points, {args.cords // 2} with "
          f"{MANY_POINTS_MIN} … {args.max_points}); {args.designs} designs; RSS before the designs "
          f"{baseline:.0f} MB", flush=True)

    sampler = PeakSampler()
    times: dict[tuple[str, bool], list[float]] = {(kind, first): [] for kind in ("few", "many")
                                                  for first in (True, False)}
    by_segments: dict[tuple[str, int], list[float]] = {}
    statuses: dict[str, int] = {}
    used: set[str] = set()
    for i in range(args.designs):
        body = requests[i // 2]
        cord = bodies[i % len(bodies)]
        body = {**body, "search": {**body["search"], "cord_ids": [cord["id"]]}}
        kind = "few" if len(cord["elongation"]) < MANY_POINTS_MIN else "many"
        first = cord["id"] not in used
        used.add(cord["id"])
        t = time.perf_counter()
        try:
            prepared = designs.prepare(DesignRequest.model_validate(body), catalog, args.time_limit_s)
            job, job_args = designs.job_for(prepared)
            status = job(*job_args)["outcome"].get("status", "?")
        except Exception as exc:   # noqa: BLE001 - a refused request is counted, not fatal
            status = type(exc).__name__
        elapsed = time.perf_counter() - t
        times[(kind, first)].append(elapsed)
        if not first:
            segments = catalog.get(cord["id"]).launch_curve().segment_count
            by_segments.setdefault((kind, segments), []).append(elapsed)
        statuses[status] = statuses.get(status, 0) + 1
        peak = sampler.peak_mb
        if (i + 1) % max(1, args.designs // 20) == 0 or i + 1 == args.designs:
            print(f"  {i + 1:5d} designs  RSS {rss_mb():6.0f} MB  peak {peak:6.0f} MB  "
                  f"{time.perf_counter() - t0:7.0f} s", flush=True)

    end = rss_mb()
    peak = sampler.stop()
    print()
    print(f"RSS: before the designs {baseline:.0f} MB, after {end:.0f} MB, peak {peak:.0f} MB "
          f"(ru_maxrss {max_rss_mb():.0f} MB); target: peak <= {args.limit_mb:.0f} MB")
    print(cache_figures())
    print("answers: " + ", ".join(f"{k} {v}" for k, v in sorted(statuses.items())))
    for kind in ("few", "many"):
        print(summary(f"{kind}-point cords, first use", times[(kind, True)]))
        print(summary(f"{kind}-point cords, later", times[(kind, False)]))
    for (kind, segments), values in sorted(by_segments.items()):
        print(summary(f"  {kind}, {segments} segments, later", values))
    few = times[("few", False)] or times[("few", True)]
    many = times[("many", False)] or times[("many", True)]
    ratio = statistics.median(many) / statistics.median(few) if few and many else float("nan")
    first_few, first_many = times[("few", True)], times[("many", True)]
    first_ratio = (statistics.median(first_many) / statistics.median(first_few)
                   if first_few and first_many else float("nan"))
    print(f"many-point / few-point median time per design: later uses {ratio:.2f}, first uses {first_ratio:.2f}; "
          f"target: <= {TIME_RATIO_LIMIT:g}")
    load = os.getloadavg()
    print(f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} (2 cores shared)")
    ok = peak <= args.limit_mb and (math.isnan(ratio) or ratio <= TIME_RATIO_LIMIT)
    print("targets met" if ok else "TARGET MISSED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
