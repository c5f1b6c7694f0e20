"""Where the solver's inputs sit in a request: the one table every route names a bad input by.

The solver names a bad input in its own terms, ``<owner>.<parameter>``: the
dataclass (snake_case) or function whose parameter it is, as in
``vehicle.uav_mass_kg``, ``cord_set.count`` or ``setting_chart.uav_masses_kg``.
A problem document names the field of the request instead; this table maps
the one to the other. A solver name not listed is spelt as the request spells
it already (``rail.stroke_m``, ``requirements.speed_margin``,
``shots.0.travel.time_s``).
"""

from __future__ import annotations

import re

_SEARCH = {"stall_speed_m_s": "uav.stall_speed_m_s", "cords": "search.cord_ids", "max_cords": "search.max_cords",
           "cord_length_m": "search.cord_length_m", "alternatives": "search.alternatives"}

#: The solver's name of an input → its path in the request body (dotted).
REQUEST_PATHS: dict[str, str] = {
    "vehicle.uav_mass_kg": "uav.mass_kg",
    "vehicle.cradle_mass_kg": "cradle.mass_kg",
    "vehicle.friction_coefficient": "cradle.friction_coefficient",
    "vehicle.wing_area_m2": "uav.wing_area_m2",
    "vehicle.drag_coefficient": "uav.drag_coefficient",
    "vehicle.lift_coefficient": "uav.lift_coefficient",
    "vehicle.air_density_kg_m3": "environment.air_density_kg_m3",
    "rail.elevation_rad": "rail.elevation_deg",
    "cord_set.count": "configuration.count",
    "cord_set.length_m": "configuration.cord_length_m",
    "cord_set.mass_kg_per_m": "cord.mass_kg_per_m",
    "cord_set.force_scale": "cord.force_scale",
    "cord_set.strain_limit": "cord.max_strain",
    "launch.roller_displacement_m": "configuration.roller_displacement_m",
    **{f"design_problem.{name}": path for name, path in _SEARCH.items()},
    **{f"robust_problem.{name}": path for name, path in _SEARCH.items()},
    "robust_problem.uav_masses_kg": "scenarios.uav_mass_kg",
    "robust_problem.temperatures_c": "scenarios.temperature_c",
    "robust_problem.include_thrust_lost": "scenarios.thrust_lost",
    "robust_problem.check_grid": "robust.check_grid",
    "robust_problem.stall_speed_reference_mass_kg": "uav.stall_speed_reference_mass_kg",
    "field_design.count": "configuration.count",
    "field_design.cord_length_m": "configuration.cord_length_m",
    "field_design.stall_speed_m_s": "uav.stall_speed_m_s",
    "field_design.roller_displacement_m": "configuration.roller_displacement_m",
    "field_design.temperature_c": "environment.temperature_c",
    "field_design.derating": "cord.derating",
    "field_design.stall_speed_reference_mass_kg": "uav.stall_speed_reference_mass_kg",
    "design_choice.cord_id": "design.cord_id",
    "setting_chart.uav_masses_kg": "chart.uav_masses_kg",
    "setting_chart.temperatures_c": "chart.temperatures_c",
    "simulate.winch_mechanical_advantage": "winch_mechanical_advantage",
}

#: Any solver name of the table, as a whole name (not part of a longer dotted one).
_NAMES = re.compile(r"(?<![\w.])(" + "|".join(re.escape(n) for n in sorted(REQUEST_PATHS, key=len, reverse=True))
                    + r")(?!\w|\.\w)")


def request_path(solver_name: str) -> str:
    """The request's dotted path of the solver's input ``solver_name``."""
    return REQUEST_PATHS.get(solver_name, solver_name)


def in_request_terms(message: str) -> str:
    """A solver message with each input it names renamed to the request's path (nested messages too)."""
    return _NAMES.sub(lambda match: REQUEST_PATHS[match.group(1)], message)
