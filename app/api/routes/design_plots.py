"""A stored design's plots beside its JSON: the cord's force–elongation curve and the Pareto front."""

from __future__ import annotations

import json

from fastapi import APIRouter, Response
from starlette.concurrency import run_in_threadpool

from app.api.deps import BaseCatalogDep, DrawnPlotsDep, LoopReaderDep, PoolDep, SessionDep, SettingsDep
from app.core.errors import Problem
from app.schemas.problem import problem_responses
from app.services import designs, field, jobs
from app.services.cords import catalog_now
from app.web import views

router = APIRouter(prefix="/designs", tags=["designs"])

SVG_RESPONSE = {**problem_responses(404), 200: {"content": {"image/svg+xml": {}}, "description": "SVG"}}
#: A plot drawn by a solver worker on first read: the pool's answers too (full, past the deadline).
DRAWN_SVG_RESPONSE = {**SVG_RESPONSE, **problem_responses(503, 504)}


@router.get("/{design_id}/cord.svg", response_class=Response, responses=SVG_RESPONSE,
            summary="Force against elongation of the chosen cord, with the working window and the operating span")
async def get_cord_plot(design_id: str, session: SessionDep, base: BaseCatalogDep, reader: LoopReaderDep,
                        plots: DrawnPlotsDep) -> Response:
    # The case and the catalogue are read on the loop (on an SQLite file) and a plot drawn before comes from
    # memory: no thread. Only a first read draws, in a thread (matplotlib, 0.1-0.4 s).
    case = json.loads(await designs.served_case_now(session, design_id, reader))
    key, draw = views.case_cord_drawing(await catalog_now(session, base, reader), case)
    svg = plots.kept(key)
    if svg is None:
        svg = await run_in_threadpool(plots.get_or_draw, key, draw)
    return Response(svg, media_type="image/svg+xml")


@router.get("/{design_id}/pareto.svg", response_class=Response, responses=DRAWN_SVG_RESPONSE,
            summary="The Pareto front (search.objective pareto): peak acceleration against stored energy")
async def get_pareto_plot(design_id: str, session: SessionDep, reader: LoopReaderDep, pool: PoolDep,
                          settings: SettingsDep) -> Response:
    svg = await field.stored_plot(session, reader, pool, settings.solver_deadline_s, design_id, "pareto_svg",
                                  jobs.run_pareto_svg, _pareto_args)
    return Response(svg, media_type="image/svg+xml")


def _pareto_args(case) -> tuple[list, str]:
    """The Pareto plot's members and title; 404 for a case without a front."""
    members = case.response.get("pareto_front")
    if not members:
        raise Problem(404, f"design case {case.id} has no Pareto front (it was not asked with search.objective "
                           "pareto, or no design meets the requirements)", slug="no-pareto-front",
                      title="No Pareto front")
    return members, case.name or f"design {case.id[:8]}"
