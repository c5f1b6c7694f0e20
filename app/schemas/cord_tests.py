"""POST/GET /api/v1/cord-tests: a tensile test of a cord specimen becomes a measured catalogue entry."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import Field

from app.schemas.base import RequestModel, ResponseModel, StoredResource, quantity
from app.schemas.cords import SLUG_PATTERN, CordEntry

#: Most samples one test may hold.
MAX_SAMPLES = 100_000


class TestedCord(RequestModel):
    """The cord type the specimen was cut from: the catalogue entry's id, name and diameter."""

    id: str = Field(pattern=SLUG_PATTERN, max_length=64, description="Catalogue id of the entry the test makes "
                                                                     "(a second test of the same id at another "
                                                                     "temperature gives its temperature coefficient)")
    name: str = Field(min_length=1, max_length=200, description="Human-readable name")
    diameter_mm: float = quantity(description="Nominal diameter", unit="mm", gt=0, le=200)
    manufacturer: str = Field("", max_length=200, description="Maker")


class Specimen(RequestModel):
    """The specimen as tested."""

    gauge_length_m: float = quantity(description="Un-stretched length between the grips (strain = extension / "
                                                 "this)", unit="m", gt=0, le=100)
    temperature_c: float = quantity(description="Temperature of the test", unit="°C", ge=-60, le=80)
    mass_kg: float | None = quantity(None, description="Mass of the specimen (with length_m: the mass per metre)",
                                     unit="kg", gt=0, le=1000)
    length_m: float | None = quantity(None, description="Un-stretched length of the weighed specimen", unit="m",
                                      gt=0, le=1000)


class Sample(RequestModel):
    """One reading. Give strain or extension_m; cycle and direction are inferred when left out."""

    strain: float | None = quantity(None, description="Elongation / gauge length", unit="-", le=10)
    extension_m: float | None = quantity(None, description="Elongation of the gauge length", unit="m", le=1000)
    force_n: float = quantity(description="Force on the specimen (never negative)", unit="N", le=1e6)
    cycle: int | None = quantity(None, description="Cycle number, from 1", unit="-", ge=1, le=1_000_000)
    direction: Literal["load", "unload"] | None = Field(None, description="load or unload")


class CordTestRequest(RequestModel):
    cord: TestedCord
    specimen: Specimen
    samples: list[Sample] | None = Field(None, min_length=1, max_length=MAX_SAMPLES,
                                         description="The readings, in test order (JSON; a CSV upload has them "
                                                     "in its file)")
    discard_first_cycle: bool = Field(True, description="Leave out cycle 1 (the Mullins cycle: a new specimen's "
                                                        "first stretch is stiffer than every later one)")


class CordTestFit(ResponseModel):
    cycles_used: list[int] = Field(description="The cycles fitted (the first is left out unless kept)")
    loading_rms_n: float = quantity(description="RMS residual of the loading fit", unit="N")
    unloading_rms_n: float = quantity(description="RMS residual of the unloading fit", unit="N")
    hysteresis_loss: float = quantity(description="(loading work − unloading work) / loading work over the "
                                                  "tested range", unit="-")
    cycle_scatter_n: float | None = quantity(description="RMS over the knots of the cycle-to-cycle standard "
                                                         "deviation of each cycle's own fit (larger branch); null "
                                                         "with one cycle", unit="N")


class CordTestResponse(StoredResource):
    kind: Literal["cord_test"] = "cord_test"
    cord_id: str
    cord: CordEntry = Field(description="The catalogue entry, exactly as GET /api/v1/cords/{id} shows it")
    fit: CordTestFit
    temperature_fit: dict[str, Any] | None = Field(
        None, description="With tests of this cord at two or more temperatures: the coefficient and its fit")
    request: dict[str, Any] = Field(description="The test as given (metadata and samples)")
    links: dict[str, str]
