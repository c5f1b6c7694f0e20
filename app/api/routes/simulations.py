from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Response
from starlette.concurrency import run_in_threadpool

from app.api.deps import CatalogDep, PoolDep, SessionDep, SettingsDep
from app.core.strict_json import StrictJSONRoute
from app.schemas.problem import problem_responses
from app.schemas.simulations import SimulationRequest, SimulationResponse
from app.services import calibrations, simulations

router = APIRouter(prefix="/simulations", tags=["simulations"], route_class=StrictJSONRoute)


@router.post("", status_code=201, response_model=SimulationResponse,
             responses=problem_responses(413, 422, 503, 504),
             summary="Analyse one configuration (stored)",
             description="Integrates one launch. A configuration that cannot launch (the cords cannot start the "
                         "cradle, it stops on the rail, the elongation leaves the cord's data or limit) is a 422 "
                         "problem whose `reason` says which and whose `details` say by how much.")
async def create_simulation(body: SimulationRequest, response: Response, session: SessionDep,
                            catalog: CatalogDep, pool: PoolDep, settings: SettingsDep) -> dict[str, Any]:
    calibration = await run_in_threadpool(calibrations.for_request, session, body.calibration_id)
    cord, launch = simulations.prepare(body, catalog, calibration)
    solved = await simulations.simulate(pool, cord, launch, settings.solver_deadline_s)
    notes = [calibrations.applied_note(calibration, body)] if calibration else []
    stored = await run_in_threadpool(simulations.store, session, body, cord, solved, notes)
    response.headers["Location"] = f"/api/v1/simulations/{stored['id']}"
    return stored


@router.get("/{simulation_id}", response_model=SimulationResponse, responses=problem_responses(404),
            summary="One stored simulation")
def get_simulation(simulation_id: str, session: SessionDep) -> dict[str, Any]:
    return simulations.get(session, simulation_id)
