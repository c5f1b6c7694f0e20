"""Batches: many design cases accepted at once, solved in the background.

State lives in the database only (a batch row and one row per case), so a
restarted server, or another server on the same database, carries on where
the last left off. :class:`~app.services.dispatcher.BatchDispatcher` runs the items.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass
from typing import Any

from catalog.loader import Catalog
from pydantic import ValidationError
from sqlalchemy import func, select, update
from sqlalchemy.orm import Session

from app.core.db import (PreparedInsert, offline_dialect, prepare_insert, read_transaction, run_insert,
                         write_transaction)
from app.core.errors import Problem, launch_problem, not_found, validation_problem
from app.core.strict_json import loads_strict
from app.models import Batch, BatchItem, DesignCase, new_id, utc_now
from app.schemas.base import as_served, served_instant
from app.schemas.batches import BatchRequest, BatchResponse
from app.services import designs, sweeps
from solver.domain import LaunchError

API_PREFIX = "/api/v1/batches"
#: Longest Retry-After a running batch suggests [s].
RETRY_AFTER_MAX_S = 60.0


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


def accept(body: bytes, is_json: bool, catalog: Catalog, max_cases: int, time_limit_s: float, created_by: str,
           drivername: str) -> AcceptedBatch:
    """All the work of accepting a batch but its write: validate the body (a :class:`BatchRequest`) and every case,
    and make the rows' INSERT statements for the database driver ``drivername`` (``sqlite``,
    ``postgresql+psycopg``). Pure: a solver worker runs it, off the server's event loop (POST /api/v1/batches);
    :func:`store_accepted` writes what it answers.

    ``body``: the request's bytes, JSON text if ``is_json`` (parsed before, so well formed), else as they came (not
    a batch, then). A body or case that is not valid raises the 422 problem the route's own validation would.
    """
    try:
        request = BatchRequest.model_validate(loads_strict(body) if is_json else body, from_attributes=True)
    except ValidationError as exc:                  # located as FastAPI locates a body's errors
        raise validation_problem([{**e, "loc": ("body", *e["loc"])} for e in exc.errors(include_url=False)]) \
            from None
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
    new = new_batch(request.name, [case.request for case in prepared], created_by)
    document = _document(new.batch, [_item_entry(row, None) for row in new.rows], accepted(new.batch.total))
    document["created_at"] = served_instant(new.batch.created_at)
    return AcceptedBatch.of(as_served(BatchResponse, document), new.inserts(offline_dialect(drivername)))


@dataclass(frozen=True)
class AcceptedBatch:
    """A batch (or sweep) validated in a worker (:func:`accept`): the document that answers its POST, and its INSERT
    statements, in the order they are sent."""

    document: dict[str, Any]
    #: (table name, rows, statements) per table, as :class:`~app.core.db.PreparedInsert` holds them.
    inserts: tuple[tuple[str, list[dict[str, Any]], tuple[tuple[str, tuple[Any, ...]], ...] | None], ...]

    @classmethod
    def of(cls, document: dict[str, Any], inserts: tuple[PreparedInsert, ...]) -> AcceptedBatch:
        # A table travels by its name (it does not pickle); its rows only for a driver that takes SQLAlchemy's own
        # statement (no SQL made).
        return cls(document, tuple((p.table.name, p.rows if p.statements is None else [], p.statements)
                                   for p in inserts))


def store_accepted(session: Session, batch: AcceptedBatch) -> dict[str, Any]:
    """Write an :func:`accept`-ed batch (or sweep) in one transaction (the statements only: nothing is converted
    here); its document, as accepted: the dispatcher may claim an item the moment this commits."""
    tables = Batch.metadata.tables
    inserts = tuple(PreparedInsert(tables[name], rows, statements) for name, rows, statements in batch.inserts)
    with write_transaction(session):
        store_batch(session, inserts)
    return batch.document


@dataclass(frozen=True)
class NewBatch:
    """A batch and its queued items, ids and timestamps filled in, not yet stored (:func:`new_batch`)."""

    #: The batch as its document reads it (not in any session: its row is inserted as :meth:`inserts` says).
    batch: Batch
    #: The items' rows as inserted (plain rows, not ORM objects: building 200 of those took a quarter of a batch's
    #: acceptance).
    rows: list[dict[str, Any]]

    def inserts(self, dialect) -> tuple[PreparedInsert, PreparedInsert]:
        """The batch's row and its items' rows as INSERT statements, values converted and JSON encoded: made before
        the write transaction, for :func:`store_batch` to send in it."""
        batch = {column.name: getattr(self.batch, column.name) for column in Batch.__table__.columns}
        return (prepare_insert(dialect, Batch.__table__, [batch]),
                prepare_insert(dialect, BatchItem.__table__, self.rows))


def new_batch(name: str | None, requests: list[dict[str, Any]], created_by: str,
              batch_id: str | None = None) -> NewBatch:
    """A batch row and its queued items, ids and timestamps filled in, not yet in any session; every item's row
    is built here, before the write transaction."""
    now = utc_now()
    batch = Batch(id=batch_id or new_id(), name=name, total=len(requests), created_at=now, created_by=created_by)
    rows = [{"id": new_id(), "batch_id": batch.id, "position": position, "status": "queued", "request": request,
             "attempts": 0, "created_at": now, "design_id": None, "error": None}
            for position, request in enumerate(requests)]
    return NewBatch(batch, rows)


def store_batch(session: Session, inserts: tuple[PreparedInsert, ...]) -> None:
    """Insert a :func:`new_batch` (its :meth:`NewBatch.inserts`, made beforehand) in the caller's write transaction:
    the batch's row, then its items in a few multi-row statements, so the write lock, which every other writer (a
    small design's store too) waits for, is held for a few statements, not for the ORM's work, the conversion and
    JSON encoding of each item's values or a statement per item."""
    for prepared in inserts:
        run_insert(session, prepared)


