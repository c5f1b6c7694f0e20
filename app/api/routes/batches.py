from __future__ import annotations

from collections.abc import Callable
from typing import Any, Literal

from fastapi import APIRouter, Query, Request, Response
from fastapi.responses import PlainTextResponse
from starlette.concurrency import run_in_threadpool

from app.api.deps import CatalogDep, DispatcherDep, PoolDep, SessionDep, SettingsDep
from app.core.auth import current_actor
from app.core.openapi import ServedJSON, body_documented_as
from app.core.strict_json import StrictJSONRoute
from app.schemas.batches import BatchPage, BatchRequest, BatchResponse, BatchResults
from app.schemas.problem import problem_responses
from app.services import batches, designs, sweeps

router = APIRouter(prefix="/batches", tags=["batches"], route_class=StrictJSONRoute)

CSV_RESPONSE = {200: {"content": {"text/csv": {}}, "description": "JSON, or CSV with ?format=csv"}}


def csv_download(rows: list[dict[str, Any]], columns: list[str], filename: str) -> PlainTextResponse:
    return PlainTextResponse(sweeps.rows_csv(rows, columns), media_type="text/csv",
                             headers={"Content-Disposition": f'attachment; filename="{filename}"'})


def with_retry_after(document: dict[str, Any], response: Response, settings) -> dict[str, Any]:
    retry = batches.retry_after_s(document, settings.batch_poll_interval_s)
    if retry is not None:
        response.headers["Retry-After"] = str(retry)
    return document


@router.post("", status_code=202, response_model=BatchResponse, responses=problem_responses(413, 422, 503, 504),
             summary="Queue many design cases (202; Location names the batch)",
             description="Every case is validated first (cords resolved too); one bad case refuses the whole batch "
                         "with a 422 listing each bad field as cases.<i>.<field>. At most the service's "
                         "max_batch_cases cases (see the API description).")
async def create_batch(body: body_documented_as(BatchRequest), request: Request, session: SessionDep,
                       catalog: CatalogDep, settings: SettingsDep, dispatcher: DispatcherDep,
                       pool: PoolDep) -> ServedJSON:
    is_json = not isinstance(body, bytes)             # FastAPI hands a body that is not JSON over as its bytes
    return await queue_accepted(batches.accept, (await request.body() if is_json else body, is_json, catalog,
                                                 settings.max_batch_cases, settings.solver_time_limit_s),
                                session, settings, dispatcher, pool)


async def queue_accepted(accept: Callable[..., batches.AcceptedBatch], args: tuple[Any, ...], session, settings,
                         dispatcher, pool) -> ServedJSON:
    """The 202 of a batch or sweep: ``accept(*args, created_by, drivername)`` (validation, preparation, the rows'
    statements) in a worker, in the caller's fair share and never on the reserve, since on the event loop and its
    threads a 200-case batch's 30-70 ms held up every other request; then its rows written, the dispatcher woken."""
    accepted = await pool.run(accept, *args, current_actor(), session.get_bind().url.drivername,
                              timeout_s=settings.solver_deadline_s, reserve=False)
    document = await run_in_threadpool(batches.store_accepted, session, accepted)
    dispatcher.wake()
    return ServedJSON(document, status_code=202, headers={"Location": document["links"]["self"]})


@router.get("", response_model=BatchPage, summary="Batches (sweeps too), newest first, with their progress")
def list_batches(session: SessionDep, limit: int = Query(20, ge=1, le=designs.MAX_PAGE, description="Page size"),
                 offset: int = Query(0, ge=0, le=designs.MAX_OFFSET, description="Batches to skip")) -> dict[str, Any]:
    return batches.list_batches(session, limit, offset)


@router.get("/{batch_id}", response_model=BatchResponse, responses=problem_responses(404),
            summary="Progress of a batch, and per case the design id or the error",
            description="While the batch runs, `Retry-After` says when to ask again (its ETA, at most a minute).")
def get_batch(batch_id: str, response: Response, session: SessionDep, settings: SettingsDep) -> dict[str, Any]:
    return with_retry_after(batches.get(session, batch_id), response, settings)


@router.get("/{batch_id}/results", response_model=BatchResults, responses={**problem_responses(404), **CSV_RESPONSE},
            summary="Every case's inputs and key outputs, one row per case (JSON or CSV)")
def get_batch_results(batch_id: str, session: SessionDep,
                      format: Literal["json", "csv"] = Query("json", description="json or csv")) -> Any:
    table = batches.results(session, batch_id)
    if format == "csv":
        return csv_download(table["rows"], table["columns"], f"batch-{batch_id}-results.csv")
    return table


@router.post("/{batch_id}/cancel", status_code=202, response_model=BatchResponse, responses=problem_responses(404),
             summary="Cancel the cases not yet started (202); running cases finish and keep their answers")
def cancel_batch(batch_id: str, session: SessionDep) -> dict[str, Any]:
    return batches.cancel(session, batch_id)
