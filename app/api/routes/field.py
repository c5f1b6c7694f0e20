"""Field tools of stored designs (setting chart, sensitivities, engine-out) and robust sizing."""

from __future__ import annotations

from typing import Annotated, Any, Literal
from urllib.parse import urlencode

from fastapi import APIRouter, Depends, Query, Request, Response
from pydantic import Field
from starlette.concurrency import run_in_threadpool

from app.api.deps import BaseCatalogDep, CatalogDep, LoopReaderDep, PoolDep, SessionDep, SettingsDep
from app.core.db import LoopReader
from app.core.errors import PROBLEM_MEDIA_TYPE, Problem
from app.core.openapi import CSV_MEDIA_TYPE, SVG_MEDIA_TYPE, CSVResponse, text_response
from app.core.strict_json import StrictJSONRoute
from app.models import DesignCase
from app.schemas.field import EngineOutCheck, SensitivityReport, SettingChart
from app.schemas.inputs import MIN_UAV_MASS_KG
from app.schemas.problem import ProblemDocument, problem_responses
from app.schemas.robust import RobustDesignRequest, RobustDesignResponse
from app.services import designs, field, jobs
from app.services.cords import catalog_now
from app.services.solver_pool import SolverPool
from solver.limits import MAX_CHART_CELLS as MAX_CELLS, TEMPERATURE_RANGE_C

router = APIRouter(prefix="/designs", tags=["field tools"], route_class=StrictJSONRoute)

MAX_MASS_STEPS = 50
MAX_TEMPERATURES = 10
assert MAX_MASS_STEPS * MAX_TEMPERATURES <= MAX_CELLS

#: 409: the case is infeasible (no cords), or its cord has left the catalogue.
NO_DESIGN = {409: {"model": ProblemDocument, "content": {PROBLEM_MEDIA_TYPE: {}},
                   "description": "The design case has no design (infeasible), or its cord is no longer in the "
                                  "catalogue"}}
TOOL_RESPONSES = {**problem_responses(404, 422, 503, 504), **NO_DESIGN}

T_MIN_C, T_MAX_C = TEMPERATURE_RANGE_C
MassQuery = Annotated[float | None, Query(ge=MIN_UAV_MASS_KG, le=5000,
                                          description="UAV mass; omitted = the design's [kg]")]
TemperatureQuery = Annotated[float | None, Query(ge=T_MIN_C, le=T_MAX_C,
                                                 description="Cord temperature; omitted = the design's [°C]")]


def chart_query(
        uav_mass_min_kg: Annotated[float | None, Query(ge=MIN_UAV_MASS_KG, le=5000,
                                                       description="Lightest UAV mass charted; omitted = the "
                                                                   "design's mass − 20 % [kg]")] = None,
        uav_mass_max_kg: Annotated[float | None, Query(ge=MIN_UAV_MASS_KG, le=5000,
                                                       description="Heaviest UAV mass charted; omitted = the "
                                                                   "design's mass + 20 % [kg]")] = None,
        mass_steps: Annotated[int, Query(ge=1, le=MAX_MASS_STEPS, description="Masses from min to max, evenly "
                                         "spaced (odd: the design's own mass is in the middle of the default "
                                         "range) [-]")] = 9,
        temperature_c: Annotated[list[Annotated[float, Field(ge=T_MIN_C, le=T_MAX_C)]] | None, Query(
            max_length=MAX_TEMPERATURES, description="Cord temperatures, one line each (repeat the parameter); "
                                                     "omitted = the design's [°C]")] = None,
) -> dict[str, Any]:
    return {"mass_min_kg": uav_mass_min_kg, "mass_max_kg": uav_mass_max_kg, "steps": mass_steps,
            "temperatures_c": temperature_c}


ChartQuery = Annotated[dict[str, Any], Depends(chart_query)]


#: The request paths of what the tools' query parameters set (:mod:`app.core.solver_fields`) → the parameter.
QUERY_FIELDS = {"uav.mass_kg": "uav_mass_kg", "chart.uav_masses_kg": "uav_mass_min_kg",
                "environment.temperature_c": "temperature_c", "chart.temperatures_c": "temperature_c"}


