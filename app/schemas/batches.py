"""POST/GET /api/v1/batches: many design cases, run in the background."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import ConfigDict, Field

from app.schemas.base import RequestModel, ResponseModel, StoredResource, quantity
from app.schemas.designs import DesignRequest, DesignStatus
from app.schemas.examples import DESIGN_EXAMPLE
from app.schemas.problem import ProblemDocument

BatchStatus = Literal["queued", "running", "succeeded", "failed", "partial", "cancelled"]
ItemStatus = Literal["queued", "running", "succeeded", "failed", "cancelled"]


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
    design_status: DesignStatus | Literal["deleted"] | None = Field(
        description="The design case's status; deleted: the case was deleted after this item made it (design_id "
                    "names it still, but it is gone from every read)")
    error: ProblemDocument | None = Field(description="Problem document when the case failed")
    attempts: int = Field(description="Runs a solver worker started on this case (a server that stopped while the "
                                      "case waited does not count); at most CATAPULT_BATCH_MAX_ATTEMPTS")


class BatchLinks(ResponseModel):
    self: str
    results: str = Field(description="Every case's inputs and key outputs, as JSON or CSV")
    designs: str = Field(description="The batch's stored design cases")
    cancel: str = Field(description="POST: the cases not yet started are cancelled")


class BatchProgress(ResponseModel):
    status: BatchStatus = Field(description="queued: none started; running; succeeded: all succeeded; failed: "
                                            "all failed; partial: finished, some failed; cancelled: finished "
                                            "after a cancel")
    done: int = Field(description="Items finished (succeeded, failed or cancelled)")
    total: int
    succeeded: int
    failed: int
    cancelled: int = Field(0, description="Items cancelled before they started")
    eta_s: float | None = quantity(None, description="Estimated time until every item is finished, from the rate "
                                                     "so far; null before the first finishes and once done",
                                   unit="s")


class BatchSummary(BatchProgress, StoredResource):
    kind: Literal["batch"] = "batch"
    name: str | None
    links: BatchLinks


class BatchResponse(BatchSummary):
    items: list[BatchItem]


class BatchPage(ResponseModel):
    items: list[BatchSummary] = Field(description="Newest first")
    total: int
    limit: int
    offset: int
    next: str | None = Field(description="URL of the next page, null on the last")


class ResultTable(ResponseModel):
    """One row per case; each row maps column name (units in the name) to value, null where there is none."""

    columns: list[str] = Field(description="Every column, in order")
    rows: list[dict[str, Any]]


class BatchResults(ResultTable):
    batch_id: str
    name: str | None
