"""Field tools of stored designs (setting chart, sensitivities, engine-out) and robust design cases.

A stored design is rebuilt as the solver's :class:`~solver.field.FieldDesign`
from its stored request (defaults filled) and its chosen cords; the tool runs
in the solver pool and its answer is stored whole in ``field_results``, one
row per (design, tool, parameters), so asking again reads it back.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
from dataclasses import dataclass
from typing import Any, Callable

from catalog.loader import Catalog
from sqlalchemy import Select, Text, bindparam, cast, select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session
from starlette.concurrency import run_in_threadpool

from app.core.auth import current_actor
from app.core.db import LoopReader, read_transaction, write_transaction
from app.core.errors import Problem, launch_problem, not_found
from app.models import DesignCase, FieldResult, RobustDesignCase, new_id, utc_now
from app.schemas.designs import DesignRequest
from app.schemas.robust import RobustDesignRequest
from app.services import cord_quality, designs, solver_inputs
from app.services.solver_pool import SolverPool
from solver.domain import LaunchError
from solver.field import FieldDesign, RobustProblem
from solver.sizing.problem import DesignChoice

ROBUST_PREFIX = f"{designs.API_PREFIX}/robust"
#: Temperature of robust scenarios when the request gives none [°C]: the catalogue's reference.
REFERENCE_TEMPERATURE_C = 20.0
#: Default chart masses: the design's UAV mass ± this fraction [-].
CHART_MASS_SPAN = 0.2
#: Masses are rounded to this many decimals (µg: a stable cache key, far below any payload's accuracy).
MASS_DECIMALS = 6



# -- a stored design as the solver's FieldDesign -----------------------------------------------------
def no_design(case: DesignCase) -> Problem:
    return Problem(409, f"design case {case.id} is {case.status}: it has no cords, so nothing to chart or check "
                        "(see its diagnosis)", slug="no-design", title="The design case has no design")


def field_design(case: DesignCase, catalog: Catalog) -> FieldDesign:
    """The case's best design with its request's vehicle, rail, requirements and environment."""
    choice = case.response.get("design")
    if choice is None:
        raise no_design(case)
    request = DesignRequest.model_validate(copy.deepcopy(case.request))
    try:
        cords = solver_inputs.catalog_cords(catalog, [choice["cord_id"]], ["design", "cord_id"])
    except Problem as exc:
        raise Problem(409, f"design case {case.id} uses cord {choice['cord_id']!r}, which is no longer in the "
                           "catalogue: add it again (POST /api/v1/cords) to use the field tools",
                      slug="unknown-cord", title="The design's cord is gone") from exc
    cords, _ = cord_quality.launch_cords(cords)          # the launch branch the design was sized on
    problem = solver_inputs.design_problem(request, cords, time_limit_s=1.0)
    return FieldDesign.from_sizing(problem, DesignChoice(**{f.name: choice[f.name]
                                                            for f in dataclasses.fields(DesignChoice)}))


def design_temperature(case: DesignCase) -> float | None:
    return case.request.get("environment", {}).get("temperature_c")


# -- the chart's grid ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class ChartGrid:
    uav_masses_kg: tuple[float, ...]
    temperatures_c: tuple[float | None, ...]

    def params(self) -> dict[str, Any]:
        return {"uav_masses_kg": list(self.uav_masses_kg), "temperatures_c": list(self.temperatures_c)}


def query_problem(field: str, reason: str, value: Any) -> Problem:
    return Problem(422, f"{field}: {reason}", slug="validation-error", title="The request is not valid",
                   errors=[{"location": ["query", field], "field": field, "reason": reason,
                            "type": "value_error", "input": value}])


def chart_grid(case: DesignCase, mass_min_kg: float | None, mass_max_kg: float | None, steps: int,
               temperatures_c: list[float] | None) -> ChartGrid:
    """Masses ``linspace(min, max, steps)`` (default the design's mass ± 20 %); temperatures as given (default
    the design's)."""
    mass = case.request["uav"]["mass_kg"]
    lo = round(mass * (1 - CHART_MASS_SPAN), MASS_DECIMALS) if mass_min_kg is None else mass_min_kg
    hi = round(mass * (1 + CHART_MASS_SPAN), MASS_DECIMALS) if mass_max_kg is None else mass_max_kg
    if lo > hi:
        default = ", the default: the design's mass + 20 %" if mass_max_kg is None else ""
        raise query_problem("uav_mass_min_kg", f"{lo:g} kg exceeds uav_mass_max_kg ({hi:g} kg{default})", lo)
    if steps > 1 and lo == hi:
        raise query_problem("mass_steps", f"{steps} steps need uav_mass_min_kg < uav_mass_max_kg "
                                          f"(both {lo:g} kg): use mass_steps=1", steps)
    if steps == 1 and lo != hi:
        raise query_problem("mass_steps", f"one step charts one mass: give uav_mass_min_kg = uav_mass_max_kg, or "
                                          f"at least 2 steps for {lo:g}…{hi:g} kg", steps)
    masses = [lo] if steps == 1 else [round(lo + (hi - lo) * i / (steps - 1), MASS_DECIMALS) for i in range(steps)]
    temps = sorted(set(temperatures_c)) if temperatures_c else [design_temperature(case)]
    return ChartGrid(tuple(sorted(set(masses))), tuple(temps))


# -- stored results ------------------------------------------------------------------------------------
def params_key(params: dict[str, Any]) -> str:
    return hashlib.sha256(json.dumps(params, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def _stored_result(column: Any) -> Select:
    """``column`` of the stored result of a case that is there (not deleted), by case, tool and parameters' key."""
    return (select(column).join(DesignCase, DesignCase.id == FieldResult.design_id)
            .where(FieldResult.design_id == bindparam("design_id"), FieldResult.kind == bindparam("kind"),
                   FieldResult.params_key == bindparam("params_key"), DesignCase.deleted_at.is_(None)))


_STORED = _stored_result(FieldResult.result)
#: The same read as the loop reader runs it (its parameters: the case's id, the tool, the parameters' key).
_STORED_SQL = LoopReader.sql(_stored_result(cast(FieldResult.result, Text)))


def _stored(session: Session, design_id: str, kind: str, key: str) -> dict[str, Any] | None:
    with read_transaction(session):
        return session.scalar(_STORED, {"design_id": design_id, "kind": kind, "params_key": key})


def _store(session: Session, design_id: str, kind: str, key: str, params: dict[str, Any],
           result: dict[str, Any]) -> dict[str, Any]:
    """Write the row whole; if another request stored the same one meanwhile, answer that one."""
    try:
        with write_transaction(session):
            case = session.get(DesignCase, design_id)
            if case is None or case.deleted_at is not None:      # deleted while we computed
                raise not_found("design case", design_id)
            session.add(FieldResult(design_id=design_id, kind=kind, params_key=key, params=params, result=result))
    except IntegrityError:
        found = _stored(session, design_id, kind, key)
        if found is None:
            raise
        return found
    return result


async def stored_now(session: Session, design_id: str, kind: str, params: dict[str, Any],
                     reader: LoopReader | None) -> dict[str, Any] | None:
    """The stored result of ``kind`` with ``params`` for the case, or None (also when the case is deleted). Read
    on the event loop by ``reader`` (an SQLite file), else in a thread. A stored read needs neither the case's
    document nor the catalogue."""
    key = params_key(params)
    rows = reader.rows(_STORED_SQL, (design_id, kind, key)) if reader is not None else None
    if rows is None:
        return await run_in_threadpool(_stored, session, design_id, kind, key)
    return json.loads(rows[0][0]) if rows else None


async def compute_and_store(session: Session, pool: SolverPool, timeout_s: float, design_id: str, kind: str,
                            params: dict[str, Any], job: Callable[..., dict[str, Any]], *args: Any) -> dict[str, Any]:
    """``job(*args)`` in the pool, stored as the result of ``kind`` with ``params`` for the case (or the one another
    request stored meanwhile). Ask :func:`stored_now` first."""
    result = await designs.run_job(pool, job, *args, timeout_s=timeout_s)
    return await run_in_threadpool(_store, session, design_id, kind, params_key(params), params, result)


async def stored_plot(session: Session, reader: LoopReader | None, pool: SolverPool, timeout_s: float,
                      design_id: str, kind: str, job: Callable[..., dict[str, str]],
                      args_of: Callable[[DesignCase], tuple[Any, ...]]) -> str:
    """A case's plot of ``kind`` as SVG text: the stored drawing, else ``job(*args_of(case))`` in the pool, stored
    (a case does not change). ``args_of`` may raise the route's problem (a case with nothing to draw)."""
    stored = await stored_now(session, design_id, kind, {}, reader)
    if stored is None:
        case = await designs.case_now(session, design_id, reader)
        stored = await compute_and_store(session, pool, timeout_s, case.id, kind, {}, job, *args_of(case))
    return stored["svg"]


def point_params(case: DesignCase, uav_mass_kg: float | None, temperature_c: float | None) -> dict[str, Any]:
    """One launch's parameters, defaults resolved (so the default and the same values explicitly share a row)."""
    mass = case.request["uav"]["mass_kg"] if uav_mass_kg is None else uav_mass_kg
    return {"uav_mass_kg": round(mass, MASS_DECIMALS),
            "temperature_c": design_temperature(case) if temperature_c is None else temperature_c}


def is_default_point(case: DesignCase, params: dict[str, Any]) -> bool:
    return params == point_params(case, None, None)


#: The member of a design response's check block that the design leaves for its tool to compute on first read
#: (see :func:`app.services.jobs.design_checks`), by block.
DEFERRED_MEMBERS = {"engine_out": "setting_for_required_speed"}


def design_block(case: DesignCase, kind: str, params: dict[str, Any]) -> dict[str, Any] | None:
    """The design response's own ``kind`` block where it answers the tool at ``params``: the design's own point,
    with nothing in the block left for the tool to compute. Else None (the tool computes and stores it)."""
    block = case.response.get(kind)
    if block is None or not is_default_point(case, params):
        return None
    deferred = DEFERRED_MEMBERS.get(kind)
    return None if deferred is not None and block.get(deferred) is None else block


def chart_document(case: DesignCase, chart: dict[str, Any], query: str) -> dict[str, Any]:
    base = f"{designs.API_PREFIX}/{case.id}/setting-chart"
    suffix = f"?{query}" if query else ""
    csv_query = "&".join(p for p in [query, "format=csv"] if p)
    return {**chart, "design_id": case.id, "design_uav_mass_kg": case.request["uav"]["mass_kg"],
            "design_roller_displacement_m": case.response["design"]["roller_displacement_m"],
            "links": {"design": f"{designs.API_PREFIX}/{case.id}", "csv": f"{base}?{csv_query}",
                      "svg": f"{base}.svg{suffix}"}}


# -- robust design cases -------------------------------------------------------------------------------
@dataclass(frozen=True)
class PreparedRobust:
    problem: RobustProblem
    request: dict[str, Any]


def prepare_robust(body: RobustDesignRequest, catalog: Catalog, time_limit_s: float) -> PreparedRobust:
    prepared = designs.prepare(body, catalog, time_limit_s)
    p, scenarios = prepared.problem, body.scenarios
    temperature = body.environment.temperature_c
    temps = scenarios.temperature_c or [REFERENCE_TEMPERATURE_C if temperature is None else temperature]
    try:
        problem = RobustProblem(
            vehicle=p.vehicle, rail=p.rail, stall_speed_m_s=p.stall_speed_m_s, cords=p.cords,
            uav_masses_kg=tuple(scenarios.uav_mass_kg), temperatures_c=tuple(temps),
            include_thrust_lost=scenarios.thrust_lost, requirements=p.requirements, objective=p.objective,
            max_cords=p.max_cords, cord_length_m=p.cord_length_m, alternatives=p.alternatives, derating=p.derating,
            include_cord_mass=p.include_cord_mass, time_limit_s=time_limit_s)
    except LaunchError as exc:
        raise launch_problem(exc.reason, exc.message, exc.details) from None
    request = prepared.request
    request["scenarios"]["temperature_c"] = list(temps)
    return PreparedRobust(problem, request)


def new_robust_case(request: dict[str, Any], solved: dict[str, Any]) -> RobustDesignCase:
    case_id, created_at = new_id(), utc_now()
    response = {"id": case_id, "kind": "robust_design", "name": request.get("name"),
                "created_at": created_at.isoformat(), "created_by": current_actor(), **solved, "request": request,
                "links": {"self": f"{ROBUST_PREFIX}/{case_id}"}}
    return RobustDesignCase(id=case_id, created_at=created_at, name=request.get("name"), status=solved["status"],
                            request=request, response=response)


def get_robust(session: Session, case_id: str) -> dict[str, Any]:
    with read_transaction(session):
        case = session.get(RobustDesignCase, case_id)
    if case is None or case.deleted_at is not None:
        raise not_found("robust design case", case_id)
    return case.response
