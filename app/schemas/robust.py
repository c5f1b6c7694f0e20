"""POST /api/v1/designs/robust: one cord set for every scenario of a mass × temperature (× thrust lost) set."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import ConfigDict, Field, model_validator

from app.schemas.base import RequestModel, ResponseModel, StoredRequest, StoredResource, quantity
from app.schemas.designs import ConstraintMargin, DesignRequest, DesignStatus, SolverStats
from app.schemas.examples import DESIGN_EXAMPLE
from app.schemas.field import ChartFigures, EngineOutCheck
from app.schemas.inputs import MIN_UAV_MASS_KG
from solver import limits
from solver.limits import MAX_SCENARIOS

MAX_SCENARIO_VALUES = 8

ROBUST_EXAMPLE = {**DESIGN_EXAMPLE, "name": "paper rail, 55–75 kg, −10…30 °C",
                  "search": {**DESIGN_EXAMPLE["search"], "alternatives": 1},
                  "scenarios": {"uav_mass_kg": [55, 75], "temperature_c": [-10, 30], "thrust_lost": False}}


class Scenarios(RequestModel):
    """The cases the one catapult must launch: every mass × every temperature (× thrust on and lost)."""

    uav_mass_kg: list[Annotated[float, Field(ge=MIN_UAV_MASS_KG, le=5000)]] = quantity(
        description="UAV masses; the range's ends [min, max] suffice where the response is monotone, interior "
                    "points may be added", unit="kg", min_length=1, max_length=MAX_SCENARIO_VALUES)
    temperature_c: list[Annotated[float, Field(ge=limits.TEMPERATURE_RANGE_C[0],
                                              le=limits.TEMPERATURE_RANGE_C[1])]] | None = quantity(
        None, description="Cord temperatures (ends of the range, or more points); omitted = environment."
                          "temperature_c, or 20 °C (the catalogue's reference) if that is omitted too",
        unit="°C", min_length=1, max_length=MAX_SCENARIO_VALUES)
    thrust_lost: bool = Field(False, description="Add every (mass, temperature) again with zero thrust (engine "
                                                 "out at launch); the UAV must have thrust to lose")

    @model_validator(mode="after")
    def _not_too_many(self) -> Scenarios:
        count = len(set(self.uav_mass_kg)) * len(set(self.temperature_c or [0])) * (2 if self.thrust_lost else 1)
        if count > MAX_SCENARIOS:
            raise ValueError(f"{count} scenarios (masses × temperatures{' × 2' if self.thrust_lost else ''}) exceed "
                             f"the {MAX_SCENARIOS} allowed: give fewer values (the range's ends suffice)")
        return self


class RobustDesignRequest(DesignRequest):
    """A design request (as POST /api/v1/designs takes it) and the scenarios the design must meet together.

    The objective is over the worst scenario (min_peak_acceleration: the least worst-case peak)."""

    model_config = ConfigDict(json_schema_extra={"examples": [ROBUST_EXAMPLE]})

    scenarios: Scenarios


class Scenario(ResponseModel):
    uav_mass_kg: float = quantity(description="UAV mass", unit="kg")
    temperature_c: float | None = quantity(description="Cord temperature", unit="°C")
    thrust_lost: bool
    label: str


class ScenarioSetting(ResponseModel):
    """One scenario of a robust design: its gentlest roller setting, verified by re-simulation."""

    scenario: Scenario
    force_scale: float = quantity(description="Cord force factor at the scenario's temperature", unit="-")
    required_speed_m_s: float = quantity(description="(1 + speed_margin) × stall speed", unit="m/s")
    roller_displacement_m: float = quantity(description="The setting to use for this scenario", unit="m")
    set_by: str = Field(description="exit_speed, end_elongation, roller_home or nlp")
    exit_speed_m_s: float = quantity(description="Re-simulated exit speed", unit="m/s")
    peak_acceleration_g: float = quantity(description="Re-simulated peak acceleration", unit="g")
    launch_time_s: float = quantity(description="Launch time", unit="s")
    start_elongation: float = quantity(description="Cord strain at release", unit="-")
    end_elongation: float = quantity(description="Cord strain at the rail end", unit="-")
    max_cord_force_n: float = quantity(description="Peak force of one cord", unit="N")
    stored_energy_j: float = quantity(description="Work the cords release over the stroke", unit="J")
    margins: list[ConstraintMargin] = Field(description="Every requirement, positive when met")
    warnings: list[str]


class RobustChoice(ResponseModel):
    """One cord set (type, count, length) for every scenario."""

    cord_id: str
    diameter_mm: float | None = quantity(description="Nominal cord diameter", unit="mm")
    count: int = quantity(description="Number of cords", unit="-")
    cord_length_m: float = quantity(description="Shared un-stretched length", unit="m")
    worst_peak_acceleration_g: float = quantity(description="Largest re-simulated peak over the scenarios",
                                                unit="g")
    worst_scenario: Scenario
    least_speed_margin_m_s: float = quantity(description="Smallest exit − required speed over the scenarios",
                                             unit="m/s")
    objective_value: float
    settings: list[ScenarioSetting] = Field(description="One per scenario, in `scenarios` order")
    nlp_worst_peak_g: float = quantity(description="The optimiser's own worst peak (its coarse grid)", unit="g")
    interior_feasible: bool | None = Field(description="Every cell of interior_check is feasible (null: not "
                                                       "checked)")
    interior_check: ChartFigures | None = Field(description="The design charted over a finer mass × "
                                                              "temperature grid (a setting chart, thrust on)")


class ScenarioVerdict(ResponseModel):
    scenario: Scenario
    reason: Literal["impossible_alone", "conflict"] = Field(
        description="impossible_alone: no cord set launches it even by itself; conflict: not together with the "
                    "other scenario the message names")
    message: str
    binding: list[str]


class ScenarioEngineOut(EngineOutCheck):
    scenario: Scenario


class RobustLinks(ResponseModel):
    self: str


class RobustDesignResponse(StoredResource):
    """A stored robust design case; an infeasible request is an answer naming the scenarios to blame."""

    kind: Literal["robust_design"] = "robust_design"
    name: str | None
    status: DesignStatus
    success: bool
    message: str
    request: Annotated[RobustDesignRequest, StoredRequest] = Field(
        description="The request as understood, defaults filled (POST it again to repeat the case)")
    scenarios: list[Scenario]
    best: RobustChoice | None
    alternatives: list[RobustChoice]
    impossible_scenarios: list[ScenarioVerdict] = Field(description="Where infeasible: the scenarios to blame")
    engine_out: list[ScenarioEngineOut] | None = Field(
        None, description="The best design at each thrust-on scenario's setting, launched with zero thrust")
    solver: SolverStats
    warnings: list[str]
    links: RobustLinks


__all__ = ["RobustDesignRequest", "RobustDesignResponse", "Scenarios"]
