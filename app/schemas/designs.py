"""POST/GET /api/v1/designs: size a catapult, and the stored cases."""

from __future__ import annotations

from enum import Enum
from typing import Annotated, Any, Literal

from pydantic import ConfigDict, Field, ValidationInfo, field_validator

from app.schemas.base import RequestModel, ResponseModel, StoredRequest, StoredResource, above_field, quantity
from app.schemas.calibrations import CALIBRATION_ID_FIELD, CalibrationCheck
from app.schemas.examples import DESIGN_EXAMPLE
from app.schemas.field import EngineOutCheck, SensitivityReport
from app.schemas.cords import CordProvenance
from app.schemas.inputs import CORD_ID_PATTERN, Cradle, DesignUav, Environment, RailGeometry
from app.schemas.performance import DesignPerformance
from solver import limits
from app.schemas.requirements_sheet import ComplianceRow, CornerSetting, RequirementsSheet
from solver.sizing.problem import Objective


DesignStatus = Literal["optimal", "feasible", "infeasible", "time_limit"]
#: The sizing objectives, and pareto: every non-dominated design.
SearchObjective = Enum("SearchObjective", {**{o.name: o.value for o in Objective}, "PARETO": "pareto"}, type=str)


class Requirements(RequestModel):
    """What the launch must achieve; the defaults are the paper's design task."""

    speed_margin: float = quantity(0.15, description="Exit speed must be at least (1 + speed_margin) × stall "
                                                     "speed", unit="-", ge=0, le=limits.MAX_SPEED_MARGIN)
    max_acceleration_g: float = quantity(10.0, description="Peak acceleration limit (g = 9.81 m/s²)", unit="g",
                                         gt=0, le=limits.MAX_ACCELERATION_LIMIT_G)
    min_elongation: float = quantity(0.20, description="Cord strain at the rail end must be at least this (the "
                                                       "cord's own window if tighter)", unit="-", ge=0, lt=1)
    max_elongation: float = quantity(0.80, description="Cord strain at the locked start must be at most this "
                                                       "(the cord's own window if tighter)", unit="-", gt=0, le=1)

    @field_validator("max_elongation")
    @classmethod
    def _window_not_empty(cls, value: float, info: ValidationInfo) -> float:
        return above_field(value, info, "min_elongation")


class Search(RequestModel):
    """What the optimiser may choose from, and what it optimises."""

    cord_ids: list[Annotated[str, Field(pattern=CORD_ID_PATTERN)]] | None = Field(
        None, min_length=1, max_length=100,
        description="Catalogue cords to choose from; omitted = every published and measured cord (the estimated ones "
                    "too with allow_estimated_cords), filled in the stored request")

    max_cords: int = quantity(16, description="Most cords the design may use", unit="-", ge=1, le=limits.MAX_CORD_COUNT)
    cord_length_m: float | None = quantity(None, description="Fixed un-stretched cord length; omitted = chosen "
                                                             "by the optimiser", unit="m", gt=0, le=1000)
    objective: SearchObjective = Field(
        SearchObjective.MIN_PEAK_ACCELERATION, description="What the best design minimises; pareto: every non-dominated "
                                                     "design over peak acceleration, cord count, cord mass and "
                                                     "stored energy (pareto_front), the gentlest as the design")
    alternatives: int = quantity(5, description="How many runner-up designs to return", unit="-", ge=0,
                                 le=limits.MAX_ALTERNATIVES)
    include_cord_mass: bool = Field(True, description="Accelerate a third of the cords' mass with the cradle")
    derating: float = quantity(1.0, description="Factor on every cord's force for ageing (1 = as catalogued)",
                               unit="-", gt=0, le=limits.MAX_DERATING)
    allow_estimated_cords: bool = Field(False, description="Search estimated cords too (curves derived from another "
                                                           "cord's, not measured); a design using one is re-checked "
                                                           "at both ends of its force band")

    @field_validator("cord_ids")
    @classmethod
    def _each_once(cls, value: list[str] | None) -> list[str] | None:
        if value is not None and len(set(value)) != len(value):
            repeated = sorted({cord_id for cord_id in value if value.count(cord_id) > 1})
            raise ValueError(f"lists {', '.join(repeated)} more than once: name each cord once")
        return value


