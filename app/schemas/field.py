"""Field tools of a stored design: setting chart, sensitivities, engine-out check.

Responses only: the tools take query parameters (see app/api/routes/field.py).
Accelerations are in g = 9.81 m/s², elongations are strains (0.2 = 20 %).
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, field_validator

from app.schemas.base import ResponseModel, quantity

LimitName = Literal["exit_speed", "peak_acceleration", "roller_travel", "start_elongation", "end_elongation",
                    "elongation_window", "rated_load", "cannot_start"]


class LimitViolation(ResponseModel):
    """A limit that makes a case impossible, and by how much."""

    name: LimitName = Field(description="The limit to change first: exit_speed (the strongest setting is too "
                                        "slow), peak_acceleration, roller_travel, start_elongation, "
                                        "end_elongation, elongation_window (the cords are too short for the "
                                        "stroke), rated_load, cannot_start")
    value: float = Field(description="What the case would need or reach, in `unit`")
    limit: float = Field(description="The limit, in `unit`")
    unit: str = Field(description="m/s, g, m, - (strain) or N")
    excess: float = Field(description="How far beyond the limit (> 0), in `unit`")
    message: str = Field(description="A sentence a crew or designer can act on")


class RollerSetting(ResponseModel):
    """The gentlest rear-roller setting for one UAV mass and temperature, or why there is none."""

    uav_mass_kg: float = quantity(description="UAV mass (the cradle's is added)", unit="kg")
    temperature_c: float | None = quantity(description="Cord temperature; null = catalogue force", unit="°C")
    force_scale: float = quantity(description="Factor on the catalogue cord force at that temperature (and "
                                              "derating)", unit="-")
    required_speed_m_s: float = quantity(description="(1 + speed_margin) × stall speed", unit="m/s")
    thrust_lost: bool = Field(description="Computed with zero thrust")
    feasible: bool = Field(description="A setting meets every limit")
    roller_displacement_m: float | None = quantity(description="The setting to use, back from home; null where "
                                                               "impossible", unit="m")
    set_by: Literal["exit_speed", "end_elongation", "roller_home"] | None = Field(
        description="exit_speed: least preload reaching the required speed; end_elongation: the window's floor "
                    "already exceeds it; roller_home: d = 0 already exceeds it")
    evaluated_roller_displacement_m: float | None = quantity(
        description="The setting the figures below belong to (where impossible: the one tried)", unit="m")
    exit_speed_m_s: float | None = quantity(description="Speed at the rail end", unit="m/s")
    peak_acceleration_g: float | None = quantity(description="Peak acceleration", unit="g")
    launch_time_s: float | None = quantity(description="Time from release to the rail end", unit="s")
    start_elongation: float | None = quantity(description="Cord strain at release", unit="-")
    end_elongation: float | None = quantity(description="Cord strain at the rail end", unit="-")
    max_cord_force_n: float | None = quantity(description="Peak force of one cord", unit="N")
    preload_force_n: float | None = quantity(description="Force of the whole set at the rail end", unit="N")
    needed_roller_displacement_m: float | None = quantity(
        description="Where the speed needs more than the allowed settings: the setting that would reach it",
        unit="m")
    violations: list[LimitViolation] = Field(description="Why the case is impossible (empty where feasible)")
    warnings: list[str]
    limit: str | None = Field(description="Name of the first violated limit (null where feasible)")
    message: str


class RollerRange(ResponseModel):
    floor_m: float = quantity(description="Least setting: the end elongation reaches the window's floor (or 0)",
                              unit="m")
    ceiling_m: float = quantity(description="Greatest setting: the roller travel or the window's top", unit="m")
    ceiling_limit: Literal["roller_travel", "start_elongation"] = Field(description="What sets ceiling_m")
    roller_travel_m: float = quantity(description="The rail's roller travel", unit="m")


class ChartLinks(ResponseModel):
    design: str
    csv: str = Field(description="The same chart as CSV")
    svg: str = Field(description="The same chart as a printable SVG")


class ChartFigures(ResponseModel):
    """A setting chart's figures: rear-roller settings of cords fixed, over UAV masses × temperatures."""

    cord_id: str
    count: int = quantity(description="Number of cords", unit="-")
    cord_length_m: float = quantity(description="Un-stretched cord length", unit="m")
    max_acceleration_g: float = quantity(description="The request's acceleration limit", unit="g")
    gravity_m_s2: float = quantity(description="g used for accelerations", unit="m/s²")
    elongation_window: list[float] = quantity(description="[lo, hi] strain window", unit="-")
    roller_range_m: RollerRange = Field(description="Settings the window and the travel allow")
    uav_masses_kg: list[float] = quantity(description="Masses charted, increasing", unit="kg")
    temperatures_c: list[float | None] = quantity(description="Temperatures charted, increasing (null: catalogue "
                                                              "force)", unit="°C")
    thrust_lost: bool
    cells: list[RollerSetting] = Field(description="Temperature by temperature, mass increasing")
    notes: list[str] = Field(description="Assumptions, e.g. a cord with no known temperature coefficient")

    @field_validator("cells", mode="before")
    @classmethod
    def _temperature_by_temperature(cls, cells):
        """The solver's chart holds one row of cells per temperature; the answer lists them row after row."""
        if isinstance(cells, tuple) and cells and isinstance(cells[0], tuple):
            return [cell for row in cells for cell in row]
        return cells


