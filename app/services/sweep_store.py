"""Sweeps in the database: a sweep is a batch (one item per grid point) plus its base request and axes.

The points run on the batch dispatcher like any batch's items, so a sweep is
durable and restart-safe, reports progress and an ETA, and can be cancelled
through its batch. The grid and the result rows come from the pure functions
of :mod:`app.services.sweeps`.
"""

from __future__ import annotations

from typing import Any

from catalog.bounded_cache import BoundedCache
from catalog.loader import Catalog
from pydantic import ValidationError
from sqlalchemy import case, func, select
from sqlalchemy.orm import Session

from app.core.db import offline_dialect, prepare_insert, read_transaction
from app.core.errors import Problem, launch_problem, not_found, validation_errors
from app.models import Batch, BatchItem, DesignCase, Sweep
from app.schemas.base import as_served, served_instant
from app.schemas.designs import DesignRequest
from app.schemas.sweeps import SweepRequest, SweepResponse
from app.services import batches, designs, sweeps
from solver.domain import LaunchError

API_PREFIX = "/api/v1/sweeps"
#: Point problems listed in a refused sweep's answer (the first ones; a bad axis usually breaks many points).
MAX_LISTED_ERRORS = 20
#: Rows of finished sweeps' tables kept in memory, per process, for their next read (:func:`results`): about
#: 22 MB (a row of a whole-catalogue sweep, 49 columns, holds 4.4 kB). A larger sweep's table is built on every read.
FINISHED_TABLE_ROWS = 5_000
#: An item in one of these states may still be written: a sweep with one is not finished.
UNFINISHED_STATUSES = ("queued", "running")

#: Finished sweeps' tables by (database, sweep id, the sweep's cases still there), the least recently read dropped
#: first. Building a table decodes every stored answer of the sweep (about 40 ms for 200 points), and its map,
#: its results and its CSV each build it.
_finished_tables: BoundedCache[tuple[str, str, int], dict[str, Any]] = BoundedCache(
    FINISHED_TABLE_ROWS, weight=lambda table: len(table["rows"]) + 1)


def _invalid(detail: str, errors: list[dict[str, Any]]) -> Problem:
    return Problem(422, detail, slug="validation-error", title="The request is not valid", errors=errors)


def _axis_problem(exc: sweeps.AxisError) -> Problem:
    entry = {"location": ["body", "axes", exc.axis, exc.field], "field": f"axes.{exc.axis}.{exc.field}",
             "reason": exc.reason, "type": "invalid_axis"}
    if exc.limit:
        entry["limit"] = exc.limit
    return _invalid(f"axes.{exc.axis}.{exc.field}: {exc.reason}", [entry])


