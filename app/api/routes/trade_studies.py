"""Launcher-type trade studies: weighted scoring, its robustness, and scores computed from stored designs."""

from __future__ import annotations

from typing import Any, Literal

from fastapi import APIRouter, Query, Response
from fastapi.responses import PlainTextResponse

from app.api.deps import DrawnPlotsDep, SessionDep
from app.core.strict_json import StrictJSONRoute
from app.schemas.problem import problem_responses
from app.schemas.trade_studies import TradeStudyRequest, TradeStudyResponse, TradeStudyTemplate
from app.services import trade_studies
from app.services.trade_study_exports import study_csv, study_svg

router = APIRouter(prefix="/trade-studies", tags=["trade studies"], route_class=StrictJSONRoute)


@router.post("", status_code=201, response_model=TradeStudyResponse, responses=problem_responses(413, 422),
             summary="Score launcher types against weighted requirements (stored; Location names the study)",
             description="Totals (Σ weight × score) best first with each concept's share of the maximum, the "
                         "smallest single-weight change that reverses the first two, the ranking with each "
                         "requirement dropped, and scores computed from stored design cases by the request's "
                         "thresholds. 422 names the field: a score off the scale or missing, a negative weight, a "
                         "duplicate name, an unknown design case.")
def create_trade_study(body: TradeStudyRequest, response: Response, session: SessionDep) -> dict[str, Any]:
    stored = trade_studies.create(session, body)
    response.headers["Location"] = stored["links"]["self"]
    return stored


@router.get("/template", response_model=TradeStudyTemplate,
            summary="The paper's Table 1 requirements and its five launcher categories, scores left blank")
def get_template() -> dict[str, Any]:
    return trade_studies.template()


@router.get("/{study_id}", response_model=TradeStudyResponse, responses={
    **problem_responses(404), 200: {"content": {"text/csv": {}}, "description": "JSON, or CSV with ?format=csv"}},
    summary="One stored trade study")
def get_trade_study(study_id: str, session: SessionDep,
                    format: Literal["json", "csv"] = Query("json", description="json or csv")) -> Any:
    study = trade_studies.get(session, study_id)
    if format == "csv":
        return PlainTextResponse(study_csv(study), media_type="text/csv", headers={
            "Content-Disposition": f'attachment; filename="trade-study-{study_id}.csv"'})
    return study


@router.get("/{study_id}/chart.svg", response_class=Response, responses={
    **problem_responses(404), 200: {"content": {"image/svg+xml": {}}, "description": "SVG"}},
    summary="Weighted totals as bars, stacked by requirement, with the maximum (like the paper's Fig. 1)")
def get_trade_study_chart(study_id: str, session: SessionDep, plots: DrawnPlotsDep) -> Response:
    svg = plots.get_or_draw(("trade-study", study_id), lambda: study_svg(trade_studies.get(session, study_id)))
    return Response(svg, media_type="image/svg+xml")
