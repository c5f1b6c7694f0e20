from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Response

from app.api.deps import BaseCatalogDep, DispatcherDep, SessionDep, SettingsDep
from app.core.strict_json import StrictJSONRoute
from app.schemas.batches import BatchRequest, BatchResponse
from app.schemas.problem import problem_responses
from app.services import batches
from app.services.cords import catalog_for

router = APIRouter(prefix="/batches", tags=["batches"], route_class=StrictJSONRoute)


@router.post("", status_code=202, response_model=BatchResponse, responses=problem_responses(413, 422),
             summary="Queue many design cases (202; Location names the batch)",
             description="Every case is validated first (cords resolved too); one bad case refuses the whole batch "
                         "with a 422 listing each bad field as cases.<i>.<field>. At most the service's "
                         "max_batch_cases cases (see the API description).")
def create_batch(body: BatchRequest, response: Response, session: SessionDep, base: BaseCatalogDep,
                 settings: SettingsDep, dispatcher: DispatcherDep) -> dict[str, Any]:
    catalog = catalog_for(session, base)
    batch = batches.create(session, catalog, body, settings.max_batch_cases, settings.solver_time_limit_s)
    dispatcher.wake()
    response.headers["Location"] = f"{batches.API_PREFIX}/{batch['id']}"
    return batch


@router.get("/{batch_id}", response_model=BatchResponse, responses=problem_responses(404),
            summary="Progress of a batch, and per case the design id or the error")
def get_batch(batch_id: str, session: SessionDep) -> dict[str, Any]:
    return batches.get(session, batch_id)
