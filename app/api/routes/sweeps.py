from __future__ import annotations

from typing import Any, Literal

from fastapi import APIRouter, Query, Response
from starlette.concurrency import run_in_threadpool

from app.api.deps import CatalogDep, DispatcherDep, DrawnPlotsDep, PoolDep, SessionDep, SettingsDep
from app.api.routes.batches import CSV_RESPONSE, csv_download, queue_accepted, with_retry_after
from app.core.errors import Problem
from app.core.openapi import ServedJSON
from app.core.strict_json import StrictJSONRoute
from app.schemas.problem import problem_responses
from app.schemas.sweeps import SweepRequest, SweepResponse, SweepResults
from app.services import sweep_map, sweep_store
from app.services.drawn_plots import DrawnPlots, content_key

router = APIRouter(prefix="/sweeps", tags=["sweeps"], route_class=StrictJSONRoute)


@router.post("", status_code=202, response_model=SweepResponse, responses=problem_responses(413, 422, 503, 504),
             summary="Queue a design-space sweep: a base design request over a grid of axes (202; Location)",
             description="Each axis is a dotted field path of the design request with `values` or `start`, `stop` "
                         "(included) and `step`. Every point is validated first; a bad path, an empty axis or a "
                         "grid over the service's max_sweep_points is a 422 naming the axis. The points run as "
                         "the batch of the same id.")
async def create_sweep(body: SweepRequest, session: SessionDep, catalog: CatalogDep, settings: SettingsDep,
                       dispatcher: DispatcherDep, pool: PoolDep) -> ServedJSON:
    return await queue_accepted(sweep_store.accept, (body, catalog, settings.max_sweep_points,
                                                     settings.solver_time_limit_s), session, settings, dispatcher, pool)


@router.get("/{sweep_id}", response_model=SweepResponse, responses=problem_responses(404),
            summary="Progress of a sweep: done, total, succeeded, failed and the ETA",
            description="While it runs, `Retry-After` says when to ask again.")
def get_sweep(sweep_id: str, response: Response, session: SessionDep, settings: SettingsDep) -> dict[str, Any]:
    return with_retry_after(sweep_store.get(session, sweep_id), response, settings)


@router.get("/{sweep_id}/results", response_model=SweepResults, responses={**problem_responses(404), **CSV_RESPONSE},
            summary="One row per point: the axis values first, then every input and the key outputs")
def get_sweep_results(sweep_id: str, session: SessionDep,
                      format: Literal["json", "csv"] = Query("json", description="json or csv")) -> Any:
    table = sweep_store.results(session, sweep_id)
    if format == "csv":
        return csv_download(table["rows"], table["columns"], f"sweep-{sweep_id}-results.csv")
    return table


@router.get("/{sweep_id}/map.svg", response_class=Response, responses={
    **problem_responses(404, 422), 200: {"content": {"image/svg+xml": {}}, "description": "SVG"}},
    summary="Feasibility map over two axes: objective contours, infeasible regions labelled by what binds")
async def get_sweep_map(sweep_id: str, session: SessionDep, plots: DrawnPlotsDep,
                        x: str | None = Query(None, max_length=200, description="Axis path across (default: the "
                                                                                "first axis)"),
                        y: str | None = Query(None, max_length=200, description="Axis path up (default: the "
                                                                                "second axis)")) -> Response:
    table = await run_in_threadpool(sweep_store.results, session, sweep_id)
    paths = [a["path"] for a in table["axes"]]
    x = x or paths[0]
    y = y or (paths[1] if len(paths) > 1 else None)
    for name, value in (("x", x), ("y", y)):
        if value not in paths or (name == "y" and value == x):
            raise Problem(422, f"{name}={value!r} is not {'another' if value == x else 'an'} axis of this sweep "
                               f"(its axes: {', '.join(paths)})", slug="validation-error",
                          title="The request is not valid",
                          errors=[{"location": ["query", name], "field": name, "type": "invalid_axis",
                                   "reason": f"must be one of the sweep's axes ({', '.join(paths)}), other than x",
                                   "input": value}])
    title = f"{table['name'] or 'sweep ' + sweep_id[:8]}: {len(table['rows'])} points"
    svg = await run_in_threadpool(_map_svg, plots, (table["rows"], table["axes"], x, y, title))
    return Response(svg, media_type="image/svg+xml")


def _map_svg(plots: DrawnPlots, drawing: tuple) -> bytes:
    """The map of ``drawing`` (rows, axes, x, y, title), kept under its content: a sweep's table changes while it
    runs and when one of its cases is deleted."""
    return plots.get_or_draw(("sweep-map", content_key(drawing)), lambda: sweep_map.sweep_map_svg(*drawing))
