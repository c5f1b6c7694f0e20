"""POST/GET /api/v1/sweeps: a base design request varied over a grid of axes."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import ConfigDict, Field

from app.schemas.base import RequestModel, ResponseModel, StoredResource
from app.schemas.batches import BatchProgress, ResultTable
from app.schemas.designs import DesignRequest
from app.schemas.examples import DESIGN_EXAMPLE


class SweepAxis(RequestModel):
    """One field of the design request and the values it takes: ``values``, or ``start`` … ``stop`` by ``step``."""

    path: str = Field(min_length=1, max_length=200, description="Dotted field path in the design request, e.g. "
                                                                "uav.mass_kg or rail.elevation_deg",
                      examples=["uav.mass_kg"])
    values: list[float | int | bool | str] | None = Field(None, min_length=1, description="The values, in order")
    start: float | None = Field(None, description="First value of a range (in the field's unit)")
    stop: float | None = Field(None, description="Last value of a range, included when a whole number of steps "
                                                 "away")
    step: float | None = Field(None, gt=0, description="Spacing of a range")


class SweepRequest(RequestModel):
    model_config = ConfigDict(json_schema_extra={"examples": [{
        "name": "mass × stall speed",
        "base": {**DESIGN_EXAMPLE, "search": {**DESIGN_EXAMPLE["search"], "alternatives": 0}},
        "axes": [{"path": "uav.mass_kg", "start": 40, "stop": 100, "step": 5},
                 {"path": "uav.stall_speed_m_s", "start": 15, "stop": 26, "step": 1}],
    }]})

    name: str | None = Field(None, max_length=200, description="A label for the sweep")
    base: DesignRequest = Field(description="The design request every point starts from, as POST /api/v1/designs "
                                            "takes it")
    axes: list[SweepAxis] = Field(min_length=1, description="The grid's axes; the points are every combination "
                                                            "(the first axis varying slowest), at most the "
                                                            "service's max_sweep_points")


class ResolvedAxis(ResponseModel):
    path: str
    values: list[Any]


class SweepLinks(ResponseModel):
    self: str
    results: str
    map: str = Field(description="Feasibility map over the first two axes (choose with ?x=&y=)")
    batch: str = Field(description="The batch that runs the points (per-point status, cancel)")
    designs: str


class SweepResponse(BatchProgress, StoredResource):
    kind: Literal["sweep"] = "sweep"
    name: str | None
    axes: list[ResolvedAxis]
    links: SweepLinks


class SweepResults(ResultTable):
    sweep_id: str
    name: str | None
    axes: list[ResolvedAxis]


