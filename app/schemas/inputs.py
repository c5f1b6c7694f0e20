"""The shared input blocks: UAV, cradle, rail, environment, and a cord (catalogue or inline)."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Discriminator, Field, Tag, ValidationInfo, field_validator

from app.schemas.base import RequestModel, above_field, quantity
from solver import limits

#: Cord ids: what the catalogue and POST /api/v1/cords accept.
CORD_ID_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9._-]{0,99}$"
#: Points of a tabulated curve; a curve of more than 9 is fitted onto 8 cubic segments (catalog.curves).
MAX_CURVE_POINTS = 1000
MAX_FORCE_N = 1e6
#: Lightest UAV mass accepted [kg]: 1 g, below any aircraft launched from a rail, and far from the subnormal
#: numbers (5e-324) that "> 0" alone would let through.
MIN_UAV_MASS_KG = 1e-3


class ConstantThrust(RequestModel):
    """Propeller thrust that does not fall with speed (the paper's Assumption 12)."""

    kind: Literal["constant"]
    thrust_n: float = quantity(description="Thrust along the rail", unit="N", ge=0, le=1e5)


class LinearThrust(RequestModel):
    """Thrust falling linearly with speed: T(v) = static_thrust_n · (1 − v / zero_thrust_speed_m_s) (paper eq. 7)."""

    kind: Literal["linear"]
    static_thrust_n: float = quantity(description="Thrust at rest", unit="N", ge=0, le=1e5)
    zero_thrust_speed_m_s: float = quantity(description="Speed at which thrust falls to zero (a propeller's is "
                                            "well above any launch's first metre per second)", unit="m/s",
                                            ge=1.0, le=1000)


Thrust = Annotated[ConstantThrust | LinearThrust, Field(discriminator="kind")]


class Uav(RequestModel):
    """The aircraft. Omitted aerodynamic figures mean no aerodynamic force; omitted thrust means none."""

    mass_kg: float = quantity(description="UAV mass (without the cradle)", unit="kg", ge=MIN_UAV_MASS_KG, le=5000)
    stall_speed_m_s: float | None = quantity(
        None, description="Stall speed; designs require exit speed >= (1 + speed_margin) × this. "
                          "Optional for a simulation", unit="m/s", gt=0, le=200)
    wing_area_m2: float = quantity(0.0, description="Reference wing area S for lift and drag", unit="m²",
                                   ge=0, le=100)
    drag_coefficient: float = quantity(0.0, description="Drag coefficient Cx on the wing area", unit="-", ge=0, le=5)
    lift_coefficient: float = quantity(0.0, description="Lift coefficient Cz on the wing area (in the launch "
                                                        "attitude)", unit="-", ge=0, le=5)
    thrust: Thrust | None = Field(None, description="Propeller thrust along the rail; omitted = no thrust")


class DesignUav(Uav):
    stall_speed_m_s: float = quantity(description="Stall speed; the design requires exit speed >= "
                                                  "(1 + speed_margin) × this", unit="m/s", gt=0, le=200)


class Cradle(RequestModel):
    """The sliding carriage the UAV sits on."""

    mass_kg: float = quantity(description="Cradle mass, accelerated with the UAV", unit="kg", ge=0, le=5000)
    friction_coefficient: float = quantity(description="Coulomb friction coefficient μ of the cradle on the "
                                                       "rail (on the normal force)", unit="-", ge=0,
                                                       le=limits.MAX_FRICTION_COEFFICIENT)


class RailGeometry(RequestModel):
    """Launcher geometry (physics brief section 1)."""

    stroke_m: float = quantity(description="Effective stroke L: cradle travel from the locked start to the "
                                           "damper", unit="m", gt=0, le=100)
    elevation_deg: float = quantity(description="Rail elevation above horizontal", unit="deg", ge=0,
                                  le=limits.MAX_ELEVATION_DEG)
    cord_path_length_m: float = quantity(description="Cord path length at the locked start with the rear "
                                                     "roller at home (P0); must exceed the stroke", unit="m",
                                         gt=0, le=1000)
    roller_travel_m: float = quantity(0.0, description="How far back the rear roller may move (each metre "
                                                       "lengthens the cord path by 2 m)", unit="m", ge=0, le=100)

    @field_validator("cord_path_length_m")
    @classmethod
    def _path_exceeds_stroke(cls, value: float, info: ValidationInfo) -> float:
        return above_field(value, info, "stroke_m", "m", "the cords would go slack before the rail end")


class Environment(RequestModel):
    air_density_kg_m3: float = quantity(1.225, description="Air density ρ (ISA sea level by default)",
                                        unit="kg/m³", ge=0, le=limits.MAX_AIR_DENSITY_KG_M3)
    temperature_c: float | None = quantity(
        None, description="Air and cord temperature; scales cord force by the cord's temperature coefficient "
                          "where the catalogue knows one", unit="°C", ge=limits.TEMPERATURE_RANGE_C[0],
        le=limits.TEMPERATURE_RANGE_C[1])


class CatalogCordRef(RequestModel):
    """A cord from the catalogue (built-in or added with POST /api/v1/cords)."""

    kind: Literal["catalog"] = "catalog"
    id: str = Field(description="Catalogue id, as listed by GET /api/v1/cords", pattern=CORD_ID_PATTERN,
                    examples=["sandow-18"])


class LinearCord(RequestModel):
    """One cord's force, linear in strain over strain 0 … 1: F = force_at_zero_n + force_per_unit_strain_n · ε.

    The paper's real Ø18 cord is force_at_zero_n 330, force_per_unit_strain_n 979.2.
    """

    kind: Literal["linear"]
    force_at_zero_n: float = quantity(description="Force of one cord extrapolated to zero strain", unit="N",
                                      ge=-MAX_FORCE_N, le=MAX_FORCE_N)
    force_per_unit_strain_n: float = quantity(description="Force of one cord per unit strain (N per 100 % "
                                                          "elongation)", unit="N", gt=0, le=1e7)
    mass_kg_per_m: float | None = quantity(None, description="Cord mass per un-stretched metre; omitted = cord "
                                                             "mass neglected", unit="kg/m", ge=0, le=10)


class PointsCord(RequestModel):
    """One cord's force tabulated against strain, joined by a monotone cubic (PCHIP); not extrapolated."""

    kind: Literal["points"]
    elongation: list[Annotated[float, Field(ge=0, le=1)]] = quantity(
        description="Strain points (elongation / un-stretched length), strictly increasing, within 0 … 1",
        unit="-", min_length=2, max_length=MAX_CURVE_POINTS)
    force_n: list[Annotated[float, Field(ge=0, le=MAX_FORCE_N)]] = quantity(
        description="Force of one cord at each strain point, loading branch", unit="N",
        min_length=2, max_length=MAX_CURVE_POINTS)
    unloading_force_n: list[Annotated[float, Field(ge=0, le=MAX_FORCE_N)]] | None = quantity(
        None, description="Force on the unloading branch at the same strains (the launch runs on it); omitted = "
                          "no hysteresis", unit="N", min_length=2, max_length=MAX_CURVE_POINTS)
    mass_kg_per_m: float | None = quantity(None, description="Cord mass per un-stretched metre; omitted = cord "
                                                             "mass neglected", unit="kg/m", ge=0, le=10)

    @field_validator("elongation")
    @classmethod
    def _increasing(cls, value: list[float]) -> list[float]:
        return strictly_increasing(value)

    @field_validator("force_n", "unloading_force_n")
    @classmethod
    def _one_per_point(cls, value: list[float] | None, info: ValidationInfo) -> list[float] | None:
        return one_force_per_point(value, info)


def strictly_increasing(elongation: list[float]) -> list[float]:
    if any(b <= a for a, b in zip(elongation, elongation[1:])):
        raise ValueError("elongation points must be strictly increasing")
    return elongation


def one_force_per_point(forces: list[float] | None, info: ValidationInfo) -> list[float] | None:
    """A force column must have one value per elongation point, and rise with it."""
    points = info.data.get("elongation")
    if forces is not None and points is not None and len(forces) != len(points):
        raise ValueError(f"has {len(forces)} values for {len(points)} elongation points")
    if forces is not None:
        for i in range(1, len(forces)):
            if not forces[i] > forces[i - 1]:
                raise ValueError(f"force must rise strictly with elongation: {forces[i]:g} N at point {i} is "
                                 f"not above {forces[i - 1]:g} N at point {i - 1} (the force of ONE cord)")
    return forces


def _cord_kind(value: Any) -> str:
    if isinstance(value, dict):
        return str(value.get("kind", "catalog"))
    return getattr(value, "kind", "catalog")


CordChoice = Annotated[
    Annotated[CatalogCordRef, Tag("catalog")] | Annotated[LinearCord, Tag("linear")]
    | Annotated[PointsCord, Tag("points")],
    Discriminator(_cord_kind, custom_error_type="cord_kind",
                  custom_error_message="a cord is {\"id\": \"...\"} (catalogue) or has \"kind\": "
                                       "\"linear\" or \"points\""),
]
"""``{"id": ...}`` (catalogue), ``{"kind": "linear", ...}`` or ``{"kind": "points", ...}``."""