class DesignRequest(RequestModel):
    model_config = ConfigDict(json_schema_extra={"examples": [DESIGN_EXAMPLE]})

    name: str | None = Field(None, max_length=200, description="A label for the case")
    uav: DesignUav
    cradle: Cradle
    rail: RailGeometry
    environment: Environment = Field(default_factory=Environment)
    requirements: Requirements = Field(default_factory=Requirements)
    search: Search = Field(default_factory=Search)
    calibration_id: str | None = Field(**CALIBRATION_ID_FIELD)
    requirements_sheet: RequirementsSheet | None = Field(
        None, description="The launcher's requirements (ranges and limits); the design is sized to meet it whole and "
                          "the answer carries a compliance matrix")


class DesignChoice(ResponseModel):
    cord_id: str
    diameter_mm: float | None = quantity(None, description="Nominal cord diameter", unit="mm")
    count: int = quantity(description="Number of cords", unit="-")
    cord_length_m: float = quantity(description="Un-stretched length of each cord", unit="m")
    roller_displacement_m: float = quantity(description="Rear-roller setting back from home", unit="m")
    preload_force_n: float = quantity(description="Force of the WHOLE SET (all cords together, not one cord) at the "
                                                  "rail end, on the launch branch: the pre-tension the roller "
                                                  "setting leaves after the stroke. Per-cord figures are "
                                                  "performance.max_cord_force_n and lock_tension_per_cord_n",
                                      unit="N")


class ConstraintMargin(ResponseModel):
    name: str
    value: float = Field(description="The design's figure, in `unit`")
    limit: float = Field(description="The requirement, in `unit`")
    unit: str
    margin: float = Field(description="Positive when satisfied, in `unit`")
    relative_margin: float = quantity(description="margin / |limit|", unit="-")
    binding: bool


class Candidate(ResponseModel):
    design: DesignChoice
    performance: DesignPerformance
    objective_value: float
    margins: list[ConstraintMargin]


class Diagnosis(ResponseModel):
    binding: list[str] = Field(description="The requirements no design can meet together")
    message: str
    suggestions: list[str] = Field(description="Changes that would make a design feasible, with figures")
    quantities: dict[str, float] = Field(default_factory=dict, description="The figures behind the diagnosis")


class SolverStats(ResponseModel):
    candidates: int = Field(description="Cord × count pairs considered")
    pruned: int = Field(description="Of those, excluded by the analytic bounds")
    nlp_solves: int = Field(description="IPOPT solves")
    nlp_certified: int = Field(0, description="Candidates whose NLP optimum was certified at a predicted vertex "
                                              "(first-order KKT conditions with strict multipliers), without IPOPT")
    wall_time_ms: float = quantity(description="Solver wall time", unit="ms")
    timed_out: bool = Field(description="The search stopped at its time limit (a budget of work, the same under "
                                        "any load) or at the request's deadline; the answer is the best found")


class Assumption(ResponseModel):
    cord_id: str
    field: str = Field(description="The cord figure the assumption is about (data_quality, unloading, mass_kg_per_m "
                                   "...)")
    text: str


class DesignLinks(ResponseModel):
    """Where the case's resources are; a case without a design (infeasible) links only to itself."""

    self: str
    trajectory: str | None = None
    plot: str | None = None
    setting_chart: str | None = None
    sensitivities: str | None = None
    engine_out: str | None = None
    cord: str | None = Field(None, description="Force–elongation plot of the chosen cord (SVG)")
    pareto: str | None = Field(None, description="The Pareto front's plot (SVG), with search.objective pareto")


class ParetoObjectives(ResponseModel):
    peak_acceleration_g: float = quantity(description="Peak acceleration of the launch", unit="g")
    cord_count: int = quantity(description="Number of cords", unit="-")
    cord_mass_kg: float = quantity(description="Mass of the cords (0 where the cord's mass is not known)", unit="kg")
    stored_energy_j: float = quantity(description="Energy stored in the cords at the locked start", unit="J")


class ParetoMember(ResponseModel):
    """A design no other design beats in every objective (re-simulated, and certified non-dominated)."""

    design: DesignChoice
    performance: DesignPerformance
    objectives: ParetoObjectives
    margins: list[ConstraintMargin]