def _point_errors(point: int, values: dict[str, Any], entries: list[dict[str, Any]],
                  axes: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """A point's problems, each saying which point and, where it is an axis's field, which axis."""
    out = []
    for entry in entries:
        field = str(entry.get("field", ""))
        axis = next((i for i, a in enumerate(axes) if field == a["path"] or field.endswith("." + a["path"])), None)
        where = ", ".join(f"{path}={value}" for path, value in values.items())
        out.append({**entry, "location": ["body", "axes", axis] if axis is not None else ["body", "base"],
                    "field": f"axes.{axis}.values" if axis is not None else f"base.{field}",
                    "reason": f"at point {point} ({where}): {entry.get('reason')}", "point": point})
    return out


def prepare_points(request: SweepRequest, catalog: Catalog, time_limit_s: float, max_points: int
                   ) -> tuple[list[dict[str, Any]], list[designs.PreparedDesign]]:
    """Resolve the axes, expand the grid and validate every point like a design request (422 problems)."""
    base = request.base.model_dump(mode="json", exclude_unset=True)
    if request.name is not None:
        base.setdefault("name", request.name)
    try:
        axes = sweeps.grid_axes([a.model_dump(exclude_none=True) for a in request.axes], max_points)
    except sweeps.AxisError as exc:
        raise _axis_problem(exc) from None
    prepared, errors = [], []
    for point, document in enumerate(sweeps.expand_axes(base, axes, max_points)):
        values = {a["path"]: sweeps.get_path(document, a["path"]) for a in axes}
        try:
            prepared.append(designs.prepare(DesignRequest.model_validate(document), catalog, time_limit_s))
        except ValidationError as exc:
            errors.extend(_point_errors(point, values, validation_errors(list(exc.errors())), axes))
        except LaunchError as exc:
            errors.extend(_point_errors(point, values, launch_problem(exc.reason, exc.message, exc.details)
                                        .errors or [{"field": "", "reason": exc.message}], axes))
        except Problem as exc:
            errors.extend(_point_errors(point, values, exc.errors or [{"field": "", "reason": exc.detail}], axes))
        if len(errors) >= MAX_LISTED_ERRORS:
            break
    if errors:
        raise _invalid(f"{len(errors)}{'+' if len(errors) >= MAX_LISTED_ERRORS else ''} problem(s) in the "
                       "sweep's points; nothing was queued: " + "; ".join(f"{e['field']}: {e['reason']}"
                                                                          for e in errors[:3]), errors)
    return axes, prepared


def accept(request: SweepRequest, catalog: Catalog, max_points: int, time_limit_s: float, created_by: str,
           drivername: str) -> batches.AcceptedBatch:
    """Validate every point and make the INSERT statements of the sweep, its batch and the batch's items: a solver
    worker's part of accepting a sweep, as :func:`app.services.batches.accept` is a batch's (a 10 000-point grid
    takes 3 s to validate); :func:`app.services.batches.store_accepted` writes them."""
    axes, prepared = prepare_points(request, catalog, time_limit_s, max_points)
    new = batches.new_batch(request.name, [case.request for case in prepared], created_by)
    sweep = Sweep(id=new.batch.id, created_at=new.batch.created_at, base=request.base.model_dump(mode="json"),
                  axes=axes)
    dialect = offline_dialect(drivername)
    batch_row, items = new.inserts(dialect)
    sweep_row = prepare_insert(dialect, Sweep.__table__,
                               [{column.name: getattr(sweep, column.name) for column in Sweep.__table__.columns}])
    document = _document(sweep, new.batch, batches.accepted(new.batch.total))
    document["created_at"] = served_instant(sweep.created_at)
    # The batch row before the sweep row that refers to it, and before its items.
    return batches.AcceptedBatch.of(as_served(SweepResponse, document), (batch_row, sweep_row, items))


def links(sweep_id: str, axes: list[dict[str, Any]]) -> dict[str, str]:
    base = f"{API_PREFIX}/{sweep_id}"
    x = axes[0]["path"]
    y = axes[1]["path"] if len(axes) > 1 else x
    return {"self": base, "results": f"{base}/results", "map": f"{base}/map.svg?x={x}&y={y}",
            "batch": f"{batches.API_PREFIX}/{sweep_id}", "designs": f"{designs.API_PREFIX}?batch_id={sweep_id}"}


def _sweep(session: Session, sweep_id: str) -> tuple[Sweep, Batch]:
    sweep = session.get(Sweep, sweep_id)
    batch = session.get(Batch, sweep_id)
    if sweep is None or batch is None:
        raise not_found("sweep", sweep_id)
    return sweep, batch


def _document(sweep: Sweep, batch: Batch, progress: dict[str, Any]) -> dict[str, Any]:
    return {"id": sweep.id, "kind": "sweep", "name": batch.name, "created_at": sweep.created_at, **progress,
            "axes": sweep.axes, "links": links(sweep.id, sweep.axes)}


def get(session: Session, sweep_id: str) -> dict[str, Any]:
    with read_transaction(session):
        sweep, batch = _sweep(session, sweep_id)
        return _document(sweep, batch, batches.progress(session, batch))


def results(session: Session, sweep_id: str) -> dict[str, Any]:
    """One row per point, in grid order: the axis values, then the inputs and key outputs.

    A finished sweep's table is kept (:data:`FINISHED_TABLE_ROWS`) and shared by its readers, who must not change
    it. Once no item is queued or running, nothing writes the sweep's items again (the dispatcher writes running
    items only, a cancel queued ones), and a case can only leave the sweep (deleted, never restored), so the count
    of its cases still there names its table. The count is read before the table: a case deleted in between
    leaves the table newer than its key, never older, and the next read's key is the new count.
    """
    with read_transaction(session):
        sweep, batch = _sweep(session, sweep_id)
        axes, name = sweep.axes, batch.name
        key = _finished_key(session, sweep_id)
    table = _finished_tables.get(key) if key is not None else None
    if table is None:
        _, found = batches.cases(session, sweep_id)
        rows = sweeps.sweep_rows(axes, found)
        table = {"sweep_id": sweep_id, "name": name, "axes": axes, "columns": sweeps.columns_of(rows), "rows": rows}
        if key is not None:
            _finished_tables.put(key, table)
    return table


def _finished_key(session: Session, sweep_id: str) -> tuple[str, str, int] | None:
    """(the database, the sweep, how many of its cases are still there) for a finished sweep; None while any of
    its items is queued or running."""
    unfinished, cases_there = session.execute(
        select(func.count(case((BatchItem.status.in_(UNFINISHED_STATUSES), 1))), func.count(DesignCase.id))
        .select_from(BatchItem)
        .outerjoin(DesignCase, (DesignCase.id == BatchItem.design_id) & DesignCase.deleted_at.is_(None))
        .where(BatchItem.batch_id == sweep_id)).one()
    if unfinished:
        return None
    return session.get_bind().url.render_as_string(hide_password=True), sweep_id, cases_there
