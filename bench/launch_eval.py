"""Time one launch evaluation: solver.simulate against scipy's solve_ivp on the same case.

Run: .venv/bin/python bench/launch_eval.py [--repeat N]

The case is nonlinear (tabulated Ø18-like unloading branch, PCHIP), with aero,
linear thrust T0·(1 − v/vs) and the cord-mass correction. The simulator's
first call in a process builds its CasADi functions; that build is timed
separately, then every timing is warm. The three timed calls are interleaved
in each repetition (so drift in machine load hits all of them alike) and
reported as median and 90th percentile of time.perf_counter wall time:

- simulate(launch): the default, which also runs a second simulation without
  the cord mass to report exit_speed_without_cord_mass_m_s;
- simulate(launch, compare_without_cord_mass=False): one simulation;
- solve_ivp: this file's own right-hand side (brief section 2), DOP853,
  rtol 1e-10, atol 1e-12, terminal event at s = L.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import PchipInterpolator

from catalog.curves import ForceCurve
from solver.domain import CordSet, Launch, Rail, Thrust, Vehicle
from solver.simulate import simulate

G_M_S2 = 9.81

# The case (SI units).
UAV_MASS_KG, CRADLE_MASS_KG, FRICTION = 65.0, 5.0, 0.1
THRUST_STATIC_N, THRUST_ZERO_SPEED_M_S = 300.0, 55.0
WING_AREA_M2, DRAG_COEFFICIENT, LIFT_COEFFICIENT, AIR_DENSITY_KG_M3 = 1.6, 0.06, 0.35, 1.225
STROKE_M, ELEVATION_RAD, CORD_PATH_M, ROLLER_TRAVEL_M, ROLLER_M = 5.0, math.radians(12.0), 13.9, 0.6, 0.3
CORD_COUNT, CORD_LENGTH_M, CORD_MASS_KG_PER_M = 4, 8.0, 0.29
STRAIN = np.array([0.05, 0.2, 0.35, 0.5, 0.65, 0.8, 0.95])
LOADING_N = np.array([260.0, 535.0, 690.0, 815.0, 950.0, 1120.0, 1340.0])
UNLOADING_N = LOADING_N * (1.0 - 0.12 * (1.0 - STRAIN / 0.95)) - 25.0  # the launch branch


def make_launch() -> Launch:
    vehicle = Vehicle(UAV_MASS_KG, CRADLE_MASS_KG, FRICTION, Thrust(THRUST_STATIC_N, THRUST_ZERO_SPEED_M_S),
                      WING_AREA_M2, DRAG_COEFFICIENT, LIFT_COEFFICIENT, AIR_DENSITY_KG_M3)
    rail = Rail(STROKE_M, ELEVATION_RAD, CORD_PATH_M, ROLLER_TRAVEL_M)
    cords = CordSet(ForceCurve.from_points(STRAIN, UNLOADING_N), CORD_COUNT, CORD_LENGTH_M, CORD_MASS_KG_PER_M)
    return Launch(vehicle, rail, cords, ROLLER_M, include_cord_mass=True)


_PCHIP = PchipInterpolator(STRAIN, UNLOADING_N, extrapolate=True)
_MASS_KG = UAV_MASS_KG + CRADLE_MASS_KG
_EFFECTIVE_MASS_KG = _MASS_KG + CORD_COUNT * CORD_LENGTH_M * CORD_MASS_KG_PER_M / 3.0
_START_PATH_M = CORD_PATH_M + 2.0 * ROLLER_M
_WEIGHT_N = _MASS_KG * G_M_S2
_HALF_RHO_S = 0.5 * AIR_DENSITY_KG_M3 * WING_AREA_M2


def _rhs(t, y):
    s, v = y
    strain = (_START_PATH_M - s - CORD_LENGTH_M) / CORD_LENGTH_M
    cords_n = CORD_COUNT * float(_PCHIP(strain))
    thrust_n = THRUST_STATIC_N * (1.0 - v / THRUST_ZERO_SPEED_M_S)
    q_s = _HALF_RHO_S * v * v
    normal_n = max(_WEIGHT_N * math.cos(ELEVATION_RAD) - q_s * LIFT_COEFFICIENT, 0.0)
    net_n = cords_n + thrust_n - _WEIGHT_N * math.sin(ELEVATION_RAD) - FRICTION * normal_n - q_s * DRAG_COEFFICIENT
    return [v, net_n / _EFFECTIVE_MASS_KG]


def _rail_end(t, y):
    return y[0] - STROKE_M


_rail_end.terminal = True
_rail_end.direction = 1


def scipy_launch() -> tuple[float, float]:
    """(exit speed [m/s], launch time [s]) by DOP853."""
    sol = solve_ivp(_rhs, (0.0, 10.0), [0.0, 0.0], method="DOP853", rtol=1e-10, atol=1e-12, events=_rail_end)
    return float(sol.y_events[0][0][1]), float(sol.t_events[0][0])


def _stats_ms(samples: list[float]) -> tuple[float, float]:
    a = np.asarray(samples) * 1e3
    return float(np.median(a)), float(np.percentile(a, 90))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=200, help="timed repetitions of each call")
    args = parser.parse_args()
    launch = make_launch()

    t0 = time.perf_counter()
    first = simulate(launch)
    build_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    simulate(launch)
    warm_once_s = time.perf_counter() - t0
    scipy_launch()  # warm scipy's import-time paths too

    timings: dict[str, list[float]] = {"simulate": [], "simulate_single": [], "scipy": []}
    calls = {
        "simulate": lambda: simulate(launch),
        "simulate_single": lambda: simulate(launch, compare_without_cord_mass=False),
        "scipy": scipy_launch,
    }
    for _ in range(args.repeat):
        for name, call in calls.items():
            t0 = time.perf_counter()
            call()
            timings[name].append(time.perf_counter() - t0)

    single = simulate(launch, compare_without_cord_mass=False)
    v_ref, t_ref = scipy_launch()
    med_sim, p90_sim = _stats_ms(timings["simulate"])
    med_one, p90_one = _stats_ms(timings["simulate_single"])
    med_ref, p90_ref = _stats_ms(timings["scipy"])

    print("launch evaluation bench: Ø18-like unloading curve (PCHIP, 7 points), 4 cords, aero, "
          "linear thrust, cord mass")
    print(f"repetitions: {args.repeat} (interleaved), time.perf_counter wall time")
    print(f"simulate first call (CasADi build + 2 simulations): {build_s * 1e3:.1f} ms")
    print(f"simulate second call (warm): {warm_once_s * 1e3:.3f} ms")
    print(f"simulate (default, with no-cord-mass comparison run): median {med_sim:.3f} ms, p90 {p90_sim:.3f} ms")
    print(f"simulate (compare_without_cord_mass=False): median {med_one:.3f} ms, p90 {p90_one:.3f} ms")
    print(f"scipy solve_ivp DOP853 rtol 1e-10 with event: median {med_ref:.3f} ms, p90 {p90_ref:.3f} ms")
    print(f"ratio scipy / simulate(single): median {med_ref / med_one:.2f}, p90 {p90_ref / p90_one:.2f}")
    print(f"ratio scipy / simulate(default): median {med_ref / med_sim:.2f}, p90 {p90_ref / p90_sim:.2f}")
    print(f"exit speed: simulate {single.exit_speed_m_s:.9f} m/s, scipy {v_ref:.9f} m/s, "
          f"relative difference {abs(single.exit_speed_m_s - v_ref) / v_ref:.2e}")
    print(f"launch time: simulate {single.launch_time_s:.9f} s, scipy {t_ref:.9f} s, "
          f"relative difference {abs(single.launch_time_s - t_ref) / t_ref:.2e}")
    print(f"exit speed without cord mass (simulate): {first.exit_speed_without_cord_mass_m_s:.6f} m/s; "
          f"energy residual {single.energy.relative_residual:.2e}")


if __name__ == "__main__":
    main()