def _in_query(problem: Problem) -> Problem:
    """A solver input error of a tool names the query parameter that set the value, not a body the GET has none
    of."""
    for error in problem.errors or []:
        parameter = QUERY_FIELDS.get(error.get("field", ""))
        if parameter:
            error["location"], error["field"] = ["query", parameter], parameter
    return problem


async def _result(session, reader: LoopReader | None, base, pool: SolverPool, timeout_s: float, case: DesignCase,
                  kind: str, params: dict[str, Any], job, *args) -> dict[str, Any]:
    """The tool's stored result for the case at ``params``; else ``job(design, *args)`` in the pool, stored. Only a
    result to compute needs the design rebuilt with its cord from the catalogue."""
    stored = await field.stored_now(session, case.id, kind, params, reader)
    if stored is not None:
        return stored
    if case.response.get("design") is None:
        raise field.no_design(case)
    design = field.field_design(case, await catalog_now(session, base, reader))
    try:
        return await field.compute_and_store(session, pool, timeout_s, case.id, kind, params, job, design, *args)
    except Problem as problem:
        raise _in_query(problem) from None


async def _chart(design_id: str, query: dict[str, Any], session, reader: LoopReader | None, base, pool: SolverPool,
                 timeout_s: float, kind: str, job) -> tuple[DesignCase, dict[str, Any]]:
    case = await designs.case_now(session, design_id, reader)
    grid = field.chart_grid(case, query["mass_min_kg"], query["mass_max_kg"], query["steps"],
                            query["temperatures_c"])
    return case, await _result(session, reader, base, pool, timeout_s, case, kind, grid.params(), job,
                               grid.uav_masses_kg, grid.temperatures_c)


async def _point_tool(design_id: str, uav_mass_kg: float | None, temperature_c: float | None, session,
                      reader: LoopReader | None, base, pool: SolverPool, timeout_s: float, kind: str,
                      job) -> dict[str, Any]:
    """A one-launch tool: the block stored with the design where it is the design's own point and complete, else
    the tool's stored result, else computed (and stored)."""
    case = await designs.case_now(session, design_id, reader)
    params = field.point_params(case, uav_mass_kg, temperature_c)
    block = field.design_block(case, kind, params)
    if block is not None:
        return block
    return await _result(session, reader, base, pool, timeout_s, case, kind, params, job, params["uav_mass_kg"],
                         params["temperature_c"])


@router.post("/robust", status_code=201, response_model=RobustDesignResponse,
             responses=problem_responses(413, 422, 503, 504),
             summary="Size one catapult for every scenario of a set (stored; Location names the case)",
             description="One cord type, count and length for every UAV mass × temperature (× thrust lost) of "
                         "`scenarios`, with the gentlest roller setting for each, optimising the worst scenario. "
                         "Every scenario's setting is re-simulated before it is answered. An impossible set is an "
                         "answer: 201 with `status: infeasible` and `impossible_scenarios` naming the culprits.")
async def create_robust_design(body: RobustDesignRequest, response: Response, session: SessionDep,
                               catalog: CatalogDep, pool: PoolDep, settings: SettingsDep) -> dict[str, Any]:
    prepared = field.prepare_robust(body, catalog, settings.solver_time_limit_s)
    solved = await designs.run_job(pool, jobs.run_robust, prepared.problem, timeout_s=settings.solver_deadline_s)
    stored = await run_in_threadpool(designs.store, session, field.new_robust_case(prepared.request, solved))
    response.headers["Location"] = stored["links"]["self"]
    return stored


@router.get("/robust/{robust_id}", response_model=RobustDesignResponse, responses=problem_responses(404),
            summary="One stored robust design case")
def get_robust_design(robust_id: str, session: SessionDep) -> dict[str, Any]:
    return field.get_robust(session, robust_id)


@router.get("/{design_id}/setting-chart", response_model=SettingChart, responses={
    **TOOL_RESPONSES, 200: text_response(CSV_MEDIA_TYPE, "JSON, or CSV with ?format=csv")},
    summary="Rear-roller setting for each UAV mass × temperature (the design's cords fixed)",
    description="For each mass and temperature: the gentlest roller setting reaching the required speed, with "
                "the exit speed, peak g and elongations it gives, or the limit (window, acceleration, roller "
                "travel, speed) that makes the case impossible and by how much. Stored: the same query reads "
                "back the same chart.")