class DesignResponse(StoredResource):
    """A stored design case: the request, the best design, alternatives, or why none works."""

    kind: Literal["design"] = "design"
    name: str | None
    status: DesignStatus = Field(description="optimal; feasible (the time limit stopped the search: best found, "
                                             "not proven optimal); infeasible (no design meets every requirement: "
                                             "see diagnosis); time_limit (stopped before any design was found)")
    success: bool = Field(description="A design meeting every requirement was found")
    message: str
    request: Annotated[DesignRequest, StoredRequest] = Field(
        description="The request as understood, defaults filled (POST it again to repeat the case)")
    required_speed_m_s: float = quantity(description="(1 + speed_margin) × stall speed", unit="m/s")
    objective: str
    objective_value: float | None
    design: DesignChoice | None
    performance: DesignPerformance | None
    margins: list[ConstraintMargin]
    alternatives: list[Candidate]
    diagnosis: Diagnosis | None = Field(description="Present when infeasible")
    free_length_alternative: Candidate | None = Field(
        None, description="When a fixed search.cord_length_m made the request infeasible: the best design with the "
                          "length left free")
    engine_out: EngineOutCheck | None = Field(
        None, description="The best design launched with zero thrust (engine dead at launch): exit speed, and "
                          "below_stall when the UAV could not fly. Null when there is no design (cases stored "
                          "before this check: see links.engine_out)")
    sensitivities: SensitivityReport | None = Field(
        None, description="Derivatives of the best design's exit speed and peak acceleration with respect to each "
                          "physical input. Null when there is no design")
    pareto_front: list[ParetoMember] | None = Field(
        None, description="With search.objective pareto: the non-dominated designs, gentlest launch first (see "
                          "links.pareto for the plot); null otherwise")
    solver: SolverStats
    warnings: list[str]
    cord_origins: dict[str, CordProvenance] | None = Field(
        None, description="Each cord the answer names and where it comes from: built-in (the service's catalogue), "
                          "user-approved (added by a user, approved by an admin), user-own (added by the caller, "
                          "not approved)")
    assumptions: list[Assumption] = Field(default_factory=list, description="What the answer rests on, per cord "
                                                                            "(data quality, missing branches, "
                                                                            "estimated figures)")
    data_checks: dict[str, Any] | None = Field(
        None, description="The best design re-simulated where its cord data are uncertain: on the loading branch "
                          "(no unloading branch known) and at both ends of an estimated cord's force band")
    calibration_check: CalibrationCheck | None = Field(
        None, description="With calibration_id: the best design at the fitted values ± 2 standard errors")
    compliance: list[ComplianceRow] | None = Field(
        None, description="With a requirements_sheet: one row per requirement, met / not_met / not_checkable")
    settings: list[CornerSetting] | None = Field(
        None, description="With a range in the requirements_sheet: the roller setting and launch at every corner of "
                          "the ranges. The design's own figures are at the corner needing the most energy")
    links: DesignLinks


class DesignPage(ResponseModel):
    items: list[DesignResponse] = Field(description="Newest first")
    total: int
    limit: int
    offset: int
    next: str | None = Field(description="URL of the next page, null on the last")


class Trajectory(ResponseModel):
    """The best design's time histories (also as CSV with ?format=csv)."""

    design_id: str
    required_speed_m_s: float = quantity(description="(1 + speed_margin) × stall speed", unit="m/s")
    max_acceleration_g: float = quantity(description="The request's acceleration limit", unit="g")
    time_s: list[float] = quantity(description="Time since release", unit="s")
    travel_m: list[float] = quantity(description="Cradle travel from the locked start", unit="m")
    speed_m_s: list[float] = quantity(description="Cradle speed", unit="m/s")
    acceleration_g: list[float] = quantity(description="Cradle acceleration", unit="g")
    cord_force_per_cord_n: list[float] = quantity(description="Force of one cord", unit="N")
    normal_force_n: list[float] = quantity(description="Normal force of the cradle on the rail", unit="N")
    strain: list[float] = quantity(description="Cord strain", unit="-")
