"""What a solver worker runs for calibrations: the fit, and a design checked at the fitted values ± 2 SE."""

from __future__ import annotations

import itertools
from dataclasses import asdict, replace
from typing import Any

from app.core.json_values import json_safe
from app.core.solver_fields import in_request_terms
from catalog.cord import Cord
from solver.calibration import CalibrationProblem, calibrate
from solver.domain import G, CordSet, Launch, LaunchError, Rail, Vehicle
from solver.simulate import simulate

#: The design is checked at the fitted values ± this many standard errors.
CHECK_STANDARD_ERRORS = 2.0


def run_calibration(problem: CalibrationProblem) -> dict[str, Any]:
    """The fit as JSON, and the figures of its plot: per shot measured and predicted, with time histories."""
    result = calibrate(problem)
    fitted = {name: result.parameters[name].value if name in result.parameters else problem.prior[name]
              for name in problem.prior}
    plot_shots = []
    for shot, fit in zip(problem.shots, result.shots):
        entry: dict[str, Any] = {"uav_mass_kg": shot.uav_mass_kg, "roller_displacement_m": shot.roller_displacement_m,
                                 "measured_exit_speed_m_s": shot.exit_speed_m_s,
                                 "predicted_exit_speed_m_s": fit.predicted_exit_speed_m_s}
        if shot.travel is not None or shot.acceleration is not None:
            trajectory = simulate(problem.launch(shot, fitted), compare_without_cord_mass=False).trajectory
            entry["predicted"] = {"time_s": trajectory.time_s.tolist(), "travel_m": trajectory.travel_m.tolist(),
                                  "acceleration_m_s2": (trajectory.acceleration_g * G).tolist()}
            if shot.travel is not None:
                entry["travel"] = {"time_s": list(shot.travel.time_s), "travel_m": list(shot.travel.values)}
            if shot.acceleration is not None:
                entry["acceleration"] = {"time_s": list(shot.acceleration.time_s),
                                         "acceleration_m_s2": list(shot.acceleration.values)}
        plot_shots.append(entry)
    answer = {
        "success": result.success, "return_status": result.return_status, "identifiable": result.identifiable,
        "message": result.message, "suggestions": result.suggestions,
        "parameters": {name: asdict(p) for name, p in result.parameters.items()},
        "correlation": result.correlation,
        "shots": [asdict(s) for s in result.shots],
        "condition_number": result.condition_number if result.condition_number < float("inf") else None,
        "degrees_of_freedom": result.degrees_of_freedom,
        "residual_standard_deviation": result.residual_standard_deviation,
    }
    return {"answer": json_safe(answer), "plot": json_safe({"shots": plot_shots})}


def run_calibration_check(vehicle: Vehicle, rail: Rail, cord: Cord, design: dict[str, Any], base_force_scale: float,
                          include_cord_mass: bool, required_speed_m_s: float, max_acceleration_g: float,
                          parameters: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """The design launched at each corner of the fitted μ and k ± 2 standard errors.

    ``base_force_scale`` is the cord's factor before k (temperature × derating);
    ``parameters`` the calibration's ``{name: {value, standard_error}}`` for
    friction_coefficient and force_factor (absent: held at the request's).
    """
    ranges = {}
    for name, default in (("friction_coefficient", vehicle.friction_coefficient), ("force_factor", 1.0)):
        fitted = parameters.get(name)
        if fitted is None or fitted.get("standard_error") is None:
            ranges[name] = [fitted["value"] if fitted else default]
            continue
        spread = CHECK_STANDARD_ERRORS * fitted["standard_error"]
        ranges[name] = [max(fitted["value"] - spread, 0.0), fitted["value"] + spread]
    corners = []
    for mu, k in itertools.product(ranges["friction_coefficient"], ranges["force_factor"]):
        corner: dict[str, Any] = {"friction_coefficient": mu, "force_factor": k}
        try:
            cords = CordSet(cord.launch_curve(), design["count"], design["cord_length_m"], cord.mass_kg_per_m or 0.0,
                            force_scale=base_force_scale * k, strain_limit=cord.strain_limit)
            launch = Launch(replace(vehicle, friction_coefficient=min(mu, 2.0)), rail, cords,
                            design["roller_displacement_m"], include_cord_mass)
            result = simulate(launch, compare_without_cord_mass=False)
        except LaunchError as exc:
            corners.append({**corner, "launches": False, "exit_speed_m_s": None, "peak_acceleration_g": None,
                            "meets_speed": False, "meets_acceleration": False,
                            "message": in_request_terms(exc.message)})
            continue
        corners.append({**corner, "launches": True, "exit_speed_m_s": result.exit_speed_m_s,
                        "peak_acceleration_g": result.peak_acceleration_g,
                        "meets_speed": result.exit_speed_m_s >= required_speed_m_s * (1 - 1e-9),
                        "meets_acceleration": result.peak_acceleration_g <= max_acceleration_g * (1 + 1e-9),
                        "message": None})
    holds = all(c["meets_speed"] and c["meets_acceleration"] for c in corners)
    slowest = min((c for c in corners if c["launches"]), key=lambda c: c["exit_speed_m_s"], default=None)
    hardest = max((c for c in corners if c["launches"]), key=lambda c: c["peak_acceleration_g"], default=None)
    if len(corners) == 1:
        message = "the calibration gives no standard errors: the design was checked at the fitted values only"
    elif holds:
        message = (f"the design meets the speed and acceleration limits at every corner of the fitted values "
                   f"± {CHECK_STANDARD_ERRORS:g} standard errors: slowest {slowest['exit_speed_m_s']:.3f} m/s "
                   f"(≥ {required_speed_m_s:.3f}), hardest {hardest['peak_acceleration_g']:.3f} g "
                   f"(≤ {max_acceleration_g:g})")
    else:
        failing = [c for c in corners if not (c["meets_speed"] and c["meets_acceleration"])]
        worst = failing[0]
        what = ("does not launch" if not worst["launches"] else
                f"reaches {worst['exit_speed_m_s']:.3f} m/s (needs {required_speed_m_s:.3f}) at "
                f"{worst['peak_acceleration_g']:.3f} g (limit {max_acceleration_g:g})")
        message = (f"within the fitted values ± {CHECK_STANDARD_ERRORS:g} standard errors the design can miss a "
                   f"requirement: at μ = {worst['friction_coefficient']:.4g}, k = {worst['force_factor']:.4g} it "
                   f"{what}; {len(failing)} of {len(corners)} corners miss")
    return json_safe({"standard_errors": CHECK_STANDARD_ERRORS, "meets_requirements": holds, "corners": corners,
                      "message": message})