async def get_setting_chart(design_id: str, request: Request, query: ChartQuery, session: SessionDep,
                            reader: LoopReaderDep, base: BaseCatalogDep, pool: PoolDep, settings: SettingsDep,
                            format: Literal["json", "csv"] = Query("json", description="json or csv")) -> Any:
    case, stored = await _chart(design_id, query, session, reader, base, pool, settings.solver_deadline_s,
                                "setting_chart", jobs.run_setting_chart)
    if format == "csv":
        return _chart_csv(design_id, stored)
    link_query = urlencode([(k, v) for k, v in request.query_params.multi_items() if k != "format"])
    return field.chart_document(case, stored["chart"], link_query)


def _chart_csv(design_id: str, stored: dict[str, Any]) -> CSVResponse:
    return CSVResponse(stored["csv"], headers={
        "Content-Disposition": f'attachment; filename="design-{design_id}-setting-chart.csv"'})


@router.get("/{design_id}/setting-chart.csv", response_class=CSVResponse, responses={
    **TOOL_RESPONSES, 200: text_response(CSV_MEDIA_TYPE, "One row per mass × temperature, units in the header")},
    summary="The setting chart as CSV (the same as setting-chart?format=csv)")
async def get_setting_chart_csv(design_id: str, query: ChartQuery, session: SessionDep, reader: LoopReaderDep,
                                base: BaseCatalogDep, pool: PoolDep, settings: SettingsDep) -> CSVResponse:
    _, stored = await _chart(design_id, query, session, reader, base, pool, settings.solver_deadline_s,
                             "setting_chart", jobs.run_setting_chart)
    return _chart_csv(design_id, stored)


@router.get("/{design_id}/setting-chart.svg", response_class=Response, responses={
    **TOOL_RESPONSES, 200: text_response(SVG_MEDIA_TYPE, "SVG")},
    summary="The setting chart to print: roller setting against mass, a line per temperature, impossible "
            "cases shaded", description="A5 landscape; the same query parameters as the JSON chart.")
async def get_setting_chart_svg(design_id: str, query: ChartQuery, session: SessionDep, reader: LoopReaderDep,
                                base: BaseCatalogDep, pool: PoolDep, settings: SettingsDep) -> Response:
    _, stored = await _chart(design_id, query, session, reader, base, pool, settings.solver_deadline_s,
                             "setting_chart_svg", jobs.run_setting_chart_svg)
    return Response(stored["svg"], media_type=SVG_MEDIA_TYPE)


def _add_point_tool(path: str, kind: str, job, response_model, summary: str, description: str) -> None:
    """GET /designs/{id}/<path>[?uav_mass_kg=&temperature_c=]: a tool of one launch (see :func:`_point_tool`)."""

    async def tool(design_id: str, session: SessionDep, reader: LoopReaderDep, base: BaseCatalogDep, pool: PoolDep,
                   settings: SettingsDep, uav_mass_kg: MassQuery = None,
                   temperature_c: TemperatureQuery = None) -> dict[str, Any]:
        return await _point_tool(design_id, uav_mass_kg, temperature_c, session, reader, base, pool,
                                 settings.solver_deadline_s, kind, job)

    router.add_api_route(f"/{{design_id}}/{path}", tool, methods=["GET"], response_model=response_model,
                         responses=TOOL_RESPONSES, summary=summary, description=description, name=f"get_{kind}")


_add_point_tool(
    "sensitivities", "sensitivities", jobs.run_sensitivities, SensitivityReport,
    summary="Derivatives of exit speed and peak g with respect to each physical input",
    description="By CasADi automatic differentiation of the simulator's own launch, at the design's roller setting: "
                "per unit of each input (mass, angle, friction, thrust, drag, cord stiffness, roller setting, "
                "temperature where the cord's coefficient is known) and relative (elasticities). The same block is "
                "in every new design response as `sensitivities`.")
_add_point_tool(
    "engine-out", "engine_out", jobs.run_engine_out, EngineOutCheck,
    summary="The design launched with zero thrust: exit speed, flagged below stall",
    description="The design's roller setting with the engine dead at launch, and the gentlest setting that would "
                "still reach the required speed without thrust (where one exists). Every new design response "
                "carries the same block as `engine_out`, without that setting (`setting_for_required_speed` "
                "null): the first GET here searches it, and stores the whole check.")
