"""What runs in a solver worker: module-level functions taking and returning picklable data.

Each job builds nothing shared: CasADi functions and NLPs are cached per
process (and per thread) by the solver, so a worker reuses what its warm-up
built. The answers are converted to JSON-ready dicts here, in the worker.
"""

from __future__ import annotations

import dataclasses
import os
import time
from typing import Any, Sequence

from app.core.json_values import json_safe
from app.schemas.field import EngineOutCheck, SensitivityReport
from app.schemas.robust import Scenario
from app.services import results
from catalog.cord import Cord
from catalog.curves import ForceCurve, segment_slot
from solver.domain import CordSet, Launch, LaunchError, Rail, Thrust, Vehicle
from solver.simulate import simulate


def _size_catapult():
    from solver.sizing import size_catapult      # the sizing module loads CasADi NLPs: import when used
    return size_catapult


def run_simulation(launch: Launch, working_window: tuple[float, float]) -> dict[str, Any]:
    result = simulate(launch, working_window=working_window)
    return {"performance": results.performance(result), "trajectory": results.trajectory(result)}


def run_design(problem, cords: Sequence[Cord] = (), hysteresis_reduced: frozenset[str] = frozenset()) -> dict[str, Any]:
    """Size; ``cords`` are the catalogue's cords as searched (``problem.cords`` may hold their conservative
    stand-ins, for the ids in ``hysteresis_reduced``)."""
    answer = _size_catapult()(problem)
    best = answer.best
    outcome = results.outcome(answer, problem.objective.value)
    if best is not None:
        from solver.field import FieldDesign

        outcome.update(design_checks(FieldDesign.from_sizing(problem, best.design), best.performance))
    outcome.update(cord_data_checks(problem, outcome, cords or problem.cords, hysteresis_reduced))
    return {
        "outcome": outcome,
        "trajectory": results.trajectory(best.performance) if best is not None else None,
    }


def cord_data_checks(problem, outcome: dict[str, Any], cords: Sequence[Cord],
                     hysteresis_reduced: frozenset[str]) -> dict[str, Any]:
    """``assumptions`` (of the cords the answer uses, or of every cord searched when none works) and
    ``data_checks``: the best design on its loading branch and across an estimate's force band."""
    from catalog.assumptions import assumptions_for
    from solver.cord_checks import force_band_check, loading_branch_check
    from solver.field import FieldDesign

    by_id = {c.id: c for c in cords}
    chosen = [c["design"]["cord_id"] for c in (outcome, *outcome["alternatives"],
                                                outcome.get("free_length_alternative") or {}) if c.get("design")]
    used = [by_id[i] for i in dict.fromkeys(chosen) if i in by_id] or list(cords)
    out: dict[str, Any] = {
        "assumptions": assumptions_for(used, hysteresis_reduced, temperature_c=problem.temperature_c,
                                       include_cord_mass=problem.include_cord_mass, design_check=True),
        "data_checks": None,
    }
    design = outcome.get("design")
    if design is None:
        return out
    cord = by_id.get(design["cord_id"])
    band = cord.force_band if cord is not None else None
    reduced = cord is not None and cord.id in hysteresis_reduced
    if not (band or reduced):
        return out
    from solver.sizing.problem import DesignChoice

    field = FieldDesign.from_sizing(problem, DesignChoice(**design))
    checks: dict[str, Any] = {"cord_id": cord.id, "loading_branch": None, "force_band": None}
    warnings = outcome.setdefault("warnings", [])
    if reduced:
        checks["loading_branch"] = loading_branch_check(field, cord.loading)
        if not checks["loading_branch"]["meets_acceleration"]:
            warnings.append(f"on the loading branch (no unloading branch is known) the peak acceleration is "
                            f"{checks['loading_branch']['peak_acceleration_g']:.2f} g, above the "
                            f"{problem.requirements.max_acceleration_g:g} g limit")
    if band:
        checks["force_band"] = force_band_check(field, band, cord.loading if reduced else None)
        if not checks["force_band"]["meets_limits"]:
            warnings.append(checks["force_band"]["message"])
    out["data_checks"] = json_safe(checks)
    return out


def run_sheet_design(problem, sheet, cords: Sequence[Cord] = (),
                     hysteresis_reduced: frozenset[str] = frozenset()) -> dict[str, Any]:
    """A design request with a requirements sheet: sized whole by the robust sizing, answered row by row."""
    from solver.field.compliance import size_to_sheet

    answer = size_to_sheet(problem, sheet)
    outcome = results.sheet_outcome(answer, problem.objective.value)
    hardest = answer.hardest
    if hardest is not None:
        design = answer.design
        at_corner = dataclasses.replace(
            design, vehicle=design.vehicle_at(hardest.uav_mass_kg), temperature_c=hardest.temperature_c,
            roller_displacement_m=hardest.roller_displacement_m)
        outcome.update(design_checks(at_corner, hardest.performance))
    outcome.update(cord_data_checks(problem, outcome, cords or problem.cords, hysteresis_reduced))
    return {
        "outcome": outcome,
        "trajectory": results.trajectory(hardest.performance) if hardest is not None else None,
    }


