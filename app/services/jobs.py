"""What runs in a solver worker: module-level functions taking and returning picklable data.

Each job builds nothing shared: CasADi functions and NLPs are cached per
process (and per thread) by the solver, so a worker reuses what its warm-up
built. The answers are converted to JSON-ready dicts here, in the worker.
"""

from __future__ import annotations

import os
import time
from typing import Any

from app.services import results
from catalog.cord import Cord
from catalog.curves import ForceCurve
from solver.config import CordSet, Launch, LaunchError, Rail, Thrust, Vehicle
from solver.simulate import simulate


class SolverRejected(Exception):
    """A :class:`~solver.config.LaunchError` that crosses the process boundary (LaunchError does not pickle)."""

    def __init__(self, reason: str, message: str, details: dict[str, Any]):
        super().__init__(reason, message, details)
        self.reason = reason
        self.message = message
        self.details = details

    @classmethod
    def from_launch_error(cls, exc: LaunchError) -> SolverRejected:
        return cls(exc.reason, exc.message, dict(exc.details))


def _size_catapult():
    from solver.sizing import size_catapult      # the sizing module loads CasADi NLPs: import when used
    return size_catapult


def run_simulation(launch: Launch, working_window: tuple[float, float]) -> dict[str, Any]:
    try:
        result = simulate(launch, working_window=working_window)
    except LaunchError as exc:
        raise SolverRejected.from_launch_error(exc) from None
    return {"performance": results.performance(result), "trajectory": results.trajectory(result)}


def run_design(problem) -> dict[str, Any]:
    try:
        answer = _size_catapult()(problem)
    except LaunchError as exc:
        raise SolverRejected.from_launch_error(exc) from None
    best = answer.best
    return {
        "outcome": results.outcome(answer, problem.objective.value),
        "trajectory": results.trajectory(best.performance) if best is not None else None,
    }


def paper_launch() -> Launch:
    """The paper's real-cord launch (4 × Ø18, 8 m, 0.175 rad), used to warm a worker."""
    cords = CordSet(ForceCurve.linear(330.0, 979.2), count=4, length_m=8.0)
    vehicle = Vehicle(uav_mass_kg=65.0, cradle_mass_kg=5.0, friction_coefficient=0.1, thrust=Thrust(250.0))
    return Launch(vehicle, Rail(stroke_m=5.0, elevation_rad=0.175, cord_path_length_m=14.5), cords)


def warm_up() -> dict[str, Any]:
    """Build the solver's functions in this process: one simulation and, where available, one sizing run."""
    started = time.perf_counter()
    simulate(paper_launch())
    sized = False
    try:
        size_catapult = _size_catapult()
    except ImportError:
        size_catapult = None
    if size_catapult is not None:
        from solver.sizing.problem import DesignProblem

        # The paper's Ø18 table (eq. 25): a three-point curve, the shape of the built-in catalogue's entries.
        cord = Cord(id="warm-up", loading=ForceCurve.from_points([0.2, 0.5, 0.8], [526.0, 820.0, 1114.0]),
                    diameter_mm=18.0)
        size_catapult(DesignProblem(vehicle=paper_launch().vehicle, rail=Rail(5.0, 0.175, 14.5, 1.0),
                                    stall_speed_m_s=18.7, cords=(cord,), alternatives=1))
        sized = True
    return {"pid": os.getpid(), "seconds": time.perf_counter() - started, "sizing_warmed": sized}


def process_id() -> int:
    return os.getpid()
