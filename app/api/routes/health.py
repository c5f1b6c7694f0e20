from __future__ import annotations

from fastapi import APIRouter
from fastapi.responses import JSONResponse
from sqlalchemy import text
from sqlalchemy.orm import Session
from starlette.concurrency import run_in_threadpool

from app.api.deps import PoolDep, SessionDep
from app.core.db import read_transaction
from solver.config import G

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
async def get_health(session: SessionDep, pool: PoolDep) -> JSONResponse:
    database_ok = await run_in_threadpool(_database_ok, session)
    ready = database_ok and pool.ready
    body = {"status": "ok" if ready else ("starting" if database_ok else "unavailable"),
            "database": "ok" if database_ok else "unreachable", "solver": pool.describe(), "gravity_m_s2": G}
    return JSONResponse(body, status_code=200 if ready else 503)