def run_pareto(problem, cords: Sequence[Cord] = (), hysteresis_reduced: frozenset[str] = frozenset()) -> dict[str, Any]:
    """The Pareto front; its gentlest design is the answer's design. Without any, the single-objective search
    answers, so that the diagnosis says why nothing works."""
    from app.services import pareto_results
    from solver.sizing.pareto import pareto_front

    front = pareto_front(problem)
    if front.status == "time_limit":
        return {"outcome": pareto_results.outcome(front), "trajectory": None}
    if not front.points:
        solved = run_design(problem, cords, hysteresis_reduced)
        solved["outcome"].update(objective="pareto", pareto_front=[])
        return solved
    outcome = pareto_results.outcome(front)
    best = front.points[0].candidate
    from solver.field import FieldDesign

    outcome.update(design_checks(FieldDesign.from_sizing(problem, best.design), best.performance))
    outcome.update(cord_data_checks(problem, outcome, cords or problem.cords, hysteresis_reduced))
    return {"outcome": outcome, "trajectory": results.trajectory(best.performance)}


# -- field tools ---------------------------------------------------------------------------
#: Appended to a design's engine-out message where the check falls short of the required speed.
SETTING_ON_REQUEST = ("; the engine-out tool (links.engine_out) searches a roller setting that reaches the required "
                      "speed without thrust")


def design_checks(design, nominal_performance=None) -> dict[str, Any]:
    """The engine-out check and the sensitivities every solved design reports (None where one fails).

    ``nominal_performance``: the sizing's verification of this very launch, reused by the engine-out check
    where it is that launch (else simulated again); the sensitivities differentiate the same launch.
    The engine-out check's safety verdict is here; its search for the setting that would reach the required
    speed without thrust costs as much again, so it is left to the first read of the engine-out tool."""
    from solver.field import engine_out, sensitivities

    checks: dict[str, Any] = {"engine_out": None, "sensitivities": None}
    nominal = None
    try:
        check = engine_out(design, nominal_performance=nominal_performance, with_setting=False)
        checks["engine_out"], nominal = results.block(EngineOutCheck, check), check.nominal_performance
        if check.below_required:
            checks["engine_out"]["message"] += SETTING_ON_REQUEST
    except LaunchError:
        pass
    try:
        checks["sensitivities"] = results.block(SensitivityReport, sensitivities(design, launch_result=nominal))
    except LaunchError:
        pass
    return checks


def run_engine_out(design, uav_mass_kg: float | None = None, temperature_c: float | None = None) -> dict[str, Any]:
    from solver.field import engine_out

    return results.block(EngineOutCheck, engine_out(design, uav_mass_kg, temperature_c))


def run_sensitivities(design, uav_mass_kg: float | None = None,
                      temperature_c: float | None = None) -> dict[str, Any]:
    from solver.field import sensitivities

    return results.block(SensitivityReport, sensitivities(design, uav_mass_kg, temperature_c))


def _chart(design, uav_masses_kg: Sequence[float], temperatures_c: Sequence[float | None]):
    from solver.field import setting_chart

    return setting_chart(design, uav_masses_kg, temperatures_c)


def run_setting_chart(design, uav_masses_kg: Sequence[float],
                      temperatures_c: Sequence[float | None]) -> dict[str, Any]:
    """The chart as JSON and CSV (cheap: ~10 simulations a cell)."""
    from app.services.setting_chart_export import chart_csv

    chart = _chart(design, uav_masses_kg, temperatures_c)
    return {"chart": results.setting_chart(chart), "csv": chart_csv(chart)}


def run_setting_chart_svg(design, uav_masses_kg: Sequence[float], temperatures_c: Sequence[float | None],
                          title: str | None = None) -> dict[str, Any]:
    """The printable chart (matplotlib, a few tenths of a second: asked for separately)."""
    from app.services.setting_chart_export import chart_svg

    return {"svg": chart_svg(_chart(design, uav_masses_kg, temperatures_c), title)}


def run_trajectory_svg(trajectory: dict[str, Any], title: str) -> dict[str, str]:
    """A stored case's speed and acceleration plot (matplotlib: about a quarter of a second, which in a thread of
    the server held its interpreter lock against the event loop)."""
    from app.services.exports import trajectory_svg

    return {"svg": trajectory_svg(trajectory, title).decode()}


