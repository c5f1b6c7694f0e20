"""HTML report of a stored trade study: ``/trade-studies/{id}`` (the stored answer, shaped for people)."""

from __future__ import annotations

from fastapi import APIRouter, Request, Response
from fastapi.responses import HTMLResponse

from app.api.deps import SessionDep
from app.core.errors import Problem
from app.services import trade_studies
from app.web.routes import templates

router = APIRouter(include_in_schema=False)


@router.get("/trade-studies/{study_id}", response_class=HTMLResponse)
def trade_study_report(study_id: str, request: Request, session: SessionDep) -> Response:
    try:
        study = trade_studies.get(session, study_id)
    except Problem as exc:
        return templates.TemplateResponse(request, "error.html", {"problem": exc}, status_code=exc.status)
    computed = {(c["concept"], c["requirement"]) for c in study["computed_scores"]}
    return templates.TemplateResponse(request, "trade_study.html", {"study": study, "computed": computed})
