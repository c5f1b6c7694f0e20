"""Solver results → the JSON the API answers and stores (every figure straight from the model).

The response models of :mod:`app.schemas` are the contract (names, units,
descriptions); each block is built from the solver's own object by pydantic
(``from_attributes``), so a figure the solver adds reaches the API by adding
it to the schema, and ``tests/app/schemas/test_solver_agreement.py`` fails
while the two disagree.
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel

from app.core.json_values import json_safe
from app.schemas.designs import ConstraintMargin, DesignChoice, Diagnosis, SolverStats
from app.schemas.field import ChartFigures
from app.schemas.performance import Performance
from app.schemas.requirements_sheet import ComplianceRow, CornerSetting
from app.schemas.robust import RobustChoice, Scenario, ScenarioVerdict
from solver.simulate import LaunchResult
from solver.sizing.problem import DesignCandidate, DesignOutcome

TRAJECTORY_SERIES = ("time_s", "travel_m", "speed_m_s", "acceleration_g", "cord_force_per_cord_n",
                     "normal_force_n", "strain")


def block(model: type[BaseModel], solver_object: Any) -> dict[str, Any]:
    """``solver_object``'s figures as ``model`` (the schema) names them, as plain JSON values."""
    return json_safe(model.model_validate(solver_object, from_attributes=True).model_dump())


def performance(result: LaunchResult, required_speed_m_s: float | None = None) -> dict[str, Any]:
    out = block(Performance, result)
    if required_speed_m_s is not None:
        out["required_speed_m_s"] = float(required_speed_m_s)
    return out


def trajectory(result: LaunchResult) -> dict[str, list[float]]:
    series = result.trajectory
    return {name: [float(x) for x in getattr(series, name)] for name in TRAJECTORY_SERIES}


def candidate(found: DesignCandidate, required_speed_m_s: float) -> dict[str, Any]:
    return {
        "design": block(DesignChoice, found.design),
        "performance": performance(found.performance, required_speed_m_s),
        "objective_value": float(found.objective_value),
        "margins": [block(ConstraintMargin, m) for m in found.margins],
    }


def outcome(answer: DesignOutcome, objective: str) -> dict[str, Any]:
    """The design response without what the service adds (id, times, request, links)."""
    best = candidate(answer.best, answer.required_speed_m_s) if answer.best is not None else None
    diagnosis = None
    if answer.diagnosis is not None:
        # An unbounded figure (the stroke a vanishing acceleration limit needs, say) is none: the documented
        # number map cannot hold it.
        finite = {k: v for k, v in json_safe(answer.diagnosis.quantities).items() if isinstance(v, (int, float))}
        diagnosis = block(Diagnosis, answer.diagnosis) | {"quantities": finite}
    free_length = answer.free_length_alternative
    return {
        "status": answer.status,
        "success": bool(answer.success),
        "message": answer.message,
        "required_speed_m_s": float(answer.required_speed_m_s),
        "objective": objective,
        "objective_value": best["objective_value"] if best else None,
        "design": best["design"] if best else None,
        "performance": best["performance"] if best else None,
        "margins": best["margins"] if best else [],
        "alternatives": [candidate(c, answer.required_speed_m_s) for c in answer.alternatives],
        "diagnosis": diagnosis,
        "free_length_alternative": candidate(free_length, answer.required_speed_m_s) if free_length else None,
        "solver": block(SolverStats, answer.stats),
        "warnings": list(answer.warnings),
    }


def sheet_outcome(answer, objective: str) -> dict[str, Any]:
    """The design response to a request with a requirements sheet (:class:`solver.field.compliance.SheetOutcome`).

    The design's own figures are those at the corner of the ranges that needs the most energy.
    """
    sized, hardest, problem = answer.sized, answer.hardest, answer.problem
    required = problem.required_speed_m_s(problem.uav_masses_kg[-1])
    design = performance_block = None
    margins: list[dict[str, Any]] = []
    if hardest is not None and sized.best is not None:
        best, result = sized.best, hardest.performance
        required = hardest.required_speed_m_s
        design = json_safe({
            "cord_id": best.cord_id, "diameter_mm": best.diameter_mm, "count": best.count,
            "cord_length_m": best.cord_length_m, "roller_displacement_m": hardest.roller_displacement_m,
            "preload_force_n": best.count * float(result.trajectory.cord_force_per_cord_n[-1])})
        performance_block = performance(result, required)
        scenario = next((s for s in best.settings if s.scenario.uav_mass_kg == hardest.uav_mass_kg
                         and s.scenario.temperature_c == hardest.temperature_c), None)
        margins = [block(ConstraintMargin, m) for m in scenario.margins] if scenario is not None else []
    failing = [row for row in answer.compliance if row.status == "not_met"]
    diagnosis = None
    if failing:
        diagnosis = {"binding": [row.requirement for row in failing], "message": answer.message,
                     "suggestions": list(dict.fromkeys(row.detail for row in failing)),
                     "quantities": {f"{row.requirement}_margin": float(row.margin) for row in failing
                                    if row.margin is not None}}
    if answer.success:
        status = sized.status
    else:
        status = "time_limit" if sized.status == "time_limit" else "infeasible"
    return {
        "status": status,
        "success": bool(answer.success),
        "message": answer.message,
        "required_speed_m_s": float(required),
        "objective": objective,
        "objective_value": float(sized.best.objective_value) if sized.best is not None else None,
        "design": design,
        "performance": performance_block,
        "margins": margins,
        "alternatives": [],
        "diagnosis": diagnosis,
        "free_length_alternative": None,
        "solver": block(SolverStats, sized.stats),
        "warnings": list(sized.warnings),
        "compliance": [block(ComplianceRow, row) for row in answer.compliance],
        "settings": [block(CornerSetting, s) for s in answer.settings] if answer.ranges_asked else None,
    }


def setting_chart(chart) -> dict[str, Any]:
    """A :class:`~solver.field.SettingChart` as the chart's figures (the stored design adds where it sits)."""
    return block(ChartFigures, chart)


def robust_outcome(answer) -> dict[str, Any]:
    """A :class:`~solver.field.RobustOutcome` as the robust response without what the service adds."""
    return {
        "success": bool(answer.success),
        "status": answer.status,
        "message": answer.message,
        "scenarios": [block(Scenario, s) for s in answer.scenarios],
        "best": None if answer.best is None else block(RobustChoice, answer.best),
        "alternatives": [block(RobustChoice, a) for a in answer.alternatives],
        "impossible_scenarios": [block(ScenarioVerdict, v) for v in answer.impossible_scenarios],
        "solver": block(SolverStats, answer.stats),
        "warnings": list(answer.warnings),
    }
