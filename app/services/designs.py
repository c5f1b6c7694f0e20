"""Design cases: size a catapult, store the case whole, read it back."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from catalog.loader import Catalog
from sqlalchemy import func, select
from sqlalchemy.orm import Session
from starlette.concurrency import run_in_threadpool

from app.core.config import Settings
from app.core.db import read_transaction, write_transaction
from app.core.errors import Problem, launch_problem, not_found
from app.models import DesignCase, new_id, utc_now
from app.schemas.designs import DesignRequest
from app.services import jobs, solver_inputs
from app.services.solver_pool import SolverPool
from solver.sizing.problem import DesignProblem

API_PREFIX = "/api/v1/designs"


#: Largest page of stored cases.
MAX_PAGE = 200
#: Largest offset accepted: SQL offsets are 64-bit integers, and no store holds this many cases.
MAX_OFFSET = 2**62

@dataclass(frozen=True)
class PreparedDesign:
    """A validated design request: the solver's problem and the request with its defaults filled."""

    problem: DesignProblem
    request: dict[str, Any]


def prepare(request: DesignRequest, catalog: Catalog, time_limit_s: float,
            location: tuple[str | int, ...] = ()) -> PreparedDesign:
    """Resolve the cords and build the solver problem (422 problems for what cannot be)."""
    cord_ids = request.search.cord_ids or list(catalog.ids)
    if not cord_ids:
        raise Problem(422, "the catalogue holds no cords: add one with POST /api/v1/cords or give search.cord_ids",
                      slug="unknown-cord", title="No cords to choose from")
    cords = solver_inputs.catalog_cords(catalog, cord_ids, [*location, "search", "cord_ids"])
    problem = solver_inputs.design_problem(request, cords, time_limit_s)
    filled = request.model_dump(mode="json")
    filled["search"]["cord_ids"] = cord_ids
    return PreparedDesign(problem, filled)


async def run_job(pool: SolverPool, job: Callable[..., Any], *args: Any, timeout_s: float) -> Any:
    """A :mod:`~app.services.jobs` function in the pool; the solver's rejection becomes a 422 problem."""
    try:
        return await pool.run(job, *args, timeout_s=timeout_s)
    except jobs.SolverRejected as exc:
        raise launch_problem(exc.reason, exc.message, exc.details) from None


async def solve(pool: SolverPool, prepared: PreparedDesign, timeout_s: float) -> dict[str, Any]:
    """Run the sizing in the pool: ``{"outcome": ..., "trajectory": ...}``."""
    return await run_job(pool, jobs.run_design, prepared.problem, timeout_s=timeout_s)


def links(design_id: str) -> dict[str, str]:
    base = f"{API_PREFIX}/{design_id}"
    return {"self": base, "trajectory": f"{base}/trajectory", "plot": f"{base}/plot.svg",
            "setting_chart": f"{base}/setting-chart", "sensitivities": f"{base}/sensitivities",
            "engine_out": f"{base}/engine-out"}


async def create_case(session: Session, request: DesignRequest, catalog: Catalog, pool: SolverPool,
                      settings: Settings) -> dict[str, Any]:
    """Solve a design request and store the case whole: the API's POST and the browser form both do this."""
    prepared = prepare(request, catalog, settings.solver_time_limit_s)
    solved = await solve(pool, prepared, settings.solver_deadline_s)
    return await run_in_threadpool(store, session, new_case(prepared.request, solved))


def new_case(request: dict[str, Any], solved: dict[str, Any]) -> DesignCase:
    """The row of a solved case; its ``response`` is the document the API answers, stored as answered."""
    design_id, created_at = new_id(), utc_now()
    outcome = solved["outcome"]
    response = {"id": design_id, "kind": "design", "name": request.get("name"), "created_at": created_at.isoformat(),
                **outcome, "request": request, "links": links(design_id)}
    return DesignCase(id=design_id, created_at=created_at, name=request.get("name"), status=outcome["status"],
                      request=request, response=response, trajectory=solved["trajectory"])


def store(session: Session, case: DesignCase) -> dict[str, Any]:
    with write_transaction(session):
        session.add(case)
    return case.response


def list_cases(session: Session, limit: int, offset: int) -> dict[str, Any]:
    with read_transaction(session):
        total = session.scalar(select(func.count()).select_from(DesignCase))
        rows = session.scalars(select(DesignCase.response)
                               .order_by(DesignCase.created_at.desc(), DesignCase.id.desc())
                               .limit(limit).offset(offset)).all()
    following = offset + limit
    return {"items": list(rows), "total": total, "limit": limit, "offset": offset,
            "next": f"{API_PREFIX}?limit={limit}&offset={following}" if following < total else None}


def get_case(session: Session, design_id: str) -> DesignCase:
    with read_transaction(session):
        case = session.get(DesignCase, design_id)
    if case is None:
        raise not_found("design case", design_id)
    return case


def delete_case(session: Session, design_id: str) -> None:
    with write_transaction(session):
        case = session.get(DesignCase, design_id)
        if case is None:
            raise not_found("design case", design_id)
        session.delete(case)


def plot_title(case: DesignCase) -> str:
    """The trajectory plot's title: the case's name and its best design."""
    design = case.response["design"]
    return f"{case.name or 'design ' + case.id[:8]}: {design['count']} × {design['cord_id']}, " \
           f"b = {design['cord_length_m']:.2f} m"


def trajectory_of(case: DesignCase) -> dict[str, Any]:
    """The best design's time histories with the lines the plot draws."""
    if case.trajectory is None:
        raise Problem(404, f"design case {case.id} is {case.status}: there is no design, so no trajectory",
                      slug="no-trajectory", title="No trajectory")
    return {"design_id": case.id, "required_speed_m_s": case.response["required_speed_m_s"],
            "max_acceleration_g": case.request["requirements"]["max_acceleration_g"], **case.trajectory}
