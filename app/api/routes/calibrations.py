from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Response
from starlette.concurrency import run_in_threadpool

from app.api.deps import CatalogDep, DrawnPlotsDep, PoolDep, SessionDep, SettingsDep
from app.core.strict_json import StrictJSONRoute
from app.schemas.calibrations import CalibrationRequest, CalibrationResponse
from app.schemas.problem import problem_responses
from app.services import calibrations

router = APIRouter(prefix="/calibrations", tags=["calibrations"], route_class=StrictJSONRoute)


@router.post("", status_code=201, response_model=CalibrationResponse, responses=problem_responses(413, 422, 503, 504),
             summary="Fit friction, cord force factor (and drag area) to test shots (stored)",
             description="Weighted least squares over the shots, each launch simulated by the service's own model. "
                         "Shots that cannot determine the parameters are an answer (`identifiable: false`, with "
                         "the extra shot that would); a shot the model cannot launch, a time series that does not "
                         "increase, or fewer measured values than parameters is a 422 naming the field.")
async def create_calibration(body: CalibrationRequest, response: Response, session: SessionDep,
                             catalog: CatalogDep, pool: PoolDep, settings: SettingsDep) -> dict[str, Any]:
    cord, problem = calibrations.prepare(body, catalog)
    solved = await calibrations.solve(pool, problem, settings.solver_deadline_s)
    stored = await run_in_threadpool(calibrations.store, session, body, cord, solved)
    response.headers["Location"] = stored["links"]["self"]
    return stored


@router.get("/{calibration_id}", response_model=CalibrationResponse, responses=problem_responses(404),
            summary="One stored calibration")
def get_calibration(calibration_id: str, session: SessionDep) -> dict[str, Any]:
    return calibrations.get(session, calibration_id).response


@router.get("/{calibration_id}/plot.svg", response_class=Response, responses={
    **problem_responses(404), 200: {"content": {"image/svg+xml": {}}, "description": "SVG"}},
    summary="Measured against predicted: exit speeds, and any travel or acceleration series")
def get_calibration_plot(calibration_id: str, session: SessionDep, plots: DrawnPlotsDep) -> Response:
    svg = plots.get_or_draw(("calibration", calibration_id),
                            lambda: calibrations.plot_svg(calibrations.get(session, calibration_id)))
    return Response(svg, media_type="image/svg+xml")
