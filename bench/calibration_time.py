"""How long a calibration takes: the first in a process (building the NLP) and the next ones.

Two shot sets on the paper's rail with 5 × Ø18 (the paper's eq. 25 points)
cut to 9 m: four exit speeds (two masses, three roller settings), and two
shots with exit speed plus 20 travel and 20 acceleration samples each
(estimating the drag area too). The shots are the model's own launches at
μ = 0.12, k = 0.93 (C_D·S = 0.6 m² for the second set) with seeded noise:
this script measures time, not accuracy (the tests compare with an
independent integration).

    .venv/bin/python bench/calibration_time.py
"""

from __future__ import annotations

import math
import statistics
import time

import numpy as np

from catalog.curves import ForceCurve
from solver.calibration import CalibrationProblem, Launcher, MeasurementNoise, Shot, TimeSeries, calibrate, shot_launch
from solver.domain import G, Rail
from solver.simulate import simulate

LAUNCHER = Launcher(rail=Rail(5.0, math.radians(15), 14.5, 1.0),
                    curve=ForceCurve.from_points([0.2, 0.5, 0.8], [526.0, 820.0, 1114.0]),
                    count=5, cord_length_m=9.0, cord_mass_kg_per_m=0.29, cradle_mass_kg=5.0)
PRIOR = {"friction_coefficient": 0.1, "force_factor": 1.0, "drag_area_m2": 0.0}
REPEATS = 5


def speed_set(rng) -> CalibrationProblem:
    truth = {"friction_coefficient": 0.12, "force_factor": 0.93, "drag_area_m2": 0.0}
    shots = []
    for mass, roller in ((50.0, 0.65), (70.0, 0.65), (90.0, 0.80), (70.0, 0.72)):
        v = simulate(shot_launch(LAUNCHER, Shot(mass, roller), truth), compare_without_cord_mass=False).exit_speed_m_s
        shots.append(Shot(mass, roller, exit_speed_m_s=v + rng.normal(0, 0.05)))
    return CalibrationProblem(LAUNCHER, tuple(shots), prior=PRIOR, noise=MeasurementNoise(exit_speed_m_s=0.05))


def series_set(rng) -> CalibrationProblem:
    truth = {"friction_coefficient": 0.12, "force_factor": 0.93, "drag_area_m2": 0.6}
    shots = []
    for mass, roller in ((50.0, 0.65), (90.0, 0.80)):
        result = simulate(shot_launch(LAUNCHER, Shot(mass, roller), truth), compare_without_cord_mass=False)
        path = result.trajectory
        times = np.linspace(0.0, result.launch_time_s, 22)[1:-1]
        travel = np.interp(times, path.time_s, path.travel_m) + rng.normal(0, 0.005, times.size)
        accel = np.interp(times, path.time_s, path.acceleration_g * G) + rng.normal(0, 0.5, times.size)
        shots.append(Shot(mass, roller, exit_speed_m_s=result.exit_speed_m_s + rng.normal(0, 0.05),
                          travel=TimeSeries(tuple(times), tuple(travel)),
                          acceleration=TimeSeries(tuple(times), tuple(accel))))
    return CalibrationProblem(LAUNCHER, tuple(shots), prior=PRIOR, estimate=tuple(PRIOR),
                              noise=MeasurementNoise(exit_speed_m_s=0.05, travel_m=0.005, acceleration_m_s2=0.5))


def main() -> None:
    rng = np.random.default_rng(7)
    for label, build in (("4 exit speeds, μ and k", speed_set),
                         ("2 shots × (speed + 20 travel + 20 acceleration samples), μ, k and C_D·S", series_set)):
        problem = build(rng)
        started = time.perf_counter()
        result = calibrate(problem)
        first = time.perf_counter() - started
        times = []
        for _ in range(REPEATS):
            started = time.perf_counter()
            calibrate(problem)
            times.append(time.perf_counter() - started)
        print(f"{label}: first {first * 1e3:.0f} ms (builds the NLP), then median {statistics.median(times) * 1e3:.0f} ms "
              f"over {REPEATS} (min {min(times) * 1e3:.0f}, max {max(times) * 1e3:.0f}); "
              f"IPOPT {result.return_status} in {result.iterations} iterations")
        print("   ", result.message)


if __name__ == "__main__":
    main()
