"""Batches: many design cases accepted at once, solved in the background.

State lives in the database only (a batch row and one row per case), so a
restarted server, or another server on the same database, carries on where
the last left off. :class:`~app.services.dispatcher.BatchDispatcher` runs the items.
"""

from __future__ import annotations

from collections import Counter
from typing import Any

from catalog.loader import Catalog
from sqlalchemy import select
from sqlalchemy.orm import Session

from app.core.db import read_transaction, write_transaction
from app.core.errors import Problem, launch_problem, not_found
from app.models import Batch, BatchItem, DesignCase
from app.schemas.batches import BatchRequest
from app.services import designs
from solver.domain import LaunchError

API_PREFIX = "/api/v1/batches"


def _case_errors(request: BatchRequest, catalog: Catalog, time_limit_s: float) -> tuple[list, list]:
    """Prepare every case; collect the problems of all of them (not just the first)."""
    prepared, errors = [], []
    for position, case in enumerate(request.cases):
        location = ("cases", position)
        try:
            prepared.append(designs.prepare(case, catalog, time_limit_s, location))
        except LaunchError as exc:
            errors.extend(launch_problem(exc.reason, exc.message, exc.details, location).errors or [])
        except Problem as exc:
            errors.extend(exc.errors or [{"location": ["body", *location], "field": f"cases.{position}",
                                          "reason": exc.detail, "type": exc.slug or "invalid"}])
    return prepared, errors


def create(session: Session, catalog: Catalog, request: BatchRequest, max_cases: int,
           time_limit_s: float) -> dict[str, Any]:
    """Validate every case up front, then store the batch and its items in one transaction."""
    if len(request.cases) > max_cases:
        raise Problem(422, f"a batch holds at most {max_cases} cases, this one has {len(request.cases)}: split it",
                      slug="validation-error", title="The request is not valid",
                      errors=[{"location": ["body", "cases"], "field": "cases", "type": "too_long",
                               "reason": f"at most {max_cases} cases per batch", "limit": {"max_length": max_cases},
                               "input": len(request.cases)}])
    prepared, errors = _case_errors(request, catalog, time_limit_s)
    if errors:
        raise Problem(422, f"{len(errors)} problem(s) in the batch's cases; nothing was queued: "
                           + "; ".join(f"{e['field']}: {e['reason']}" for e in errors[:5]),
                      slug="validation-error", title="The request is not valid", errors=errors)
    batch = Batch(name=request.name, total=len(prepared))
    batch.items = [BatchItem(position=i, status="queued", request=case.request, attempts=0)
                   for i, case in enumerate(prepared)]
    with write_transaction(session):
        session.add(batch)
    return _document(batch, [(item, None) for item in batch.items])


def status_of(counts: Counter, total: int) -> str:
    finished = counts["succeeded"] + counts["failed"]
    if counts["succeeded"] == total:
        return "succeeded"
    if counts["failed"] == total:
        return "failed"
    if finished == total:
        return "partial"
    if counts["queued"] == total:
        return "queued"
    return "running"


#: ``design_status`` of an item whose design case was deleted after it was solved.
DELETED = "deleted"


def _design_status(item: BatchItem, design_status: str | None, design_deleted: bool) -> str | None:
    """The item's design's status; ``deleted`` once the case was deleted (or, before deletes were soft, removed)."""
    if design_deleted or (item.status == "succeeded" and item.design_id is None):
        return DELETED
    return design_status


def _document(batch: Batch, items: list[tuple[BatchItem, str | None]]) -> dict[str, Any]:
    counts = Counter(item.status for item, _ in items)
    return {
        "id": batch.id, "kind": "batch", "name": batch.name, "created_at": batch.created_at,
        "created_by": batch.created_by,
        "status": status_of(counts, batch.total),
        "done": counts["succeeded"] + counts["failed"], "total": batch.total,
        "succeeded": counts["succeeded"], "failed": counts["failed"],
        "items": [{"position": item.position, "status": item.status, "design_id": item.design_id,
                   "design_status": design_status, "error": item.error, "attempts": item.attempts}
                  for item, design_status in items],
    }


def get(session: Session, batch_id: str) -> dict[str, Any]:
    with read_transaction(session):
        batch = session.get(Batch, batch_id)
        if batch is None:
            raise not_found("batch", batch_id)
        rows = session.execute(
            select(BatchItem, DesignCase.status, DesignCase.deleted_at.is_not(None))
            .outerjoin(DesignCase, DesignCase.id == BatchItem.design_id)
            .where(BatchItem.batch_id == batch_id).order_by(BatchItem.position)).all()
    return _document(batch, [(item, _design_status(item, status, bool(deleted))) for item, status, deleted in rows])
