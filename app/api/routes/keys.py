"""API keys (admin) and the audit log (admin)."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Query, Response
from starlette.concurrency import run_in_threadpool

from app.api.deps import SessionDep
from app.core.strict_json import StrictJSONRoute
from app.schemas.keys import AuditPage, KeyCreate, KeyList, NewKey
from app.schemas.problem import problem_responses
from app.services import keys

router = APIRouter(tags=["keys"], route_class=StrictJSONRoute)
ADMIN_ONLY = problem_responses(401, 403)


@router.post("/keys", status_code=201, response_model=NewKey, responses={**ADMIN_ONLY, **problem_responses(422)},
             summary="Make an API key (admin); the key is in this answer only")
async def create_key(body: KeyCreate, response: Response, session: SessionDep) -> dict[str, Any]:
    made = await run_in_threadpool(keys.create, session, body.role, body.name)
    response.headers["Location"] = f"{keys.API_PREFIX}/{made['id']}"
    response.headers["Cache-Control"] = "no-store"
    return made


@router.get("/keys", response_model=KeyList, responses=ADMIN_ONLY, summary="The API keys (admin; no secrets)")
def list_keys(session: SessionDep) -> dict[str, Any]:
    return keys.list_keys(session)


@router.delete("/keys/{key_id}", status_code=204, responses={**ADMIN_ONLY, **problem_responses(404)},
               summary="Revoke an API key (admin)")
def revoke_key(key_id: str, session: SessionDep) -> Response:
    keys.revoke(session, key_id)
    return Response(status_code=204)


@router.get("/audit", response_model=AuditPage, responses=ADMIN_ONLY,
            summary="Who deleted, approved, made or revoked what, and when (admin), newest first")
def list_audit_records(session: SessionDep, limit: int = Query(50, ge=1, le=keys.MAX_AUDIT_PAGE, description="Page size"),
              offset: int = Query(0, ge=0, le=2**62, description="Records to skip")) -> dict[str, Any]:
    return keys.audit_page(session, limit, offset)