def status_of(counts: Counter, total: int) -> str:
    finished = counts["succeeded"] + counts["failed"] + counts["cancelled"]
    if counts["succeeded"] == total:
        return "succeeded"
    if counts["failed"] == total:
        return "failed"
    if counts["cancelled"] and finished == total:
        return "cancelled"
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


def progress(session: Session, batch: Batch) -> dict[str, Any]:
    """Counts, status and ETA of a batch from one aggregate query (no items loaded: a sweep has thousands).

    The ETA extrapolates the rate at which items finished since the first one
    started; None until one has finished (and once none is left).
    """
    rows = session.execute(select(BatchItem.status, func.count(), func.min(BatchItem.started_at))
                           .where(BatchItem.batch_id == batch.id).group_by(BatchItem.status)).all()
    return _progress(batch, rows)


def _progress(batch: Batch, rows) -> dict[str, Any]:
    """:func:`progress` from ``(status, count, first started_at)`` rows."""
    counts = Counter({status: count for status, count, _ in rows})
    started = [first for _, _, first in rows if first is not None]
    ran = counts["succeeded"] + counts["failed"]
    left = counts["queued"] + counts["running"]
    eta_s = None
    if left and ran and started:
        elapsed_s = max((utc_now() - min(started)).total_seconds(), 0.0)
        eta_s = round(left * elapsed_s / ran, 1)
    return {"status": status_of(counts, batch.total), "done": ran + counts["cancelled"], "total": batch.total,
            "succeeded": counts["succeeded"], "failed": counts["failed"], "cancelled": counts["cancelled"],
            "eta_s": eta_s}


def accepted(total: int) -> dict[str, Any]:
    """The progress of a batch just stored: every item queued."""
    return {"status": "queued", "done": 0, "total": total, "succeeded": 0, "failed": 0, "cancelled": 0, "eta_s": None}


def retry_after_s(document: dict[str, Any], poll_interval_s: float) -> int | None:
    """When to ask again about an unfinished batch [s]: its ETA, between the poll interval and a minute."""
    if document["status"] not in ("queued", "running"):
        return None
    eta_s = document.get("eta_s")
    return max(1, math.ceil(min(eta_s if eta_s is not None else poll_interval_s, RETRY_AFTER_MAX_S)))


def _item_entry(item: BatchItem | dict[str, Any], design_status: str | None) -> dict[str, Any]:
    """One item as a batch's document lists it, from its ORM row or the row :func:`new_batch` inserts."""
    row = item if isinstance(item, dict) else {name: getattr(item, name) for name in _ITEM_MEMBERS}
    return {"position": row["position"], "status": row["status"], "design_id": row["design_id"],
            "design_status": design_status, "error": row["error"], "attempts": row["attempts"]}


_ITEM_MEMBERS = ("position", "status", "design_id", "error", "attempts")


