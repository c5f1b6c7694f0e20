"""A launcher's requirements sheet (the paper's Table 1), sized for and answered as a compliance matrix.

The sheet states ranges (launch angle, take-off mass, temperature) and
limits (envelope length, acceleration, cord mass, winch force per crew
member). One cord set must meet all of it:

1. The cord set comes from the robust sizing (:func:`solver.field.robust.size_robust`)
   over the mass × temperature range at the launch angle that needs the most
   energy (the largest ``sin α + μ·cos α``), with the sheet's acceleration limit.
2. Every corner of the ranges (each angle end × mass end × temperature end)
   gets its gentlest roller setting (:func:`solver.field.setting_chart.roller_setting`)
   and a re-simulation with the sheet's winch mechanical advantage.
3. One row per requirement: ``met``, ``not_met`` (with by how much) or
   ``not_checkable`` (with why), each with its figure, limit and margin.

Where a figure cannot be met, the row says so; the sheet is answered whole
either way.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass, field

from scipy.optimize import brentq

from solver.domain import LaunchError
from solver.field.design import FieldDesign, invalid
from solver.field.robust import RobustOutcome, RobustProblem, size_robust
from solver.field.setting_chart import roller_setting
from solver.limits import MAX_ELEVATION_DEG
from solver.simulate import DEFAULT_WINCH_MECHANICAL_ADVANTAGE, LaunchResult, simulate
from solver.sizing.problem import DesignProblem

#: Crew members hauling the winch when the sheet does not say [-].
DEFAULT_CREW = 1
#: Temperature of the scenarios when neither the sheet nor the request gives one [°C]: the
#: catalogue's reference temperature, at which a cord's force is its catalogued one.
REFERENCE_TEMPERATURE_C = 20.0
#: A figure within this (relative) of its limit counts as meeting it: the sizing's own verification tolerance.
MET_RTOL = 1e-4
#: Mass resolution of the heaviest UAV launched at full roller travel [kg].
MASS_XTOL_KG = 1e-3


def _pair(value, name: str, unit: str, lo_bound: float, hi_bound: float) -> tuple[float, float] | None:
    if value is None:
        return None
    lo, hi = (float(x) for x in value)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo_bound <= lo <= hi <= hi_bound):
        raise invalid(f"requirements_sheet.{name}", f"must be [lo, hi] with {lo_bound:g} <= lo <= hi <= "
                                                    f"{hi_bound:g} {unit} (got [{lo!r}, {hi!r}])")
    return lo, hi


@dataclass(frozen=True)
class RequirementsSheet:
    """What the launcher must do, every field optional (a range replaces the request's single value).

    Angles in degrees, as the sheet states them; masses [kg], temperatures [°C],
    lengths [m], forces [N], accelerations [g = 9.81 m/s²].
    """

    launch_angle_range_deg: tuple[float, float] | None = None
    take_off_mass_range_kg: tuple[float, float] | None = None
    temperature_range_c: tuple[float, float] | None = None
    max_envelope_length_m: float | None = None
    front_overhang_m: float | None = None
    rear_overhang_m: float | None = None
    max_acceleration_g: float | None = None
    max_winch_force_per_person_n: float | None = None
    crew: int | None = None
    winch_mechanical_advantage: float | None = None
    max_cord_mass_kg: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "launch_angle_range_deg",
                           _pair(self.launch_angle_range_deg, "launch_angle_range_deg", "deg", 0.0,
                                 MAX_ELEVATION_DEG))
        object.__setattr__(self, "take_off_mass_range_kg",
                           _pair(self.take_off_mass_range_kg, "take_off_mass_range_kg", "kg", 1e-9, 5000.0))
        object.__setattr__(self, "temperature_range_c",
                           _pair(self.temperature_range_c, "temperature_range_c", "°C", -90.0, 90.0))
        for name in ("max_envelope_length_m", "max_acceleration_g", "max_winch_force_per_person_n",
                     "winch_mechanical_advantage", "max_cord_mass_kg"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0):
                raise invalid(f"requirements_sheet.{name}", f"must be finite and > 0, or omitted (got {value!r})")
        for name in ("front_overhang_m", "rear_overhang_m"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value >= 0):
                raise invalid(f"requirements_sheet.{name}", f"must be finite and >= 0 m, or omitted (got {value!r})")
        if self.crew is not None and not (isinstance(self.crew, int) and self.crew >= 1):
            raise invalid("requirements_sheet.crew", f"must be an integer >= 1, or omitted (got {self.crew!r})")

    @property
    def mechanical_advantage(self) -> float:
        return self.winch_mechanical_advantage or DEFAULT_WINCH_MECHANICAL_ADVANTAGE

    @property
    def crew_size(self) -> int:
        return self.crew or DEFAULT_CREW


@dataclass
class ComplianceRow:
    """One requirement: ``met``, ``not_met`` or ``not_checkable``; margin positive when met, in ``unit``."""

    requirement: str
    status: str
    value: float | None
    limit: float | None
    margin: float | None
    unit: str
    detail: str


@dataclass
class CornerSetting:
    """One corner of the ranges: its gentlest roller setting and the launch there."""

    elevation_deg: float
    uav_mass_kg: float
    temperature_c: float | None
    roller_displacement_m: float | None
    exit_speed_m_s: float | None
    peak_acceleration_g: float | None
    feasible: bool = False
    required_speed_m_s: float = 0.0
    max_acceleration_g: float = 0.0
    performance: LaunchResult | None = field(default=None, repr=False)
    why: str = ""

    @property
    def label(self) -> str:
        t = "" if self.temperature_c is None else f", {self.temperature_c:g} °C"
        return f"{self.elevation_deg:g}°, {self.uav_mass_kg:g} kg{t}"


@dataclass
class SheetOutcome:
    """The sheet's answer: the robust sizing, each corner's setting, and the compliance matrix."""

    success: bool
    message: str
    sized: RobustOutcome
    problem: RobustProblem
    compliance: list[ComplianceRow]
    settings: list[CornerSetting]
    #: The corner the design's own figures are given at: the one needing the most energy.
    hardest: CornerSetting | None = None
    design: FieldDesign | None = None
    sheet: RequirementsSheet | None = None

    @property
    def ranges_asked(self) -> bool:
        s = self.sheet
        return s is not None and any((s.launch_angle_range_deg, s.take_off_mass_range_kg, s.temperature_range_c))


def _hardest_angle(angles: tuple[float, ...], friction: float) -> float:
    return max(angles, key=lambda a: math.sin(math.radians(a)) + friction * math.cos(math.radians(a)))


def robust_problem(problem: DesignProblem, sheet: RequirementsSheet) -> RobustProblem:
    """The robust sizing the sheet asks for: its masses and temperatures at its most demanding angle."""
    angles = sheet.launch_angle_range_deg or (math.degrees(problem.rail.elevation_rad),)
    masses = sheet.take_off_mass_range_kg or (problem.vehicle.uav_mass_kg,)
    temps = sheet.temperature_range_c or (
        problem.temperature_c if problem.temperature_c is not None else REFERENCE_TEMPERATURE_C,)
    requirements = problem.requirements
    if sheet.max_acceleration_g is not None:
        requirements = dataclasses.replace(requirements, max_acceleration_g=sheet.max_acceleration_g)
    rail = dataclasses.replace(problem.rail, elevation_rad=math.radians(
        _hardest_angle(tuple(angles), problem.vehicle.friction_coefficient)))
    try:
        return RobustProblem(
            vehicle=problem.vehicle, rail=rail, stall_speed_m_s=problem.stall_speed_m_s, cords=problem.cords,
            uav_masses_kg=tuple(masses), temperatures_c=tuple(temps), requirements=requirements,
            objective=problem.objective, max_cords=problem.max_cords, cord_length_m=problem.cord_length_m,
            alternatives=0, derating=problem.derating, include_cord_mass=problem.include_cord_mass,
            check_grid=None, time_limit_s=problem.time_limit_s,
        )
    except LaunchError as exc:
        raise _in_sheet_terms(exc, sheet) from None


#: The robust problem's inputs that the sheet's ranges fill, by the sheet's own names.
_SHEET_RANGES = {"robust_problem.uav_masses_kg": "take_off_mass_range_kg",
                 "robust_problem.temperatures_c": "temperature_range_c"}


def _in_sheet_terms(exc: LaunchError, sheet: RequirementsSheet) -> LaunchError:
    """``exc`` naming the sheet's range where the robust problem's input came from it (else ``exc`` itself):
    the user wrote the range in the sheet, not the scenarios it expands into."""
    robust_name = exc.details.get("field")
    name = _SHEET_RANGES.get(robust_name)
    if name is None or getattr(sheet, name) is None:
        return exc
    sheet_name = f"requirements_sheet.{name}"
    return LaunchError(exc.reason, exc.message.replace(str(robust_name), sheet_name, 1),
                       **{**exc.details, "field": sheet_name})


def corners(problem: DesignProblem, sheet: RequirementsSheet, robust: RobustProblem):
    """(elevation [deg], UAV mass [kg], temperature [°C] or None) at every corner of the ranges."""
    angles = sheet.launch_angle_range_deg or (math.degrees(problem.rail.elevation_rad),)
    temps = robust.temperatures_c if sheet.temperature_range_c or problem.temperature_c is not None else (None,)
    return [(a, m, t) for a, m, t in itertools.product(sorted(set(angles)), robust.uav_masses_kg, temps)]


def evaluate_corner(design: FieldDesign, elevation_deg: float, uav_mass_kg: float, temperature_c: float | None,
                    mechanical_advantage: float) -> CornerSetting:
    """The gentlest roller setting at one corner, re-simulated with the winch's mechanical advantage."""
    rail = dataclasses.replace(design.rail, elevation_rad=math.radians(elevation_deg))
    at_angle = dataclasses.replace(design, rail=rail)
    setting = roller_setting(at_angle, uav_mass_kg, temperature_c)
    corner = CornerSetting(elevation_deg, uav_mass_kg, temperature_c, setting.evaluated_roller_displacement_m,
                           setting.exit_speed_m_s, setting.peak_acceleration_g, setting.feasible,
                           setting.required_speed_m_s, design.requirements.max_acceleration_g)
    if setting.violations:
        corner.why = setting.violations[0].message
    if setting.evaluated_roller_displacement_m is not None and setting.exit_speed_m_s is not None:
        launch = at_angle.launch(uav_mass_kg, temperature_c, setting.evaluated_roller_displacement_m)
        corner.performance = simulate(launch, working_window=design.window, compare_without_cord_mass=False,
                                      winch_mechanical_advantage=mechanical_advantage)
    return corner


def heaviest_at_full_travel(design: FieldDesign, elevation_deg: float, temperature_c: float | None,
                            start_kg: float) -> tuple[float | None, str]:
    """The heaviest UAV [kg] that still reaches its required speed with the roller at its strongest setting.

    The strongest setting is the full roller travel, or the window's top where that comes first.
    """
    rail = dataclasses.replace(design.rail, elevation_rad=math.radians(elevation_deg))
    at_angle = dataclasses.replace(design, rail=rail)
    rng = at_angle.roller_range()
    if rng.empty:
        return None, "no roller setting keeps the cords inside their elongation window"
    d = rng.ceiling_m

    def surplus(m: float) -> float:
        try:
            result = simulate(at_angle.launch(m, temperature_c, d), compare_without_cord_mass=False)
        except LaunchError:
            return -at_angle.required_speed_m_s(m)     # cannot start or stops: as short as can be
        return result.exit_speed_m_s - at_angle.required_speed_m_s(m)

    lo, hi = start_kg, start_kg
    if surplus(lo) < 0:
        while surplus(lo) < 0:
            hi, lo = lo, lo / 2
            if lo < 1e-3:
                return None, f"not even a {hi:.3g} kg UAV reaches its speed at the strongest setting ({d:.3f} m)"
    else:
        while surplus(hi) >= 0:
            lo, hi = hi, hi * 1.5
            if hi > 1e5:
                return hi, f"more than {lo:.0f} kg reaches its speed at the strongest setting"
    what = "full roller travel" if rng.ceiling_limit == "roller_travel" else "the window's top"
    mass = brentq(surplus, lo, hi, xtol=MASS_XTOL_KG)
    return mass, f"roller at {d:.3f} m ({what}), {elevation_deg:g}°" + (
        "" if temperature_c is None else f", {temperature_c:g} °C")


def _row(requirement: str, value: float | None, limit: float | None, unit: str, sense: int, detail: str,
         checkable: bool = True) -> ComplianceRow:
    """A row from a figure and its limit (``sense`` +1: at least the limit, −1: at most)."""
    if not checkable or value is None or limit is None:
        return ComplianceRow(requirement, "not_checkable", value, limit, None, unit, detail)
    margin = sense * (value - limit)
    met = margin >= -MET_RTOL * max(abs(limit), 1e-9)
    return ComplianceRow(requirement, "met" if met else "not_met", float(value), float(limit), float(margin), unit,
                         detail if met else f"short by {abs(margin):.4g} {unit}: {detail}")


def _worst(settings: list[CornerSetting]) -> tuple[CornerSetting | None, str, float]:
    """The corner with the least relative margin on speed or acceleration, which of the two, and that margin."""
    worst, what, least = None, "", math.inf
    for s in settings:
        if s.exit_speed_m_s is None:
            return s, "launch", -math.inf
        speed = s.exit_speed_m_s / s.required_speed_m_s - 1
        accel = 1 - s.peak_acceleration_g / s.max_acceleration_g
        for name, margin in (("speed", speed), ("acceleration", accel)):
            if margin < least:
                worst, what, least = s, name, margin
    return worst, what, least


def _range_row(requirement: str, span: str, settings: list[CornerSetting]) -> ComplianceRow:
    """Every corner of the range meets the speed and the acceleration limit with one cord set."""
    worst, what, _ = _worst(settings)
    infeasible = [s for s in settings if not s.feasible]
    if worst is None:
        return ComplianceRow(requirement, "not_checkable", None, None, None, "-", "no corner evaluated")
    if what == "launch":
        return ComplianceRow(requirement, "not_met", None, None, None, "-",
                             f"{span}: at {worst.label} the cradle cannot launch: {worst.why}")
    if what == "speed":
        row = _row(requirement, worst.exit_speed_m_s, worst.required_speed_m_s, "m/s", +1,
                   f"{span}: least speed margin at {worst.label} (roller {worst.roller_displacement_m:.3f} m)")
    else:
        row = _row(requirement, worst.peak_acceleration_g, worst.max_acceleration_g, "g", -1,
                   f"{span}: least acceleration margin at {worst.label} (roller {worst.roller_displacement_m:.3f} m)")
    if infeasible and row.status == "met":
        row.status = "not_met"
        row.detail = f"at {infeasible[0].label}: {infeasible[0].why}; " + row.detail
    return row


def compliance_rows(problem: DesignProblem, sheet: RequirementsSheet, robust: RobustProblem,
                    design: FieldDesign, settings: list[CornerSetting]) -> list[ComplianceRow]:
    """The matrix for a cord set: one row per requirement the sheet (or the request) states."""
    rows: list[ComplianceRow] = []
    slowest = min((s for s in settings if s.exit_speed_m_s is not None),
                  key=lambda s: s.exit_speed_m_s - s.required_speed_m_s, default=None)
    if slowest is None:
        rows.append(ComplianceRow("final_launch_velocity", "not_met", None, None, None, "m/s",
                                  "no corner of the ranges launches: " + settings[0].why))
    else:
        rows.append(_row("final_launch_velocity", slowest.exit_speed_m_s, slowest.required_speed_m_s, "m/s", +1,
                         f"least exit speed over {len(settings)} corner(s), at {slowest.label}"))
    if sheet.launch_angle_range_deg:
        lo, hi = sheet.launch_angle_range_deg
        rows.append(_range_row("launch_angle_range", f"{lo:g}° to {hi:g}°", settings))
    if sheet.take_off_mass_range_kg:
        lo, hi = sheet.take_off_mass_range_kg
        angle = math.degrees(robust.rail.elevation_rad)
        temps = [t for t in {s.temperature_c for s in settings}]
        coldest = min(temps, key=lambda t: design.force_scale(t)) if temps != [None] else None
        heaviest, how = heaviest_at_full_travel(design, angle, coldest, hi)
        row = _row("take_off_mass_range", heaviest, hi, "kg", +1,
                   f"heaviest UAV launched at its required speed with the {how}; "
                   f"{lo:g} to {hi:g} kg asked for")
        rng_row = _range_row("take_off_mass_range", f"{lo:g} to {hi:g} kg", settings)
        if row.status == "met" and rng_row.status != "met":
            row.status, row.detail = "not_met", rng_row.detail
        rows.append(row)
    if sheet.temperature_range_c:
        lo, hi = sheet.temperature_range_c
        if design.cord.temperature_coefficient_per_k is None:
            rows.append(ComplianceRow(
                "temperature_range", "not_checkable", None, None, None, "°C",
                f"cord {design.cord.id} has no stiffness temperature coefficient: its force at {lo:g} and "
                f"{hi:g} °C is not known, so the range cannot be checked (load a supplier's coefficient)"))
        else:
            rows.append(_range_row("temperature_range", f"{lo:g} to {hi:g} °C "
                                   f"({design.cord.temperature_coefficient_per_k:+.4g}/K)", settings))
    if sheet.max_envelope_length_m is not None:
        front, rear = sheet.front_overhang_m, sheet.rear_overhang_m
        length = robust.rail.stroke_m + (front or 0.0) + (rear or 0.0)
        unstated = [n for n, v in (("front", front), ("rear", rear)) if v is None]
        rows.append(_row("max_envelope_length", length, sheet.max_envelope_length_m, "m", -1,
                         f"stroke {robust.rail.stroke_m:g} m + front overhang {front or 0:g} m + rear overhang "
                         f"{rear or 0:g} m" + (f" ({' and '.join(unstated)} not stated: taken as 0)" if unstated
                                              else "")))
    peaks = [s for s in settings if s.peak_acceleration_g is not None]
    if peaks:
        top = max(peaks, key=lambda s: s.peak_acceleration_g)
        rows.append(_row("max_acceleration", top.peak_acceleration_g, robust.requirements.max_acceleration_g, "g", -1,
                         f"largest peak (release included) over the corners, at {top.label}, roller "
                         f"{top.roller_displacement_m:.3f} m"))
    if sheet.max_cord_mass_kg is not None:
        mu = design.cord.mass_kg_per_m
        mass = None if not mu else design.count * design.cord_length_m * mu
        rows.append(_row("max_cord_mass", mass, sheet.max_cord_mass_kg, "kg", -1,
                         f"{design.count} × {design.cord_length_m:.3f} m of {design.cord.id}"
                         + (f" at {mu:g} kg/m" if mu else ": the cord's mass per metre is not known"),
                         checkable=bool(mu)))
    if sheet.max_winch_force_per_person_n is not None:
        hauls = [s for s in settings if s.performance is not None]
        crew, ma = sheet.crew_size, sheet.mechanical_advantage
        if hauls:
            top = max(hauls, key=lambda s: s.performance.winch_force_n)
            per_person = top.performance.winch_force_n / crew
            rows.append(_row("max_winch_force_per_person", per_person, sheet.max_winch_force_per_person_n, "N", -1,
                             f"at {top.label}: set tension {top.performance.lock_tension_total_n:.0f} N at lock "
                             f"(loading branch), mechanical advantage {ma:g}, crew of {crew}"))
        else:
            rows.append(ComplianceRow("max_winch_force_per_person", "not_checkable", None,
                                      sheet.max_winch_force_per_person_n, None, "N", "no corner launches"))
    return rows


def _unsized_rows(problem: DesignProblem, sheet: RequirementsSheet, robust: RobustProblem,
                  sized: RobustOutcome) -> list[ComplianceRow]:
    """Rows where no cord set meets the ranges: the robust sizing's verdict, and the geometric rows."""
    verdicts = sized.impossible_scenarios
    binding = {b for v in verdicts for b in v.binding}
    detail = sized.message
    rows = [ComplianceRow("final_launch_velocity", "not_met" if "exit_speed" in binding or not binding else
                          "not_checkable", None, (1 + robust.requirements.speed_margin) * robust.stall_speed_m_s,
                          None, "m/s", detail)]
    for name, given in (("launch_angle_range", sheet.launch_angle_range_deg),
                        ("take_off_mass_range", sheet.take_off_mass_range_kg),
                        ("temperature_range", sheet.temperature_range_c)):
        if given:
            rows.append(ComplianceRow(name, "not_met", None, None, None, "-", detail))
    rows.append(ComplianceRow("max_acceleration", "not_met" if "peak_acceleration" in binding else "not_checkable",
                              None, robust.requirements.max_acceleration_g, None, "g", detail))
    if sheet.max_envelope_length_m is not None:
        length = robust.rail.stroke_m + (sheet.front_overhang_m or 0.0) + (sheet.rear_overhang_m or 0.0)
        rows.append(_row("max_envelope_length", length, sheet.max_envelope_length_m, "m", -1,
                         "stroke + front and rear overhangs"))
    return rows


def size_to_sheet(problem: DesignProblem, sheet: RequirementsSheet) -> SheetOutcome:
    """Size one cord set for the whole sheet with the robust sizing, and answer every row.

    Parameters
    ----------
    problem : DesignProblem
        The request: vehicle, rail, stall speed, cords, requirements; the sheet's ranges replace its
        single elevation, UAV mass and temperature, its acceleration limit the request's.
    sheet : RequirementsSheet

    Returns
    -------
    SheetOutcome
        ``success`` when every row is met or not checkable.
    """
    robust = robust_problem(problem, sheet)
    sized = size_robust(robust)
    if sized.best is None:
        rows = _unsized_rows(problem, sheet, robust, sized)
        return SheetOutcome(False, _message(rows, sized.message), sized, robust, rows, [], sheet=sheet)
    best = sized.best
    cord = next(c for c in robust.cords if c.id == best.cord_id)
    design = FieldDesign(problem.vehicle, robust.rail, cord, best.count, best.cord_length_m, problem.stall_speed_m_s,
                         0.0, robust.requirements, None, problem.derating, problem.include_cord_mass)
    settings = [evaluate_corner(design, a, m, t, sheet.mechanical_advantage) for a, m, t in corners(problem, sheet, robust)]
    rows = compliance_rows(problem, sheet, robust, design, settings)
    hardest_angle = math.degrees(robust.rail.elevation_rad)
    candidates = [s for s in settings if math.isclose(s.elevation_deg, hardest_angle) and s.performance is not None]
    hardest = min(candidates, key=lambda s: s.exit_speed_m_s - s.required_speed_m_s, default=None)
    success = all(r.status != "not_met" for r in rows)
    return SheetOutcome(success, _message(rows, sized.message), sized, robust, rows, settings, hardest, design, sheet)


def _message(rows: list[ComplianceRow], sizing_message: str) -> str:
    failing = [r for r in rows if r.status == "not_met"]
    if not failing:
        unchecked = [r.requirement for r in rows if r.status == "not_checkable"]
        return ("the sheet is met" + (f" (not checkable: {', '.join(unchecked)})" if unchecked else "")
                + f": {sizing_message}")
    return "the sheet is not met: " + "; ".join(
        f"{r.requirement}" + (f" by {abs(r.margin):.4g} {r.unit}" if r.margin is not None else "")
        for r in failing) + f" ({sizing_message})"


__all__ = ["ComplianceRow", "CornerSetting", "RequirementsSheet", "SheetOutcome", "size_to_sheet"]
