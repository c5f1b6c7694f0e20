"""POST /api/v1/simulations: analyse one configuration."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import ConfigDict, Field

from app.schemas.base import RequestModel, StoredRequest, StoredResource, quantity
from app.schemas.calibrations import CALIBRATION_ID_FIELD
from app.schemas.examples import SIMULATION_EXAMPLE
from app.schemas.inputs import CordChoice, Cradle, Environment, RailGeometry, Uav
from app.schemas.designs import Assumption
from app.schemas.performance import Performance


class Configuration(RequestModel):
    """The catapult as set up: which cords, how many, how long, and the rear-roller setting."""

    cord: CordChoice = Field(description='A catalogue cord {"id": ...} or an inline one ({"kind": "linear", ...} '
                                         'or {"kind": "points", ...})')
    count: int = quantity(description="Number of identical cords", unit="-", ge=1, le=100)
    cord_length_m: float = quantity(description="Un-stretched length b of each cord", unit="m", gt=0, le=1000)
    roller_displacement_m: float = quantity(
        0.0, description="Rear-roller displacement d back from home (preload); at most rail.roller_travel_m",
        unit="m", ge=0, le=100)
    include_cord_mass: bool = Field(True, description="Accelerate a third of the cords' mass with the cradle "
                                                      "(needs the cord's mass per metre)")
    derating: float = quantity(1.0, description="Factor on the cord force for ageing (1 = as catalogued)",
                               unit="-", gt=0, le=1.5)


class SimulationRequest(RequestModel):
    model_config = ConfigDict(json_schema_extra={"examples": [SIMULATION_EXAMPLE]})

    uav: Uav
    cradle: Cradle
    rail: RailGeometry
    environment: Environment = Field(default_factory=Environment)
    configuration: Configuration
    calibration_id: str | None = Field(**CALIBRATION_ID_FIELD)


class SimulationResponse(StoredResource):
    kind: Literal["simulation"] = "simulation"
    request: Annotated[SimulationRequest, StoredRequest] = Field(
        description="The request as understood, defaults filled (POST it again to repeat the case)")
    cord_id: str = Field(description="The catalogue id of the cord, or 'inline'")
    performance: Performance
    warnings: list[str] = Field(description="The performance warnings and anything the service adds "
                                            "(temperature not applied, stall speed not reached ...)")
    assumptions: list[Assumption] = Field(default_factory=list, description="What the answer rests on: the cord's "
                                                                            "data quality, missing branches, "
                                                                            "estimated figures")
