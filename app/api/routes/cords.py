from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Response

from app.api.access import PrincipalDep
from app.api.deps import BaseCatalogDep, SessionDep
from app.core.auth import Principal, Role
from app.core.strict_json import StrictJSONRoute
from app.schemas.cords import CordCreate, CordEntry, CordList
from app.schemas.problem import problem_responses
from app.services import cords

router = APIRouter(prefix="/cords", tags=["cords"], route_class=StrictJSONRoute)


def _admin(principal: Principal | None) -> bool:
    """Admins see the cords awaiting approval too."""
    return principal is not None and principal.role.allows(Role.ADMIN)


@router.get("", response_model=CordList,
            summary="The catalogue as the caller sees it: built-in, approved, the caller's own (admins: and those "
                    "awaiting approval)")
def list_cords(session: SessionDep, base: BaseCatalogDep, principal: PrincipalDep) -> dict[str, Any]:
    items = cords.entries(session, base, pending=_admin(principal))
    return {"items": items, "total": len(items)}


@router.get("/{cord_id}", response_model=CordEntry, responses=problem_responses(404),
            summary="One cord, with its curve and where each figure comes from")
def get_cord(cord_id: str, session: SessionDep, base: BaseCatalogDep, principal: PrincipalDep) -> dict[str, Any]:
    return cords.entry(session, base, cord_id, pending=_admin(principal))


@router.post("/{cord_id}/approve", response_model=CordEntry, responses=problem_responses(401, 403, 404, 409),
             summary="Approve an added cord (admin): everyone's default searches may use it from now on")
def approve_cord(cord_id: str, session: SessionDep, base: BaseCatalogDep) -> dict[str, Any]:
    return cords.approve(session, base, cord_id)


@router.delete("/{cord_id}", status_code=204, responses=problem_responses(401, 403, 404, 409),
               summary="Delete an added cord (admin; soft and audited): it leaves the catalogue")
def delete_cord(cord_id: str, session: SessionDep, base: BaseCatalogDep) -> Response:
    cords.delete(session, base, cord_id)
    return Response(status_code=204)


@router.post("", status_code=201, response_model=CordEntry, responses=problem_responses(409, 413, 422),
             summary="Add a cord (its figures are recorded as user-supplied unless sources are given)")
def add_cord(body: CordCreate, response: Response, session: SessionDep, base: BaseCatalogDep) -> dict[str, Any]:
    entry = cords.add_cord(session, base, body.model_dump(exclude_none=True))
    response.headers["Location"] = f"/api/v1/cords/{entry['id']}"
    return entry