class SettingChart(ChartFigures):
    """Rear-roller settings of a stored design (its cords fixed) over UAV masses × temperatures."""

    design_id: str
    design_uav_mass_kg: float = quantity(description="The design's own UAV mass", unit="kg")
    design_roller_displacement_m: float = quantity(description="The design's own roller setting", unit="m")
    links: ChartLinks


class Sensitivity(ResponseModel):
    """Derivatives of the launch with respect to one physical input (CasADi automatic differentiation)."""

    name: Literal["mass_kg", "elevation_deg", "friction_coefficient", "thrust_static_n", "drag_coefficient",
                  "force_scale", "roller_displacement_m", "temperature_c"]
    description: str
    unit: str = Field(description="The input's unit")
    value: float = Field(description="The input's value in the design, in `unit`")
    exit_speed_per_unit: float = Field(description="d(exit speed)/d(input) [m/s per `unit`]")
    peak_acceleration_g_per_unit: float = Field(description="d(peak acceleration)/d(input) [g per `unit`]")
    launch_time_s_per_unit: float = Field(description="d(launch time)/d(input) [s per `unit`]")
    exit_speed_elasticity: float | None = quantity(description="Relative: (dv/dθ)·θ/v", unit="-")
    peak_acceleration_elasticity: float | None = quantity(description="Relative: (da/dθ)·θ/a", unit="-")


class SensitivityReport(ResponseModel):
    """Sensitivities of the design's launch (at its roller setting)."""

    exit_speed_m_s: float = quantity(description="Exit speed of the launch differentiated", unit="m/s")
    peak_acceleration_g: float = quantity(description="Its peak acceleration", unit="g")
    launch_time_s: float = quantity(description="Its launch time", unit="s")
    peak_time_s: float = quantity(description="When the peak occurs (0: at release)", unit="s")
    n_steps: int = Field(description="RK4 steps differentiated (the simulator's)")
    gravity_m_s2: float = quantity(description="g used for accelerations", unit="m/s²")
    inputs: list[Sensitivity]
    warnings: list[str]


class EngineOutCheck(ResponseModel):
    """The design's launch with zero thrust (engine dead at launch), against stall."""

    uav_mass_kg: float = quantity(description="UAV mass checked", unit="kg")
    temperature_c: float | None = quantity(description="Cord temperature checked", unit="°C")
    roller_displacement_m: float = quantity(description="The design's setting, used for both launches", unit="m")
    exit_speed_m_s: float = quantity(description="Exit speed with zero thrust (0 where the cradle does not reach "
                                                 "the rail end)", unit="m/s")
    nominal_exit_speed_m_s: float | None = quantity(description="Exit speed with the design's thrust", unit="m/s")
    speed_loss_m_s: float | None = quantity(description="nominal − engine-out exit speed", unit="m/s")
    stall_speed_m_s: float = quantity(description="Stall speed", unit="m/s")
    required_speed_m_s: float = quantity(description="(1 + speed_margin) × stall speed", unit="m/s")
    below_stall: bool = Field(description="Engine-out exit speed below stall: the UAV cannot fly off the rail")
    below_required: bool = Field(description="Engine-out exit speed below the required speed")
    peak_acceleration_g: float | None = quantity(description="Peak of the engine-out launch", unit="g")
    launch_error: str | None = Field(description="cannot_start or stops_on_rail where the cords alone do not "
                                                 "launch")
    message: str
    setting_for_required_speed: RollerSetting | None = Field(
        None, description="The gentlest roller setting reaching the required speed with zero thrust, or why none "
                          "does. Null in a design response: the search costs as much as the rest of the check, so "
                          "it is made on the first GET of the design's links.engine_out, and stored")
