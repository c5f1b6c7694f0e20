from __future__ import annotations

from typing import Any, Literal

from fastapi import APIRouter, Query, Response

from app.api.deps import CatalogDep, LoopReaderDep, PoolDep, SessionDep, SettingsDep
from app.core.openapi import CSV_MEDIA_TYPE, SVG_MEDIA_TYPE, CSVResponse, ServedJSON, text_response
from app.core.strict_json import StrictJSONRoute
from app.schemas.designs import DesignPage, DesignRequest, DesignResponse, DesignStatus, Trajectory
from app.schemas.problem import problem_responses
from app.services import designs, exports, field, jobs

router = APIRouter(prefix="/designs", tags=["designs"], route_class=StrictJSONRoute)



@router.post("", status_code=201, response_model=DesignResponse, responses=problem_responses(413, 422, 503, 504),
             summary="Size a catapult (stored; Location names the case)",
             description="Chooses cord, count, roller setting and (unless fixed) cord length. An infeasible "
                         "request is an answer, not an error: 201 with `status: infeasible` and a `diagnosis`.")
async def create_design(body: DesignRequest, session: SessionDep, catalog: CatalogDep,
                        pool: PoolDep, settings: SettingsDep) -> ServedJSON:
    stored = await designs.create_case(session, body, catalog, pool, settings)
    return ServedJSON(stored, status_code=201, headers={"Location": stored["links"]["self"]})


@router.get("", response_model=DesignPage, summary="Stored design cases, newest first")
def list_designs(session: SessionDep, limit: int = Query(20, ge=1, le=designs.MAX_PAGE, description="Page size"),
                 offset: int = Query(0, ge=0, le=designs.MAX_OFFSET, description="Cases to skip"),
                 batch_id: str | None = Query(None, max_length=36, description="Only the cases of this batch or "
                                                                               "sweep"),
                 status: DesignStatus | None = Query(None, description="Only the cases of this status")
                 ) -> Response:
    return Response(designs.served_page(session, limit, offset, batch_id, status), media_type="application/json")


@router.get("/{design_id}", response_model=DesignResponse, responses=problem_responses(404),
            summary="One stored design case")
async def get_design(design_id: str, session: SessionDep, reader: LoopReaderDep) -> Response:
    return Response(await designs.served_case_now(session, design_id, reader), media_type="application/json")


@router.delete("/{design_id}", status_code=204, responses=problem_responses(404), summary="Delete a design case")
def delete_design(design_id: str, session: SessionDep) -> Response:
    designs.delete_case(session, design_id)
    return Response(status_code=204)


def _trajectory_csv(case) -> CSVResponse:
    return CSVResponse(exports.trajectory_csv(designs.trajectory_of(case)), headers={
        "Content-Disposition": f'attachment; filename="design-{case.id}-trajectory.csv"'})


@router.get("/{design_id}/trajectory", response_model=Trajectory, responses={
    **problem_responses(404), 200: text_response(CSV_MEDIA_TYPE, "JSON, or CSV with ?format=csv")},
    summary="Time histories of the best design",
    description="A generated client reads this operation as JSON; for the CSV it calls get_trajectory_csv.")
async def get_trajectory(design_id: str, session: SessionDep, reader: LoopReaderDep,
                         format: Literal["json", "csv"] = Query("json", description="json or csv")) -> Any:
    case = await designs.case_now(session, design_id, reader)
    if format == "csv":
        return _trajectory_csv(case)
    return designs.trajectory_of(case)


@router.get("/{design_id}/trajectory.csv", response_class=CSVResponse, responses={
    **problem_responses(404), 200: text_response(CSV_MEDIA_TYPE, "One row per time step, units in the header")},
    summary="Time histories of the best design as CSV (the same as trajectory?format=csv)")
async def get_trajectory_csv(design_id: str, session: SessionDep, reader: LoopReaderDep) -> CSVResponse:
    return _trajectory_csv(await designs.case_now(session, design_id, reader))


@router.get("/{design_id}/plot.svg", response_class=Response, responses={
    **problem_responses(404, 503, 504), 200: text_response(SVG_MEDIA_TYPE, "SVG")},
    summary="Speed and acceleration against time, with the required speed and the acceleration limit")
async def get_plot(design_id: str, session: SessionDep, reader: LoopReaderDep, pool: PoolDep,
                   settings: SettingsDep) -> Response:
    svg = await field.stored_plot(session, reader, pool, settings.solver_deadline_s, design_id, "plot_svg",
                                  jobs.run_trajectory_svg,
                                  lambda case: (designs.trajectory_of(case), designs.plot_title(case)))
    return Response(svg, media_type=SVG_MEDIA_TYPE)
