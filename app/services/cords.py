"""The catalogue as the service sees it: built-in (+ CATAPULT_USER_CORDS file) cords and those users added.

Added cords live in the database (the validated entry as JSON) and are
merged with the base catalogue for each request, so every server sharing a
database sees the same catalogue.
"""

from __future__ import annotations

import logging
from typing import Any

from catalog.loader import Catalog, DuplicateCordError, cord_spec_from_api_dict, load_catalog
from catalog.schema import CordSpec, CordSpecError
from sqlalchemy import select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from app.core.db import read_transaction, write_transaction
from app.core.errors import Problem
from app.models import UserCord

log = logging.getLogger(__name__)

ADDED_ORIGIN = "added with POST /api/v1/cords"
MEASURED_ORIGIN = "fitted to tensile tests with POST /api/v1/cord-tests"


def base_catalog(user_cords_path: str | None) -> Catalog:
    """Built-in cords plus the user's cord file, read once at start (a bad file stops the start)."""
    return load_catalog(user_cords_path, use_env=False)


def _merge(base: Catalog, stored: list[UserCord]) -> Catalog:
    """The base catalogue plus the stored cords. A stored cord whose id the base has taken since (a new built-in
    or user-file entry), or that today's rules refuse, is left out with a warning rather than failing requests."""
    catalog = base.copy()
    for row in stored:
        try:
            spec = CordSpec.from_dict(row.spec, origin=f"stored cord {row.id}")
            catalog.add(spec, origin=MEASURED_ORIGIN if spec.sources["loading"].status == "measured" else ADDED_ORIGIN)
        except (DuplicateCordError, CordSpecError) as exc:
            log.warning("stored cord %s left out of the catalogue: %s", row.id, exc)
    return catalog


def catalog_for(session: Session, base: Catalog) -> Catalog:
    """The catalogue now: the base plus every stored cord (one read transaction)."""
    with read_transaction(session):
        stored = list(session.scalars(select(UserCord).order_by(UserCord.created_at, UserCord.id)))
    return _merge(base, stored)


def cord_entry(catalog: Catalog, cord_id: str) -> dict[str, Any]:
    """One cord as GET /api/v1/cords/{id} shows it: curve, limits, sources, builtin."""
    entry = catalog.api_dict(cord_id)
    entry["origin"] = catalog.origin(cord_id)
    return entry


def _invalid_cord(exc: CordSpecError) -> Problem:
    errors = [{"location": ["body", *e["loc"]], "field": e["field"] or "body", "reason": e["msg"],
               "type": "invalid_cord"} for e in exc.errors]
    return Problem(422, str(exc), slug="validation-error", title="The cord is not valid", errors=errors)


def _conflict(cord_id: str, where: str) -> Problem:
    return Problem(409, f"cord id {cord_id!r} is already in the catalogue ({where}): ids must be unique; "
                        "choose another id", slug="conflict", title="Cord id already taken", cord_id=cord_id)


def add_cord(session: Session, base: Catalog, body: dict[str, Any]) -> dict[str, Any]:
    """Validate and store a user's cord; 422 when invalid, 409 when the id is taken."""
    try:
        spec = cord_spec_from_api_dict(body)
    except CordSpecError as exc:
        raise _invalid_cord(exc) from None
    if spec.id in base:
        raise _conflict(spec.id, base.origin(spec.id))
    try:
        with write_transaction(session):
            if session.get(UserCord, spec.id) is not None:
                raise _conflict(spec.id, ADDED_ORIGIN)
            session.add(UserCord(id=spec.id, spec=spec.to_dict()))
    except IntegrityError:                  # a concurrent POST of the same id won (PostgreSQL)
        raise _conflict(spec.id, ADDED_ORIGIN) from None
    catalog = base.copy()
    try:
        catalog.add(spec, origin=ADDED_ORIGIN)
    except DuplicateCordError as exc:       # pragma: no cover - checked above
        raise _conflict(spec.id, exc.existing_origin) from None
    return cord_entry(catalog, spec.id)
