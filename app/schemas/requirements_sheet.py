"""The launcher's requirements sheet on a design request, and the compliance matrix that answers it."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, field_validator

from app.schemas.base import RequestModel, ResponseModel, quantity
from solver.limits import MAX_ELEVATION_DEG

AnglePair = Annotated[list[Annotated[float, Field(ge=0, le=MAX_ELEVATION_DEG)]], Field(min_length=2, max_length=2)]
MassPair = Annotated[list[Annotated[float, Field(gt=0, le=5000)]], Field(min_length=2, max_length=2)]
TemperaturePair = Annotated[list[Annotated[float, Field(ge=-90, le=90)]], Field(min_length=2, max_length=2)]


def _ordered(value: list[float] | None, lo_bound: float, hi_bound: float, unit: str) -> list[float] | None:
    if value is None:
        return value
    lo, hi = value
    if not lo_bound <= lo <= hi <= hi_bound:
        raise ValueError(f"must be [lo, hi] with {lo_bound:g} <= lo <= hi <= {hi_bound:g} {unit} "
                         f"(got [{lo:g}, {hi:g}])")
    return value


class RequirementsSheet(RequestModel):
    """What the launcher must do (the paper's Table 1). Every field is optional; a range replaces the request's
    single value (rail.elevation_deg, uav.mass_kg, environment.temperature_c), max_acceleration_g replaces
    requirements.max_acceleration_g. With a sheet the design is sized to meet it whole."""

    launch_angle_range_deg: AnglePair | None = quantity(None, description="[lo, hi] rail elevations one cord set must "
                                                                     "serve (the paper's rail: 5° to 15°)", unit="deg")
    take_off_mass_range_kg: MassPair | None = quantity(None, description="[lightest, heaviest] UAV mass (without the "
                                                                     "cradle)", unit="kg")
    temperature_range_c: TemperaturePair | None = quantity(None, description="[lo, hi] operational cord temperature; "
                                                                  "checkable only for cords with a stiffness "
                                                                  "temperature coefficient", unit="°C")
    max_envelope_length_m: float | None = quantity(None, description="Longest launch envelope: stroke + front + "
                                                                     "rear overhang", unit="m", gt=0, le=1000)
    front_overhang_m: float | None = quantity(None, description="Launcher length ahead of the stroke (omitted: 0)",
                                              unit="m", ge=0, le=1000)
    rear_overhang_m: float | None = quantity(None, description="Launcher length behind the stroke (omitted: 0)",
                                             unit="m", ge=0, le=1000)
    max_acceleration_g: float | None = quantity(None, description="Acceleration limit at launch, release included "
                                                                  "(g = 9.81 m/s²)", unit="g", gt=0, le=100)
    max_winch_force_per_person_n: float | None = quantity(None, description="Most force one crew member may apply "
                                                                            "at the winch", unit="N", gt=0, le=1e5)
    crew: int | None = quantity(None, description="Crew members sharing the winch (omitted: 1)", unit="-",
                                ge=1, le=20)
    winch_mechanical_advantage: float | None = quantity(
        None, description="Mechanical advantage of the winch: the haul force at lock divided by this is the force "
                          "at the winch (omitted: 1, a direct haul)", unit="-", gt=0, le=1000)
    max_cord_mass_kg: float | None = quantity(None, description="Heaviest cord set the launcher may carry", unit="kg",
                                              gt=0, le=1e4)

    @field_validator("launch_angle_range_deg")
    @classmethod
    def _angles(cls, value):
        return _ordered(value, 0.0, 45.0, "deg")

    @field_validator("take_off_mass_range_kg")
    @classmethod
    def _masses(cls, value):
        return _ordered(value, 0.0, 5000.0, "kg")

    @field_validator("temperature_range_c")
    @classmethod
    def _temperatures(cls, value):
        return _ordered(value, -90.0, 90.0, "°C")


class ComplianceRow(ResponseModel):
    """One requirement of the sheet, checked on the design."""

    requirement: str = Field(description="final_launch_velocity, launch_angle_range, take_off_mass_range, "
                                         "temperature_range, max_envelope_length, max_acceleration, max_cord_mass "
                                         "or max_winch_force_per_person")
    status: Literal["met", "not_met", "not_checkable"]
    value: float | None = Field(description="The design's figure, in `unit` (for take_off_mass_range: the heaviest "
                                            "UAV launched at its speed at full roller travel)")
    limit: float | None = Field(description="The requirement, in `unit`")
    margin: float | None = Field(description="Positive when met, in `unit`; null when not checkable")
    unit: str
    detail: str = Field(description="Where the figure comes from, or why the row cannot be checked")


class CornerSetting(ResponseModel):
    """One corner of the sheet's ranges: the gentlest roller setting and the launch it gives."""

    elevation_deg: float = quantity(description="Rail elevation", unit="deg")
    uav_mass_kg: float = quantity(description="UAV mass", unit="kg")
    temperature_c: float | None = quantity(description="Cord temperature (null: the catalogue force)", unit="°C")
    roller_displacement_m: float | None = quantity(description="Rear-roller setting (null: none can launch)",
                                                   unit="m")
    exit_speed_m_s: float | None = quantity(description="Exit speed at that setting", unit="m/s")
    peak_acceleration_g: float | None = quantity(description="Peak acceleration, release included", unit="g")
