"""Plain-data description of a catapult and its launch (SI units, radians).

These dataclasses are what a script or the web layer fills in; they check
that every number is physical and say what to change when it is not.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field

from catalog.curves import ForceCurve
from solver.limits import MAX_AIR_DENSITY_KG_M3, MAX_ELEVATION_DEG, MAX_FRICTION_COEFFICIENT

#: Standard gravity used throughout the solver and in every "g" it reports [m/s²].
#: 9.81, not 9.80665: the paper's figures (and the brief's recomputed table) use it.
G = 9.81


class LaunchError(ValueError):
    """A configuration that cannot launch, or is not physical.

    ``reason`` is a stable code (``invalid_input``, ``cannot_start``,
    ``stops_on_rail``, ``elongation_out_of_range``); ``details`` holds the
    numbers that say by how much. An ``invalid_input`` names the input in
    ``details["field"]`` (and first in the message) in the solver's own terms,
    ``<owner>.<parameter>``: the dataclass (snake_case) or function whose
    parameter it is, e.g. ``vehicle.uav_mass_kg``, ``cord_set.count``,
    ``robust_problem.uav_masses_kg``, ``setting_chart.temperatures_c``.
    """

    def __init__(self, reason: str, message: str, **details: float | str):
        super().__init__(message)
        self.reason = reason
        self.message = message
        self.details = details

    def __reduce__(self):
        # Picklable with its details, so it crosses process-pool boundaries intact.
        return (_rebuild_launch_error, (self.reason, self.message, self.details))


def _rebuild_launch_error(reason: str, message: str, details: dict) -> "LaunchError":
    return LaunchError(reason, message, **details)


def _require(condition: bool, field_name: str, message: str, value=None) -> None:
    if not condition:
        got = "" if value is None else f" (got {value!r})"
        raise LaunchError("invalid_input", f"{field_name}: {message}{got}", field=field_name,
                          **({} if value is None else {"value": repr(value)}))


def _finite(value) -> bool:
    """A real, finite number (numpy scalars included, booleans not)."""
    if type(value) in (float, int):          # the usual case, without the abstract class's slower check
        return math.isfinite(value)
    return isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)


def _whole(value) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


@dataclass(frozen=True)
class Thrust:
    """Propeller thrust along the rail: ``T(v) = static_n · (1 − v / zero_thrust_speed_m_s)``.

    ``zero_thrust_speed_m_s=None`` gives constant thrust (paper, Assumption 12);
    ``static_n=0`` gives none.
    """

    static_n: float = 0.0
    zero_thrust_speed_m_s: float | None = None

    def __post_init__(self) -> None:
        _require(_finite(self.static_n) and self.static_n >= 0, "thrust.static_n", "must be finite and >= 0 N", self.static_n)
        if self.zero_thrust_speed_m_s is not None:
            _require(_finite(self.zero_thrust_speed_m_s) and self.zero_thrust_speed_m_s > 0,
                     "thrust.zero_thrust_speed_m_s", "must be finite and > 0 m/s", self.zero_thrust_speed_m_s)

    @property
    def slope_n_per_m_s(self) -> float:
        """Loss of thrust per unit speed [N/(m/s)]."""
        if self.zero_thrust_speed_m_s is None:
            return 0.0
        return self.static_n / self.zero_thrust_speed_m_s

    def at(self, speed_m_s: float) -> float:
        """Thrust [N] at ``speed_m_s``."""
        return self.static_n - self.slope_n_per_m_s * speed_m_s


@dataclass(frozen=True)
class Vehicle:
    """UAV plus cradle: what the cords accelerate and what resists."""

    uav_mass_kg: float
    cradle_mass_kg: float = 0.0
    friction_coefficient: float = 0.0
    thrust: Thrust = field(default_factory=Thrust)
    wing_area_m2: float = 0.0
    drag_coefficient: float = 0.0
    lift_coefficient: float = 0.0
    air_density_kg_m3: float = 1.225

    def __post_init__(self) -> None:
        _require(_finite(self.uav_mass_kg) and self.uav_mass_kg > 0, "vehicle.uav_mass_kg", "must be finite and > 0 kg", self.uav_mass_kg)
        _require(_finite(self.cradle_mass_kg) and self.cradle_mass_kg >= 0, "vehicle.cradle_mass_kg", "must be >= 0 kg", self.cradle_mass_kg)
        _require(_finite(self.friction_coefficient) and 0 <= self.friction_coefficient <= MAX_FRICTION_COEFFICIENT,
                 "vehicle.friction_coefficient", f"must lie in [0, {MAX_FRICTION_COEFFICIENT:g}]",
                 self.friction_coefficient)
        for name in ("wing_area_m2", "drag_coefficient", "lift_coefficient"):
            value = getattr(self, name)
            _require(_finite(value) and value >= 0, f"vehicle.{name}", "must be finite and >= 0", value)
        _require(_finite(self.air_density_kg_m3) and 0 <= self.air_density_kg_m3 <= MAX_AIR_DENSITY_KG_M3,
                 "vehicle.air_density_kg_m3", f"must lie in [0, {MAX_AIR_DENSITY_KG_M3:g}] kg/m³",
                 self.air_density_kg_m3)

    @property
    def mass_kg(self) -> float:
        """UAV plus cradle [kg]."""
        return self.uav_mass_kg + self.cradle_mass_kg


@dataclass(frozen=True)
class Rail:
    """Launcher geometry (brief section 1)."""

    stroke_m: float
    elevation_rad: float
    cord_path_length_m: float
    roller_travel_m: float = 0.0

    def __post_init__(self) -> None:
        _require(_finite(self.stroke_m) and self.stroke_m > 0, "rail.stroke_m", "must be finite and > 0 m", self.stroke_m)
        _require(_finite(self.elevation_rad) and 0 <= self.elevation_rad <= math.radians(MAX_ELEVATION_DEG),
                 "rail.elevation_rad", f"must lie in [0, {MAX_ELEVATION_DEG:g}] degrees",
                 math.degrees(self.elevation_rad) if _finite(self.elevation_rad) else self.elevation_rad)
        _require(_finite(self.cord_path_length_m) and self.cord_path_length_m > self.stroke_m,
                 "rail.cord_path_length_m", f"must exceed the stroke ({self.stroke_m} m)", self.cord_path_length_m)
        _require(_finite(self.roller_travel_m) and self.roller_travel_m >= 0,
                 "rail.roller_travel_m", "must be finite and >= 0 m", self.roller_travel_m)


@dataclass(frozen=True)
class CordSet:
    """``count`` identical cords of un-stretched length ``length_m``.

    ``curve`` is the branch the launch runs on (the unloading branch where the
    cord has one); ``force_scale`` multiplies it (temperature, ageing).
    ``mass_kg_per_m`` enables the cord-mass correction ``m_eff = m + m_cords/3``.
    ``strain_limit`` is the absolute elongation limit (never above 1.0).
    ``loading_curve`` is the branch the winch stretches the cords along (what a
    tension gauge reads at lock); None: the same as ``curve``.
    """

    curve: ForceCurve
    count: int
    length_m: float
    mass_kg_per_m: float = 0.0
    force_scale: float = 1.0
    strain_limit: float = 1.0
    loading_curve: ForceCurve | None = None

    def __post_init__(self) -> None:
        _require(_whole(self.count) and self.count >= 1, "cord_set.count", "must be an integer >= 1", self.count)
        object.__setattr__(self, "count", int(self.count))
        _require(_finite(self.length_m) and self.length_m > 0, "cord_set.length_m", "must be > 0 m", self.length_m)
        _require(_finite(self.mass_kg_per_m) and self.mass_kg_per_m >= 0, "cord_set.mass_kg_per_m", "must be >= 0", self.mass_kg_per_m)
        _require(_finite(self.force_scale) and self.force_scale > 0, "cord_set.force_scale", "must be > 0", self.force_scale)
        _require(_finite(self.strain_limit) and 0 < self.strain_limit <= 1.0, "cord_set.strain_limit",
                 "must lie in (0, 1]: cords are never stretched past 100 %", self.strain_limit)

    @property
    def cords_mass_kg(self) -> float:
        return self.count * self.length_m * self.mass_kg_per_m

    def lock_tension_per_cord_n(self, strain: float) -> float:
        """Force of one cord at ``strain`` on the loading branch, scaled like the launch branch [N]."""
        curve = self.curve if self.loading_curve is None else self.loading_curve
        return self.force_scale * float(curve.force_n(min(max(strain, curve.strain_min), curve.strain_max)))


@dataclass(frozen=True)
class Launch:
    """Everything one launch needs: the vehicle, the rail, the cords and the roller setting."""

    vehicle: Vehicle
    rail: Rail
    cords: CordSet
    roller_displacement_m: float = 0.0
    include_cord_mass: bool = True

    def __post_init__(self) -> None:
        d = self.roller_displacement_m
        _require(_finite(d) and d >= 0, "launch.roller_displacement_m", "must be finite and >= 0 m", d)
        _require(d <= self.rail.roller_travel_m + 1e-12, "launch.roller_displacement_m",
                 f"{d:.4g} m exceeds the rail's roller travel {self.rail.roller_travel_m:.4g} m")

    @property
    def start_path_m(self) -> float:
        """Cord path length at the locked start with the roller set [m]."""
        return self.rail.cord_path_length_m + 2.0 * self.roller_displacement_m

    @property
    def start_strain(self) -> float:
        b = self.cords.length_m
        return (self.start_path_m - b) / b

    @property
    def end_strain(self) -> float:
        b = self.cords.length_m
        return (self.start_path_m - self.rail.stroke_m - b) / b

    def with_roller(self, roller_displacement_m: float) -> "Launch":
        return Launch(self.vehicle, self.rail, self.cords, roller_displacement_m, self.include_cord_mass)
