"""GET/POST /api/v1/cords: the catalogue. The full rules are the catalogue's (catalog.schema.CordSpec)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import ConfigDict, Field

from app.schemas.base import RequestModel, ResponseModel, quantity
from app.schemas.examples import CORD_EXAMPLE

SLUG_PATTERN = r"^[a-z0-9]+(?:-[a-z0-9]+)*$"
_POINTS = {"min_length": 2, "max_length": 1000}   # as an inline curve (inputs.MAX_CURVE_POINTS)
#: Where a catalogue cord comes from, as every answer that uses one names it.
CordProvenance = Literal["built-in", "user-approved", "user-own", "user-pending"]
Strain = Annotated[float, Field(ge=0, le=10)]
Force = Annotated[float, Field(ge=0, le=1e6)]


class Source(RequestModel):
    status: Literal["published", "second-hand", "derived", "user-supplied"] = Field(
        description="published (maker, standard, paper), second-hand (quoted by others), derived (computed: say how "
                    "in note), user-supplied")
    source: str = Field(min_length=1, max_length=500, description="Publication, datasheet or catalogue entry")
    note: str = Field("", max_length=1000, description="How the figure was derived (required when derived)")


class CordCreate(RequestModel):
    """One cord type: the force of ONE cord against strain, its limits, and (optionally) where each figure comes
    from. Figures given without a source are recorded as user-supplied."""

    model_config = ConfigDict(json_schema_extra={"examples": [CORD_EXAMPLE]})

    id: str = Field(pattern=SLUG_PATTERN, max_length=64, description="Slug: lower-case letters, digits and single "
                                                                     "hyphens, e.g. acme-16")
    name: str = Field(min_length=1, max_length=200, description="Human-readable name")
    manufacturer: str = Field("", max_length=200, description="Maker; empty for entries that describe no product")
    diameter_mm: float = quantity(description="Nominal diameter", unit="mm", gt=0, le=200)
    elongation: list[Strain] = quantity(description="Strains (elongation / un-stretched length), increasing",
                                        unit="-", **_POINTS)
    force_n: list[Force] = quantity(description="Force of one cord at each strain, loading branch, rising",
                                    unit="N", **_POINTS)
    unloading_elongation: list[Strain] | None = quantity(
        None, description="Strains of the unloading branch; omitted = the loading strains", unit="-", **_POINTS)
    unloading_force_n: list[Force] | None = quantity(
        None, description="Force of one cord while relaxing (the launch runs on it), at or below loading", unit="N",
        **_POINTS)
    mass_kg_per_m: float | None = quantity(None, description="Mass of one metre of un-stretched cord", unit="kg/m",
                                           gt=0, le=10)
    min_elongation: float | None = quantity(None, description="Working window floor (default 0.20); inside the data",
                                            unit="-", ge=0, le=1)
    max_elongation: float | None = quantity(None, description="Working window ceiling (default 0.80); inside the "
                                                              "data", unit="-", gt=0, le=1)
    strain_limit: float | None = quantity(None, description="Absolute strain limit (default 1.0)", unit="-",
                                          gt=0, le=1)
    rated_load_n: float | None = quantity(None, description="Working load of one cord", unit="N", gt=0, le=1e6)
    breaking_load_n: float | None = quantity(None, description="Breaking load of one cord", unit="N", gt=0, le=1e6)
    test_load_n: float | None = quantity(None, description="Proof load of one cord at an unstated stretch "
                                                           "(information only)", unit="N", gt=0, le=1e6)
    temperature_coefficient_per_k: float | None = quantity(
        None, description="Relative change of force per kelvin (0.0034 = +3.4 % per 10 K)", unit="1/K",
        ge=-0.05, le=0.05)
    reference_temperature_c: float | None = quantity(None, description="Temperature the curve holds at; required "
                                                                       "with a coefficient", unit="°C",
                                                     gt=-273.15, le=200)
    notes: list[Annotated[str, Field(max_length=1000)]] | None = Field(None, max_length=50, description="Free remarks")
    sources: dict[str, Source] | None = Field(None, description="Where each figure comes from, keyed by field name")


class ForceUncertainty(ResponseModel):
    low_factor: float = quantity(description="Lowest factor on the force the real cord may have", unit="-")
    high_factor: float = quantity(description="Highest factor on the force the real cord may have", unit="-")
    source: str


class CordEntry(ResponseModel):
    """A catalogue cord: the fields of POST /api/v1/cords, every source, and whether it is built in."""

    id: str
    name: str
    manufacturer: str
    diameter_mm: float = quantity(description="Nominal diameter", unit="mm")
    elongation: list[float] = quantity(description="Strains of the loading branch", unit="-")
    force_n: list[float] = quantity(description="Force of one cord, loading branch", unit="N")
    unloading_elongation: list[float] | None = quantity(None, description="Strains of the unloading branch", unit="-")
    unloading_force_n: list[float] | None = quantity(None, description="Force of one cord, unloading branch",
                                                     unit="N")
    mass_kg_per_m: float | None = quantity(None, description="Mass per un-stretched metre", unit="kg/m")
    min_elongation: float = quantity(description="Working window floor", unit="-")
    max_elongation: float = quantity(description="Working window ceiling", unit="-")
    strain_limit: float = quantity(description="Absolute strain limit", unit="-")
    rated_load_n: float | None = quantity(None, description="Working load of one cord", unit="N")
    breaking_load_n: float | None = quantity(None, description="Breaking load of one cord", unit="N")
    test_load_n: float | None = quantity(None, description="Proof load of one cord", unit="N")
    temperature_coefficient_per_k: float | None = quantity(None, description="Relative force change per kelvin",
                                                           unit="1/K")
    reference_temperature_c: float | None = quantity(None, description="Temperature the curve holds at", unit="°C")
    notes: list[str]
    sources: dict[str, dict[str, str]] = Field(description="Per figure: status (published, second-hand, derived, "
                                                           "user-supplied), source, note")
    builtin: bool
    origin: str = Field(description="Where the entry came from (a catalogue file, or added with POST)")
    provenance: CordProvenance = Field(
        "built-in", description="built-in: the service's catalogue; user-approved: added by a user and approved by "
                                "an admin (others' default searches use it); user-own: added by the caller, not "
                                "approved (only the caller sees it); user-pending: another user's, awaiting approval "
                                "(admins only)")
    created_by: str | None = Field(None, description="For an added cord: key id of whoever added it, or anonymous")
    approved_by: str | None = Field(None, description="For an approved cord: key id of the admin who approved it")
    data_quality: Literal["published", "measured", "estimated"] = Field(
        description="published (maker, standard or paper), measured (fitted to a tensile test, or a user's own "
                    "data), estimated (derived from another cord: searched only with search.allow_estimated_cords)")
    data_quality_source: str = Field(description="Why: the loading curve's source")
    force_uncertainty: ForceUncertainty | None = Field(
        None, description="Estimated cords: factors on the force that bracket the real cord's")


class CordList(ResponseModel):
    items: list[CordEntry]
    total: int