def _document(batch: Batch, items: list[dict[str, Any]], progress_of: dict[str, Any]) -> dict[str, Any]:
    """A batch's document; ``items``: its items' :func:`_item_entry`, in order."""
    return {
        "id": batch.id, "kind": "batch", "name": batch.name, "created_at": batch.created_at,
        "created_by": batch.created_by, **progress_of, "items": items, "links": links(batch.id),
    }


def links(batch_id: str) -> dict[str, str]:
    base = f"{API_PREFIX}/{batch_id}"
    return {"self": base, "results": f"{base}/results", "designs": f"{designs.API_PREFIX}?batch_id={batch_id}",
            "cancel": f"{base}/cancel"}


def get(session: Session, batch_id: str) -> dict[str, Any]:
    with read_transaction(session):
        batch = _batch(session, batch_id)
        rows = session.execute(
            select(BatchItem, DesignCase.status, DesignCase.deleted_at.is_not(None))
            .outerjoin(DesignCase, DesignCase.id == BatchItem.design_id)
            .where(BatchItem.batch_id == batch_id).order_by(BatchItem.position)).all()
        items = [item for item, _, _ in rows]
        # Progress from the same rows, not a second query: on PostgreSQL (read committed) a second statement sees
        # items finished since the first, and the batch read "succeeded" with items still listed running.
        return _document(batch, [_item_entry(item, _design_status(item, status, bool(deleted)))
                                 for item, status, deleted in rows], _progress(batch, _status_rows(items)))


def _status_rows(items: list[BatchItem]) -> list[tuple[str, int, Any]]:
    """``(status, count, first started_at)`` per status of ``items``, as :func:`progress`'s query gives them."""
    by_status: dict[str, list[BatchItem]] = {}
    for item in items:
        by_status.setdefault(item.status, []).append(item)
    return [(status, len(group), min((i.started_at for i in group if i.started_at is not None), default=None))
            for status, group in by_status.items()]


def _batch(session: Session, batch_id: str) -> Batch:
    batch = session.get(Batch, batch_id)
    if batch is None:
        raise not_found("batch", batch_id)
    return batch


def list_batches(session: Session, limit: int, offset: int) -> dict[str, Any]:
    """Batches newest first, each with its progress (not its items: GET the batch for those)."""
    with read_transaction(session):
        total = session.scalar(select(func.count()).select_from(Batch))
        page = session.scalars(select(Batch).order_by(Batch.created_at.desc(), Batch.id.desc())
                               .limit(limit).offset(offset)).all()
        items = [{"id": b.id, "kind": "batch", "name": b.name, "created_at": b.created_at,
                  "created_by": b.created_by, **progress(session, b),
                  "links": links(b.id)} for b in page]
    following = offset + limit
    return {"items": items, "total": total, "limit": limit, "offset": offset,
            "next": f"{API_PREFIX}?limit={limit}&offset={following}" if following < total else None}


def cases(session: Session, batch_id: str) -> tuple[Batch, list[tuple]]:
    """The batch and, per item in order, (request, stored design answer or None, status, error, design id)."""
    with read_transaction(session):
        batch = _batch(session, batch_id)
        rows = session.execute(
            select(BatchItem.request, DesignCase.response, BatchItem.status, BatchItem.error, BatchItem.design_id)
            .outerjoin(DesignCase, (DesignCase.id == BatchItem.design_id) & DesignCase.deleted_at.is_(None))
            .where(BatchItem.batch_id == batch_id).order_by(BatchItem.position)).all()
    return batch, [tuple(row) for row in rows]


def results(session: Session, batch_id: str) -> dict[str, Any]:
    """One row per case: its position, every input, the key outputs (see :mod:`app.services.sweeps`)."""
    batch, found = cases(session, batch_id)
    rows = [sweeps.case_row(request, response, status, error, design_id, leading=[("position", position)])
            for position, (request, response, status, error, design_id) in enumerate(found)]
    return {"batch_id": batch.id, "name": batch.name, "columns": sweeps.columns_of(rows), "rows": rows}


def cancel(session: Session, batch_id: str) -> dict[str, Any]:
    """Every item not yet started becomes ``cancelled``; running items finish (their answers are kept)."""
    with write_transaction(session):
        _batch(session, batch_id)
        session.execute(update(BatchItem).where(BatchItem.batch_id == batch_id, BatchItem.status == "queued")
                        .values(status="cancelled", finished_at=utc_now(), claimed_by=None, lease_expires_at=None)
                        .execution_options(synchronize_session=False))
    return get(session, batch_id)
