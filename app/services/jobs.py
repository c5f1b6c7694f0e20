"""What runs in a solver worker: module-level functions taking and returning picklable data.

Each job builds nothing shared: CasADi functions and NLPs are cached per
process (and per thread) by the solver, so a worker reuses what its warm-up
built. The answers are converted to JSON-ready dicts here, in the worker.
"""

from __future__ import annotations

import os
import time
from contextlib import contextmanager
from typing import Any, Iterator, Sequence

from app.core.json_values import json_safe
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


@contextmanager
def _rejecting() -> Iterator[None]:
    """The solver's :class:`~solver.config.LaunchError` as a picklable :class:`SolverRejected`."""
    try:
        yield
    except LaunchError as exc:
        raise SolverRejected.from_launch_error(exc) from None


def run_simulation(launch: Launch, working_window: tuple[float, float]) -> dict[str, Any]:
    with _rejecting():
        result = simulate(launch, working_window=working_window)
    return {"performance": results.performance(result), "trajectory": results.trajectory(result)}


def run_design(problem) -> dict[str, Any]:
    with _rejecting():
        answer = _size_catapult()(problem)
    best = answer.best
    outcome = results.outcome(answer, problem.objective.value)
    if best is not None:
        from solver.field import FieldDesign

        outcome.update(design_checks(FieldDesign.from_sizing(problem, best.design)))
    return {
        "outcome": outcome,
        "trajectory": results.trajectory(best.performance) if best is not None else None,
    }


def run_pareto(problem) -> dict[str, Any]:
    """The Pareto front; its gentlest design is the answer's design. Without any, the single-objective search
    answers, so that the diagnosis says why nothing works."""
    from app.services import pareto_results
    from solver.sizing.pareto import pareto_front

    with _rejecting():
        front = pareto_front(problem)
    if front.status == "time_limit":
        return {"outcome": pareto_results.outcome(front), "trajectory": None}
    if not front.points:
        solved = run_design(problem)
        solved["outcome"].update(objective="pareto", pareto_front=[])
        return solved
    outcome = pareto_results.outcome(front)
    best = front.points[0].candidate
    from solver.field import FieldDesign

    outcome.update(design_checks(FieldDesign.from_sizing(problem, best.design)))
    return {"outcome": outcome, "trajectory": results.trajectory(best.performance)}


# -- field tools (issue 7) ---------------------------------------------------------------------------
def design_checks(design) -> dict[str, Any]:
    """The engine-out check and the sensitivities every solved design reports (None where one fails)."""
    checks: dict[str, Any] = {}
    for name, job in (("engine_out", run_engine_out), ("sensitivities", run_sensitivities)):
        try:
            checks[name] = job(design)
        except SolverRejected:
            checks[name] = None
    return checks


def run_engine_out(design, uav_mass_kg: float | None = None, temperature_c: float | None = None) -> dict[str, Any]:
    from solver.field import engine_out

    with _rejecting():
        return json_safe(engine_out(design, uav_mass_kg, temperature_c).to_dict())


def run_sensitivities(design, uav_mass_kg: float | None = None,
                      temperature_c: float | None = None) -> dict[str, Any]:
    from solver.field import sensitivities

    with _rejecting():
        return json_safe(sensitivities(design, uav_mass_kg, temperature_c).to_dict())


def _chart(design, uav_masses_kg: Sequence[float], temperatures_c: Sequence[float | None]):
    from solver.field import setting_chart

    with _rejecting():
        return setting_chart(design, uav_masses_kg, temperatures_c)


def run_setting_chart(design, uav_masses_kg: Sequence[float],
                      temperatures_c: Sequence[float | None]) -> dict[str, Any]:
    """The chart as JSON and CSV (cheap: ~10 simulations a cell)."""
    from app.services.setting_chart_export import chart_csv

    chart = _chart(design, uav_masses_kg, temperatures_c)
    return {"chart": json_safe(chart.to_dict()), "csv": chart_csv(chart)}


def run_setting_chart_svg(design, uav_masses_kg: Sequence[float], temperatures_c: Sequence[float | None],
                          title: str | None = None) -> dict[str, Any]:
    """The printable chart (matplotlib, a few tenths of a second: asked for separately)."""
    from app.services.setting_chart_export import chart_svg

    return {"svg": chart_svg(_chart(design, uav_masses_kg, temperatures_c), title)}


def run_robust(problem) -> dict[str, Any]:
    """Robust sizing, and the engine-out check of the best design at each scenario that keeps its thrust."""
    from solver.field import size_robust

    with _rejecting():
        answer = size_robust(problem)
    checks = None
    if answer.best is not None:
        checks = [{"scenario": s.to_dict(), **run_engine_out(problem.field_design_for(answer.best, s))}
                  for s in answer.scenarios if not s.thrust_lost]
    return {**json_safe(answer.to_dict()), "engine_out": checks}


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
        from solver.sizing.problem import Objective

        # The gentlest-launch search mostly certifies its candidates without IPOPT; the stored-energy
        # objective always runs it, so both paths are built before the first request.
        for objective in (Objective.MIN_PEAK_ACCELERATION, Objective.MIN_STORED_ENERGY):
            size_catapult(DesignProblem(vehicle=paper_launch().vehicle, rail=Rail(5.0, 0.175, 14.5, 1.0),
                                        stall_speed_m_s=18.7, cords=(cord,), objective=objective, alternatives=1))
        sized = True
        _warm_field_tools(cord)
    return {"pid": os.getpid(), "seconds": time.perf_counter() - started, "sizing_warmed": sized}


def _warm_field_tools(cord: Cord) -> None:
    """Build what the field tools' first use would (~3 s, once per worker): the 2 × 2-scenario robust NLP of a
    two-segment curve (the built-in cords'), the sensitivities' forward derivatives, and matplotlib's fonts for
    the printable chart."""
    from solver.field import FieldDesign, robust_nlp, sensitivities, setting_chart

    robust_nlp(4, cord.launch_curve().segment_count)
    design = FieldDesign(paper_launch().vehicle, Rail(5.0, 0.175, 14.5, 1.0), cord, count=5, cord_length_m=9.0,
                         stall_speed_m_s=18.7, roller_displacement_m=0.65)
    sensitivities(design)
    from app.services.setting_chart_export import chart_svg

    chart_svg(setting_chart(design, [65.0]))


def process_id() -> int:
    return os.getpid()
