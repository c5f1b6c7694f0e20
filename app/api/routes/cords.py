from __future__ import annotations

from typing import Any

from catalog.loader import UnknownCordError
from fastapi import APIRouter, Response

from app.api.deps import BaseCatalogDep, SessionDep
from app.core.errors import not_found
from app.core.strict_json import StrictJSONRoute
from app.schemas.cords import CordCreate, CordEntry, CordList
from app.schemas.problem import problem_responses
from app.services import cords

router = APIRouter(prefix="/cords", tags=["cords"], route_class=StrictJSONRoute)


@router.get("", response_model=CordList, summary="The catalogue: built-in and added cords")
def list_cords(session: SessionDep, base: BaseCatalogDep) -> dict[str, Any]:
    catalog = cords.catalog_for(session, base)
    return {"items": [cords.cord_entry(catalog, cord_id) for cord_id in catalog.ids], "total": len(catalog)}


@router.get("/{cord_id}", response_model=CordEntry, responses=problem_responses(404),
            summary="One cord, with its curve and where each figure comes from")
def get_cord(cord_id: str, session: SessionDep, base: BaseCatalogDep) -> dict[str, Any]:
    catalog = cords.catalog_for(session, base)
    try:
        return cords.cord_entry(catalog, cord_id)
    except UnknownCordError:
        raise not_found("cord", cord_id) from None


@router.post("", status_code=201, response_model=CordEntry, responses=problem_responses(409, 413, 422),
             summary="Add a cord (its figures are recorded as user-supplied unless sources are given)")
def add_cord(body: CordCreate, response: Response, session: SessionDep, base: BaseCatalogDep) -> dict[str, Any]:
    entry = cords.add_cord(session, base, body.model_dump(exclude_none=True))
    response.headers["Location"] = f"/api/v1/cords/{entry['id']}"
    return entry
