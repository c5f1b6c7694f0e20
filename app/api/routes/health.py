from __future__ import annotations

from fastapi import APIRouter, Request
from fastapi.responses import JSONResponse
from sqlalchemy import text
from sqlalchemy.orm import Session
from starlette.concurrency import run_in_threadpool

from app.api.access import PrincipalDep
from app.api.deps import PoolDep, SessionDep
from app.core.auth import Role
from app.core.db import read_transaction
from solver.domain import G

router = APIRouter(tags=["health"])


def _database_ok(session: Session) -> bool:
    try:
        with read_transaction(session):
            session.execute(text("SELECT 1"))
        return True
    except Exception:  # noqa: BLE001 - reported, not raised
        return False


@router.get("/health", summary="Ready when the database answers and the solver workers are warm",
            responses={503: {"description": "Starting (solver warming up) or the database is unreachable"}})
async def get_health(request: Request, session: SessionDep, pool: PoolDep, principal: PrincipalDep) -> JSONResponse:
    database_ok = await run_in_threadpool(_database_ok, session)
    ready = database_ok and pool.ready
    solver = pool.describe()
    if principal is None or not principal.role.allows(Role.ADMIN):
        solver.pop("worker_pids", None)       # process ids are for the operator, not for anyone who asks
    access = await run_in_threadpool(request.app.state.access.describe)
    body = {"status": "ok" if ready else ("starting" if database_ok else "unavailable"),
            "database": "ok" if database_ok else "unreachable", "solver": solver, "access": access,
            "gravity_m_s2": G}
    return JSONResponse(body, status_code=200 if ready else 503)
