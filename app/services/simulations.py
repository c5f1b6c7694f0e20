"""Simulations: analyse one configuration, store it."""

from __future__ import annotations

from typing import Any

from catalog.assumptions import assumptions
from catalog.cord import Cord
from catalog.loader import Catalog
from sqlalchemy.orm import Session

from app.core.auth import current_actor
from app.core.db import read_transaction, write_transaction
from app.core.errors import launch_problem, not_found
from app.models import SimulationRecord, new_id, utc_now
from app.schemas.simulations import SimulationRequest
from app.services import calibrations, jobs, solver_inputs
from app.services.solver_pool import SolverPool
from solver.domain import Launch, LaunchError


def service_notes(request: SimulationRequest, cord: Cord, performance: dict[str, Any]) -> list[str]:
    """What the service adds to the solver's warnings: facts about the inputs, compared with the results."""
    notes = []
    temperature = cord.temperature_note(request.environment.temperature_c)
    if temperature:
        notes.append(temperature)
    if cord.rated_load_n is not None and performance["max_cord_force_n"] > cord.rated_load_n:
        notes.append(f"peak force per cord {performance['max_cord_force_n']:.0f} N exceeds the cord's rated load "
                     f"{cord.rated_load_n:.0f} N")
    if request.configuration.include_cord_mass and not cord.mass_kg_per_m:
        notes.append("the cord's mass per metre is not known: cord mass is neglected")
    stall = request.uav.stall_speed_m_s
    if stall is not None and performance["exit_speed_m_s"] < stall:
        notes.append(f"exit speed {performance['exit_speed_m_s']:.2f} m/s is below the stall speed {stall:g} m/s")
    return notes


def prepare(request: SimulationRequest, catalog: Catalog,
            calibration: dict[str, Any] | None = None) -> tuple[Cord, Launch]:
    """The cord and the launch; with a ``calibration``, its fitted friction and force factor in them."""
    cord = solver_inputs.resolve_cord(request.configuration.cord, catalog)
    if calibration is not None:
        request = calibrations.apply_to_simulation(request, cord, calibration)
    return cord, solver_inputs.launch(request, cord)


async def simulate(pool: SolverPool, cord: Cord, launch: Launch, timeout_s: float) -> dict[str, Any]:
    try:
        return await pool.run(jobs.run_simulation, launch, cord.window(), timeout_s=timeout_s)
    except LaunchError as exc:
        raise launch_problem(exc.reason, exc.message, exc.details) from None


def store(session: Session, request: SimulationRequest, cord: Cord, solved: dict[str, Any],
          notes: list[str] = ()) -> dict[str, Any]:
    simulation_id, created_at = new_id(), utc_now()
    performance = solved["performance"]
    response = {"id": simulation_id, "kind": "simulation", "created_at": created_at.isoformat(),
                "created_by": current_actor(),
                "request": request.model_dump(mode="json"), "cord_id": cord.id, "performance": performance,
                "warnings": [*performance["warnings"], *service_notes(request, cord, performance), *notes],
                "assumptions": assumptions(cord, temperature_c=request.environment.temperature_c,
                                           include_cord_mass=request.configuration.include_cord_mass)}
    with write_transaction(session):
        session.add(SimulationRecord(id=simulation_id, created_at=created_at, request=response["request"],
                                     response=response, trajectory=solved["trajectory"]))
    return response


def get(session: Session, simulation_id: str) -> dict[str, Any]:
    with read_transaction(session):
        record = session.get(SimulationRecord, simulation_id)
    if record is None:
        raise not_found("simulation", simulation_id)
    return record.response
