"""POST/GET /api/v1/batches: many design cases, run in the background."""

from __future__ import annotations

from typing import Literal

from pydantic import ConfigDict, Field

from app.schemas.base import RequestModel, ResponseModel, StoredResource
from app.schemas.designs import DesignRequest, DesignStatus
from app.schemas.examples import DESIGN_EXAMPLE
from app.schemas.problem import ProblemDocument

BatchStatus = Literal["queued", "running", "succeeded", "failed", "partial"]
ItemStatus = Literal["queued", "running", "succeeded", "failed"]


class BatchRequest(RequestModel):
    model_config = ConfigDict(json_schema_extra={"examples": [{
        "name": "stall speed sweep",
        "cases": [{**DESIGN_EXAMPLE, "name": f"stall {v} m/s", "uav": {**DESIGN_EXAMPLE["uav"], "stall_speed_m_s": v}}
                  for v in (16.0, 18.7, 21.0)],
    }]})

    name: str | None = Field(None, max_length=200, description="A label for the batch")
    cases: list[DesignRequest] = Field(
        min_length=1, description="Design requests, each as POST /api/v1/designs takes it; at most the "
                                  "service's max_batch_cases (see the API description). All are validated "
                                  "before any is accepted")


class BatchItem(ResponseModel):
    position: int = Field(description="Index of the case in the request's `cases`")
    status: ItemStatus
    design_id: str | None = Field(description="The stored design case once succeeded (an infeasible design "
                                              "is a success: it is an answer)")
    design_status: DesignStatus | None
    error: ProblemDocument | None = Field(description="Problem document when the case failed")
    attempts: int


class BatchResponse(StoredResource):
    kind: Literal["batch"] = "batch"
    name: str | None
    status: BatchStatus = Field(description="queued: none started; running; succeeded: all succeeded; failed: "
                                            "all failed; partial: finished, some failed")
    done: int = Field(description="Items finished (succeeded or failed)")
    total: int
    succeeded: int
    failed: int
    items: list[BatchItem]
