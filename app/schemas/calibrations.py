"""POST /api/v1/calibrations: fit friction, cord force factor (and drag area) to test shots."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import ConfigDict, Field, ValidationInfo, field_validator

from app.schemas.base import RequestModel, ResponseModel, StoredResource, quantity
from app.schemas.examples import CALIBRATION_EXAMPLE
from app.schemas.inputs import CordChoice, Cradle, RailGeometry

EstimateName = Literal["friction_coefficient", "force_factor", "drag_area_m2"]
MAX_SHOTS = 30
MAX_SAMPLES = 100
#: Most time-series samples in one request: each is a residual of the fit, and the NLP grows with them.
MAX_TOTAL_SAMPLES = 400
Time = Annotated[float, Field(ge=0, le=60)]


class CalibrationLauncher(RequestModel):
    """The catapult the shots were fired on."""

    rail: RailGeometry
    cord: CordChoice = Field(description='A catalogue cord {"id": ...} or an inline one ({"kind": "linear", ...} '
                                         'or {"kind": "points", ...}), as in simulations')
    count: int = quantity(description="Number of identical cords", unit="-", ge=1, le=100)
    cord_length_m: float = quantity(description="Un-stretched length b of each cord", unit="m", gt=0, le=1000)
    include_cord_mass: bool = Field(True, description="Accelerate a third of the cords' mass with the cradle "
                                                      "(needs the cord's mass per metre)")


def _same_length(values: list[float], info: ValidationInfo) -> list[float]:
    times = info.data.get("time_s")
    if times is not None and len(values) != len(times):
        raise ValueError(f"has {len(values)} values for {len(times)} times: give one per time")
    return values


class TravelSeries(RequestModel):
    """Cradle travel against time since release (high-speed video), before the rail end."""

    time_s: list[Time] = quantity(description="Times since release, strictly increasing", unit="s",
                                  min_length=1, max_length=MAX_SAMPLES)
    travel_m: list[Annotated[float, Field(ge=0, le=100)]] = quantity(
        description="Travel from the locked start at each time", unit="m", min_length=1, max_length=MAX_SAMPLES)

    _lengths = field_validator("travel_m")(_same_length)


class AccelerationSeries(RequestModel):
    """Cradle acceleration along the rail against time since release (accelerometer), before the rail end."""

    time_s: list[Time] = quantity(description="Times since release, strictly increasing", unit="s",
                                  min_length=1, max_length=MAX_SAMPLES)
    acceleration_m_s2: list[Annotated[float, Field(ge=-1e4, le=1e4)]] = quantity(
        description="Acceleration along the rail at each time", unit="m/s²", min_length=1, max_length=MAX_SAMPLES)

    _lengths = field_validator("acceleration_m_s2")(_same_length)


class CalibrationShot(RequestModel):
    """One test launch with a dummy mass, and what was measured."""

    uav_mass_kg: float = quantity(description="Dummy mass (the cradle's is added)", unit="kg", gt=0, le=5000)
    roller_displacement_m: float = quantity(description="Rear-roller setting back from home", unit="m", ge=0, le=100)
    temperature_c: float | None = quantity(None, description="Cord temperature; scales the catalogue force by "
                                                             "the cord's temperature coefficient where known",
                                           unit="°C", ge=-60, le=60)
    exit_speed_m_s: float | None = quantity(None, description="Measured speed at the rail end (chronograph, radar)",
                                            unit="m/s", gt=0, le=200)
    travel: TravelSeries | None = None
    acceleration: AccelerationSeries | None = None


class MeasurementNoise(RequestModel):
    """Standard deviation of each kind of measurement. Omitted: estimated from the residuals (possible for one
    kind only; combining kinds needs each one's)."""

    # The weights are 1/σ²: a floor far below any instrument's resolution keeps them finite.
    exit_speed_m_s: float | None = quantity(None, description="Of an exit speed", unit="m/s", ge=1e-6, le=100)
    travel_m: float | None = quantity(None, description="Of a travel sample", unit="m", ge=1e-6, le=100)
    acceleration_m_s2: float | None = quantity(None, description="Of an acceleration sample", unit="m/s²",
                                               ge=1e-6, le=1e4)


class CalibrationRequest(RequestModel):
    model_config = ConfigDict(json_schema_extra={"examples": [CALIBRATION_EXAMPLE]})

    name: str | None = Field(None, max_length=200, description="A label for the calibration")
    launcher: CalibrationLauncher
    cradle: Cradle = Field(description="The cradle; its friction_coefficient is the value held when friction is "
                                       "not estimated (and the fit's start when it is)")
    air_density_kg_m3: float = quantity(1.225, description="Air density during the shots", unit="kg/m³", ge=0, le=2)
    drag_area_m2: float = quantity(0.0, description="Drag area C_D·S of cradle and dummy, held when not estimated "
                                                    "(the fit's start when it is)", unit="m²", ge=0, le=10)
    shots: list[CalibrationShot] = Field(min_length=1, max_length=MAX_SHOTS, description="The test launches")
    estimate: list[EstimateName] = Field(["friction_coefficient", "force_factor"], min_length=1, max_length=3,
                                         description="What to estimate; the answer's correlation matrix follows "
                                                     "this order")
    noise: MeasurementNoise = Field(default_factory=MeasurementNoise)

    @field_validator("shots")
    @classmethod
    def _samples_within_limit(cls, shots: list[CalibrationShot]) -> list[CalibrationShot]:
        total = sum(len(series.time_s) for shot in shots for series in (shot.travel, shot.acceleration) if series)
        if total > MAX_TOTAL_SAMPLES:
            raise ValueError(f"hold {total} time-series samples in all, more than {MAX_TOTAL_SAMPLES}: thin the series")
        return shots

    @field_validator("estimate")
    @classmethod
    def _each_once(cls, value: list[str]) -> list[str]:
        if len(set(value)) != len(value):
            raise ValueError("names a parameter more than once")
        return value


class ParameterValue(ResponseModel):
    value: float = Field(description="Fitted (or held) value: friction_coefficient [-], force_factor [-] "
                                     "(1 = the catalogue force), drag_area_m2 [m²]")
    standard_error: float | None = Field(description="From the Jacobian at the optimum; null where the shots do "
                                                     "not determine it")
    estimated: bool = Field(description="False for a drag area the shots cannot tell apart (held)")


class ShotFit(ResponseModel):
    predicted_exit_speed_m_s: float = quantity(description="The model's exit speed at the fitted values",
                                               unit="m/s")
    residual_m_s: float | None = quantity(description="Measured − predicted exit speed; null where none was "
                                                      "measured", unit="m/s")
    launch_time_s: float = quantity(description="The model's time to the rail end", unit="s")
    travel_residuals_m: list[float] | None = quantity(None, description="Measured − predicted travel", unit="m")
    acceleration_residuals_m_s2: list[float] | None = quantity(None, description="Measured − predicted "
                                                                                "acceleration", unit="m/s²")


class CalibrationLinks(ResponseModel):
    self: str
    plot: str


class CalibrationResponse(StoredResource):
    kind: Literal["calibration"] = "calibration"
    name: str | None
    success: bool = Field(description="IPOPT converged")
    return_status: str = Field(description="IPOPT's return status")
    identifiable: bool = Field(description="The shots determine every estimated parameter")
    message: str
    suggestions: list[str] = Field(description="When not identifiable: extra shots that would separate the "
                                               "parameters, checked on the model")
    cord_id: str = Field(description="The catalogue id of the cord, or 'inline'")
    parameters: dict[str, ParameterValue] = Field(description="By the names of `estimate`")
    correlation: list[list[float | None]] = Field(description="Correlation of the estimates, in the order of "
                                                              "`estimate`; null where undetermined")
    shots: list[ShotFit]
    condition_number: float | None = Field(description="Of the Jacobian with unit columns; null when singular")
    degrees_of_freedom: int = Field(description="Measured values − estimated parameters")
    residual_standard_deviation: float | None = Field(description="Of the weighted residuals (≈ 1 when the "
                                                                  "stated noise is right)")
    request: dict[str, Any] = Field(description="The request as understood, defaults filled")
    links: CalibrationLinks


#: ``calibration_id`` on simulation and design requests.
CALIBRATION_ID_FIELD = dict(
    default=None, max_length=36,
    description="A stored calibration (POST /api/v1/calibrations): its fitted friction coefficient and cord force "
                "factor replace cradle.friction_coefficient and the derating for its cord; the answer's warnings "
                "say so, and a design is checked at the fitted values ± 2 standard errors (calibration_check)")


class CheckedCorner(ResponseModel):
    friction_coefficient: float = quantity(description="μ at this corner", unit="-")
    force_factor: float = quantity(description="k at this corner", unit="-")
    launches: bool
    exit_speed_m_s: float | None = quantity(description="Speed at the rail end", unit="m/s")
    peak_acceleration_g: float | None = quantity(description="Peak acceleration", unit="g")
    meets_speed: bool
    meets_acceleration: bool
    message: str | None = Field(description="Why the launch fails, where it does")


class CalibrationCheck(ResponseModel):
    """The best design launched at every corner of the calibration's fitted μ and k ± 2 standard errors."""

    standard_errors: float = Field(description="How many standard errors either side were checked")
    meets_requirements: bool = Field(description="The speed and acceleration limits hold at every corner")
    corners: list[CheckedCorner]
    message: str
