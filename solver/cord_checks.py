"""A design re-checked where its cord data are uncertain: the loading branch, and an estimate's force band.

A sizing answer holds for the curve it was given. Two things can make the
real cord differ, and each is re-simulated here with the design as built
(count, length, roller setting unchanged):

- **No measured unloading branch.** The sizing ran on a reduced launch
  curve (loading × (1 − h), the speed side); the peak acceleration and the
  largest cord force are checked on the loading branch, the side that
  pulls hardest.
- **An estimated curve.** The real force may lie anywhere in a band of
  factors (low, high) on the estimate: the exit speed is checked with the
  speed curve × low, the peak acceleration with the acceleration curve × high.

Each check says whether the design still meets the exit-speed and the
acceleration limit there, with the figures.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from catalog.curves import ForceCurve
from solver.domain import LaunchError
from solver.field.design import FieldDesign
from solver.simulate import simulate

#: Relative slack of a re-check before a limit counts as broken (the sizing's own verification tolerance).
RELATIVE_TOLERANCE = 1e-4


@dataclass(frozen=True)
class LaunchFigures:
    """One re-simulated launch: exit speed [m/s], peak acceleration [g] and largest force of one cord [N],
    or why it could not launch (``failure``)."""

    force_factor: float
    curve: str                              # "launch" (what the design was sized on) or "loading"
    exit_speed_m_s: float | None
    peak_acceleration_g: float | None
    max_cord_force_n: float | None
    failure: str | None = None


def _launch(design: FieldDesign, curve: ForceCurve | None, factor: float, label: str) -> LaunchFigures:
    launch = design.launch()
    cords = launch.cords
    cords = dataclasses.replace(cords, curve=curve if curve is not None else cords.curve,
                                force_scale=cords.force_scale * factor)
    try:
        result = simulate(dataclasses.replace(launch, cords=cords), compare_without_cord_mass=False)
    except LaunchError as exc:
        return LaunchFigures(factor, label, None, None, None, f"{exc.reason}: {exc.message}")
    return LaunchFigures(factor, label, float(result.exit_speed_m_s), float(result.peak_acceleration_g),
                         float(result.max_cord_force_n))


def _meets_speed(figures: LaunchFigures, required: float) -> bool:
    return figures.exit_speed_m_s is not None and figures.exit_speed_m_s >= required * (1 - RELATIVE_TOLERANCE)


def _meets_acceleration(figures: LaunchFigures, limit: float) -> bool:
    return figures.peak_acceleration_g is not None and \
        figures.peak_acceleration_g <= limit * (1 + RELATIVE_TOLERANCE)


def loading_branch_check(design: FieldDesign, loading: ForceCurve) -> dict[str, Any]:
    """Peak acceleration [g] and largest cord force [N] of the design on its loading branch."""
    figures = _launch(design, loading, 1.0, "loading")
    limit = design.requirements.max_acceleration_g
    rated = design.cord.rated_load_n
    meets_rated = None if rated is None or figures.max_cord_force_n is None else \
        figures.max_cord_force_n <= rated * (1 + RELATIVE_TOLERANCE)
    return {"curve": "loading", "peak_acceleration_g": figures.peak_acceleration_g,
            "max_acceleration_g": limit, "meets_acceleration": _meets_acceleration(figures, limit),
            "max_cord_force_n": figures.max_cord_force_n, "rated_load_n": rated, "meets_rated_load": meets_rated,
            "failure": figures.failure}


def force_band_check(design: FieldDesign, band: tuple[float, float],
                     acceleration_curve: ForceCurve | None = None) -> dict[str, Any]:
    """The design at both ends of an estimate's force band (low, high) [-].

    ``acceleration_curve``: the curve for the acceleration checks (the loading branch where the design
    was sized on a reduced launch curve); None: the design's own launch curve for both.
    """
    required = design.required_speed_m_s()
    limit = design.requirements.max_acceleration_g
    ends = {}
    for name, factor in (("low", band[0]), ("high", band[1])):
        speed_side = _launch(design, None, factor, "launch")
        accel_side = speed_side if acceleration_curve is None else _launch(design, acceleration_curve, factor,
                                                                            "loading")
        meets_speed = _meets_speed(speed_side, required)
        meets_acceleration = _meets_acceleration(accel_side, limit)
        ends[name] = {"force_factor": factor, "exit_speed_m_s": speed_side.exit_speed_m_s,
                      "required_speed_m_s": required, "meets_speed": meets_speed,
                      "peak_acceleration_g": accel_side.peak_acceleration_g, "max_acceleration_g": limit,
                      "meets_acceleration": meets_acceleration, "acceleration_curve": accel_side.curve,
                      "failure": speed_side.failure or accel_side.failure}
    meets = all(end["meets_speed"] and end["meets_acceleration"] for end in ends.values())
    return {"low_factor": band[0], "high_factor": band[1], "low": ends["low"], "high": ends["high"],
            "meets_limits": meets, "message": _band_message(design, ends, meets)}


def _band_message(design: FieldDesign, ends: dict[str, dict[str, Any]], meets: bool) -> str:
    low, high = ends["low"], ends["high"]
    def speed(end):
        return "cannot launch" if end["exit_speed_m_s"] is None else f"{end['exit_speed_m_s']:.2f} m/s"
    def accel(end):
        return "—" if end["peak_acceleration_g"] is None else f"{end['peak_acceleration_g']:.2f} g"
    text = (f"{design.summary()}: at × {low['force_factor']:g} force the exit speed is {speed(low)} "
            f"(required {low['required_speed_m_s']:.2f} m/s); at × {high['force_factor']:g} the peak acceleration "
            f"is {accel(high)} (limit {high['max_acceleration_g']:g} g)")
    if meets:
        return text + ": it meets both limits across the band"
    broken = []
    if not (low["meets_speed"] and high["meets_speed"]):
        broken.append("the exit speed")
    if not (low["meets_acceleration"] and high["meets_acceleration"]):
        broken.append("the acceleration limit")
    return text + f": across the band it does not meet {' and '.join(broken)}; measure the cord (POST " \
                  "/api/v1/cord-tests) before relying on this design"