def run_pareto_svg(members: Sequence[dict[str, Any]], title: str) -> dict[str, str]:
    """A stored case's Pareto front plot (matplotlib, as :func:`run_trajectory_svg`)."""
    from app.services.pareto_results import pareto_svg

    return {"svg": pareto_svg(members, title).decode()}


def run_robust(problem) -> dict[str, Any]:
    """Robust sizing, and the engine-out check of the best design at each scenario that keeps its thrust."""
    from solver.field import size_robust

    answer = size_robust(problem)
    checks = None
    if answer.best is not None:
        checks = [{"scenario": results.block(Scenario, s), **run_engine_out(problem.field_design_for(answer.best, s))}
                  for s in answer.scenarios if not s.thrust_lost]
    return {**results.robust_outcome(answer), "engine_out": checks}


def paper_launch() -> Launch:
    """The paper's real-cord launch (4 × Ø18, 8 m, 0.175 rad), used to warm a worker."""
    cords = CordSet(ForceCurve.linear(330.0, 979.2), count=4, length_m=8.0)
    vehicle = Vehicle(uav_mass_kg=65.0, cradle_mass_kg=5.0, friction_coefficient=0.1, thrust=Thrust(250.0))
    return Launch(vehicle, Rail(stroke_m=5.0, elevation_rad=0.175, cord_path_length_m=14.5), cords)


#: A stall speed the warm-up's cord cannot launch the paper's UAV 15 % above on the paper's rail [m/s]: its
#: sizing is infeasible, so the warm-up builds the diagnosis too.
UNREACHABLE_STALL_SPEED_M_S = 40.0


def warm_up() -> dict[str, Any]:
    """Build the solver's functions in this process: one simulation and, where available, three sizing runs (both
    objectives, and one design no set can launch, for the diagnosis) and the field tools."""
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

        # Both objectives' paths, and a stall speed no set of the cord reaches for the diagnosis's functions
        # (about 1 s: a worker's first infeasible answer used to pay it, and a sweep's workers each met one
        # within their first few cases). The searches mostly certify their candidates without IPOPT or the
        # reachability screen, so those are built as well: a request's first use would build them otherwise.
        for objective, stall_speed_m_s in ((Objective.MIN_PEAK_ACCELERATION, 18.7),
                                           (Objective.MIN_STORED_ENERGY, 18.7),
                                           (Objective.MIN_PEAK_ACCELERATION, UNREACHABLE_STALL_SPEED_M_S)):
            size_catapult(DesignProblem(vehicle=paper_launch().vehicle, rail=Rail(5.0, 0.175, 14.5, 1.0),
                                        stall_speed_m_s=stall_speed_m_s, cords=(cord,), objective=objective,
                                        alternatives=1))
        _build_what_certificates_skip(cord.launch_curve().segment_count)
        sized = True
        _warm_field_tools(cord)
    return {"pid": os.getpid(), "seconds": time.perf_counter() - started, "sizing_warmed": sized}


def _build_what_certificates_skip(segment_count: int) -> None:
    """For a curve of ``segment_count`` segments: IPOPT of the sizing NLP and of its speed-maximising variant, and
    the reachability screen's coarse launch."""
    from solver.integrator import launch_function
    from solver.sizing.nlp import segment_slots_for, sizing_nlp
    from solver.sizing.search import SCREEN_STEPS

    for maximise_speed in (False, True):
        sizing_nlp(segment_slots_for(segment_count), maximise_speed=maximise_speed).build_solvers()
    launch_function(SCREEN_STEPS, segment_slot(segment_count))


def _warm_field_tools(cord: Cord) -> None:
    """Build what the field tools' first use would (~3 s, once per worker): the 2 × 2-scenario robust NLP of a
    two-segment curve (the built-in cords'), the design checks' functions (the sensitivities' derivatives, the
    engine-out check's fine-grid rail end), the engine-out tool's setting search (80 ms on its first read
    otherwise), and matplotlib's fonts for the printable chart."""
    from solver.field import FieldDesign, engine_out, robust_nlp, setting_chart

    robust_nlp(4, cord.launch_curve().segment_count)
    design = FieldDesign(paper_launch().vehicle, Rail(5.0, 0.175, 14.5, 1.0), cord, count=5, cord_length_m=9.0,
                         stall_speed_m_s=18.7, roller_displacement_m=0.65)
    design_checks(design)
    engine_out(design)
    from app.services.setting_chart_export import chart_svg

    chart_svg(setting_chart(design, [65.0]))


def process_id() -> int:
    return os.getpid()
