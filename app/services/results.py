"""Solver results → the JSON the API answers and stores (every figure straight from the model)."""

from __future__ import annotations

from dataclasses import asdict
from typing import Any

from app.core.json_values import json_safe
from solver.simulate import LaunchResult
from solver.sizing.problem import DesignCandidate, DesignOutcome

TRAJECTORY_SERIES = ("time_s", "travel_m", "speed_m_s", "acceleration_g", "cord_force_per_cord_n",
                     "normal_force_n", "strain")
_SCALARS = ("exit_speed_m_s", "launch_time_s", "initial_acceleration_g", "final_acceleration_g",
            "peak_acceleration_g", "start_elongation", "end_elongation", "max_cord_force_n", "stored_energy_j",
            "lift_off_before_rail_end", "lift_off_travel_m", "effective_mass_kg", "cords_mass_kg",
            "cord_mass_included", "exit_speed_without_cord_mass_m_s", "release_acceleration_g",
            "lock_tension_per_cord_n", "lock_tension_total_n", "rear_carriage_load_n", "winch_force_n",
            "separation_travel_m")


def performance(result: LaunchResult, required_speed_m_s: float | None = None) -> dict[str, Any]:
    block: dict[str, Any] = {name: json_safe(getattr(result, name)) for name in _SCALARS}
    energy = result.energy
    block["energy"] = json_safe({**asdict(energy), "relative_residual": energy.relative_residual})
    block["warnings"] = list(result.warnings)
    if required_speed_m_s is not None:
        block["required_speed_m_s"] = float(required_speed_m_s)
    return block


def trajectory(result: LaunchResult) -> dict[str, list[float]]:
    series = result.trajectory
    return {name: [float(x) for x in getattr(series, name)] for name in TRAJECTORY_SERIES}


def candidate(found: DesignCandidate, required_speed_m_s: float) -> dict[str, Any]:
    return {
        "design": json_safe(asdict(found.design)),
        "performance": performance(found.performance, required_speed_m_s),
        "objective_value": float(found.objective_value),
        "margins": [json_safe(asdict(m)) for m in found.margins],
    }


def outcome(answer: DesignOutcome, objective: str) -> dict[str, Any]:
    """The design response without what the service adds (id, times, request, links)."""
    best = candidate(answer.best, answer.required_speed_m_s) if answer.best is not None else None
    diagnosis = None
    if answer.diagnosis is not None:
        diagnosis = json_safe(asdict(answer.diagnosis))
        # An unbounded figure (the stroke a vanishing acceleration limit needs, say) is none: json_safe made it a
        # string, which the documented number map cannot hold.
        diagnosis["quantities"] = {k: v for k, v in diagnosis["quantities"].items() if isinstance(v, (int, float))}
    free_length = getattr(answer, "free_length_alternative", None)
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
        "solver": json_safe(asdict(answer.stats)),
        "warnings": list(answer.warnings),
    }


SETTING_FIELDS = ("elevation_deg", "uav_mass_kg", "temperature_c", "roller_displacement_m", "exit_speed_m_s",
                  "peak_acceleration_g")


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
        margins = [json_safe(asdict(m)) for m in scenario.margins] if scenario is not None else []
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
        "solver": json_safe(asdict(sized.stats)),
        "warnings": list(sized.warnings),
        "compliance": [json_safe(asdict(row)) for row in answer.compliance],
        "settings": ([json_safe({name: getattr(s, name) for name in SETTING_FIELDS}) for s in answer.settings]
                     if answer.ranges_asked else None),
    }
