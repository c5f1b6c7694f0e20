"""HTML pages: ``/`` (stored cases), ``/designs/new`` (form), ``/designs/{id}`` (report) and its cord plot.

Thin: the stored cases come from :mod:`app.services.designs`, the form is
validated by :class:`~app.schemas.designs.DesignRequest` and solved by the same
service functions as ``POST /api/v1/designs``; shaping for display is in
:mod:`app.web.views` and :mod:`app.web.forms`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from catalog.loader import Catalog
from fastapi import APIRouter, Depends, Query, Request, Response
from fastapi.responses import FileResponse, HTMLResponse, RedirectResponse
from fastapi.templating import Jinja2Templates
from pydantic import ValidationError

from app.api.access import KEY_COOKIE
from app.api.deps import BaseCatalogDep, CatalogDep, DrawnPlotsDep, LoopReaderDep, PoolDep, SessionDep, SettingsDep
from app.api.routes import design_plots
from app.core.errors import Problem, launch_problem, validation_problem
from app.schemas.designs import DesignRequest
from app.services import designs
from app.services.cords import catalog_for
from app.web import csrf, forms, views
from solver.domain import G, LaunchError

HERE = Path(__file__).parent
STATIC = HERE / "static"
templates = Jinja2Templates(directory=HERE / "templates")
templates.env.filters.update(views.FILTERS)
templates.env.globals.update(views.CONTEXT, G=G)


def compile_templates() -> None:
    """Compile every page's template now (about 0.1 s in all) rather than on the page's first view."""
    for name in templates.env.list_templates(filter_func=lambda name: name.endswith(".html")):
        templates.env.get_template(name)


router = APIRouter(include_in_schema=False, dependencies=[Depends(csrf.protect)])
PAGE_SIZE = 20


def report_url(design_id: str) -> str:
    return f"/designs/{design_id}"


@router.get("/", response_class=HTMLResponse)
def list_page(request: Request, session: SessionDep, limit: int = Query(PAGE_SIZE, ge=1, le=designs.MAX_PAGE),
              offset: int = Query(0, ge=0, le=designs.MAX_OFFSET)) -> Response:
    return templates.TemplateResponse(request, "list.html", {"page": designs.list_cases(session, limit, offset)})


@router.get("/designs/new", response_class=HTMLResponse)
def new_design(request: Request, session: SessionDep, base: BaseCatalogDep) -> Response:
    return _form(request, catalog_for(session, base), forms.initial_values())


@router.post("/designs/new", response_class=HTMLResponse)
async def submit_design(request: Request, session: SessionDep, catalog: CatalogDep, pool: PoolDep,
                        settings: SettingsDep) -> Response:
    values = forms.submitted_values(await request.form())
    try:
        body = DesignRequest.model_validate(forms.request_body(values))
        stored = await designs.create_case(session, body, catalog, pool, settings)
    except ValidationError as exc:
        return _form(request, catalog, values, validation_problem(list(exc.errors())))
    except LaunchError as exc:
        return _form(request, catalog, values, launch_problem(exc.reason, exc.message, exc.details))
    except Problem as exc:
        return _form(request, catalog, values, exc)
    return RedirectResponse(report_url(stored["id"]), status_code=303)


def _form(request: Request, catalog: Catalog, values: dict[str, Any], problem: Problem | None = None) -> Response:
    errors = forms.errors_by_field(problem.errors or []) if problem else {}
    context = {"values": values, "errors": errors, "problem": problem, "groups": forms.GROUPS,
               "cords": [catalog.get(cord_id) for cord_id in catalog.ids], "csrf_token": csrf.token(request)}
    return templates.TemplateResponse(request, "form.html", context, status_code=problem.status if problem else 200)


@router.get("/designs/{design_id}", response_class=HTMLResponse)
def report(design_id: str, request: Request, session: SessionDep, base: BaseCatalogDep) -> Response:
    try:
        case = designs.get_case(session, design_id).response
    except Problem as exc:
        return templates.TemplateResponse(request, "error.html", {"problem": exc}, status_code=exc.status)
    context = {"case": case, "cord": views.case_cord(catalog_for(session, base), case),
               "inputs": views.input_rows(case["request"]), "setting_chart": _setting_chart(request, design_id)}
    if case.get("performance"):
        context["energy"] = views.energy_rows(case["performance"]["energy"])
    return templates.TemplateResponse(request, "report.html", context)


@router.get("/designs/{design_id}/cord.svg")
async def cord_plot(design_id: str, session: SessionDep, base: BaseCatalogDep, reader: LoopReaderDep,
                    plots: DrawnPlotsDep) -> Response:
    """Force against elongation of the chosen cord, with the working window and the operating span: the API's
    ``/api/v1/designs/{id}/cord.svg``, beside the report page."""
    return await design_plots.get_cord_plot(design_id, session, base, reader, plots)


@router.get("/login", response_class=HTMLResponse)
def login_page(request: Request) -> Response:
    return templates.TemplateResponse(request, "login.html", {"csrf_token": csrf.token(request)})


@router.post("/login", response_class=HTMLResponse)
async def login(request: Request) -> Response:
    """Keep a valid key in an HttpOnly cookie, so the pages can be used from a browser on a server with keys."""
    presented = str((await request.form()).get("key", "")).strip()
    principal = await request.app.state.access.principal_of_now(presented) if presented else None
    if principal is None:
        problem = Problem(401, "that is not a valid API key (unknown, revoked or mistyped)", slug="unauthorized")
        return templates.TemplateResponse(request, "login.html", {"csrf_token": csrf.token(request),
                                                                  "problem": problem}, status_code=401)
    response = RedirectResponse("/", status_code=303)
    response.set_cookie(KEY_COOKIE, presented, httponly=True, samesite="strict", secure=request.url.scheme == "https",
                        max_age=30 * 86_400)
    return response


@router.get("/static/{name}")
def static_file(name: str) -> Response:
    path = STATIC / name
    if name not in {p.name for p in STATIC.iterdir()} or not path.is_file():
        raise Problem(404, f"no static file {name!r}", slug="not-found")
    return FileResponse(path)


def _setting_chart(request: Request, design_id: str) -> dict[str, Any] | None:
    """The field tools' setting-chart endpoints for this design (``svg`` and the other ``links``), where this server
    has them (read from its OpenAPI paths): they are optional, so the report shows a chart only when they exist."""
    prefix = "/api/v1/designs/{design_id}/setting"
    paths = [path.replace("{design_id}", design_id) for path, operations in request.app.openapi()["paths"].items()
             if path.startswith(prefix) and "get" in operations]
    if not paths:
        return None
    svg = next((path for path in paths if path.endswith(".svg")), None)
    return {"svg": svg, "links": [path for path in paths if path != svg]}
