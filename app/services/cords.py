"""The catalogue as the service sees it: built-in (+ CATAPULT_USER_CORDS file) cords and those users added.

Added cords live in the database (the validated entry as JSON) and are
merged with the base catalogue for each request, so every server sharing a
database sees the same catalogue. Who sees an added cord: its owner (the key
that added it) always; everyone once an admin has approved it; admins, in
the cord listings, while it awaits approval. Every answer says which
(``provenance``: built-in, user-approved, user-own, user-pending).
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass
from typing import Any

from catalog.bounded_cache import BoundedCache
from catalog.loader import Catalog, DuplicateCordError, load_catalog
from catalog.schema import CordSpec, CordSpecError
from sqlalchemy import Text, cast, select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session
from starlette.concurrency import run_in_threadpool

from app.core.auth import current_actor
from app.core.db import LoopReader, read_transaction, write_transaction
from app.core.errors import Problem, not_found
from app.models import UserCord, utc_now
from app.services import keys
from app.services.cord_shape import cord_api_dict, cord_spec_from_api_dict

log = logging.getLogger(__name__)

APPROVED_ORIGIN = "added with POST /api/v1/cords, approved by an admin"
OWN_ORIGIN = "added with POST /api/v1/cords by the caller, not approved: no one else sees it"
PENDING_ORIGIN = "added with POST /api/v1/cords by another user, awaiting an admin's approval"
_PROVENANCE = {APPROVED_ORIGIN: "user-approved", OWN_ORIGIN: "user-own", PENDING_ORIGIN: "user-pending"}
ADDED_ORIGIN = "added with POST /api/v1/cords"
MEASURED_ORIGIN = "fitted to tensile tests with POST /api/v1/cord-tests"


def base_catalog(user_cords_path: str | None) -> Catalog:
    """Built-in cords plus the user's cord file, read once at start (a bad file stops the start)."""
    return load_catalog(user_cords_path, use_env=False)


@dataclass(frozen=True)
class _StoredEntry:
    """What the catalogue needs of a stored cord that is not deleted: who sees it, and its entry as stored."""

    id: str
    created_by: str
    approved: bool
    spec_json: str       # the JSON text as the database holds it: the cache's key, decoded only to build


def _origin(entry: _StoredEntry, actor: str, pending: bool) -> str | None:
    """How ``actor`` sees a stored cord (its catalogue origin), or None when they do not see it."""
    if entry.approved:
        return APPROVED_ORIGIN
    if entry.created_by == actor:
        return OWN_ORIGIN
    return PENDING_ORIGIN if pending else None


#: Merged catalogues kept (one per base catalogue and set of visible stored entries).
MERGED_CACHE_SIZE = 32


class _MergedCatalogs:
    """The base catalogue plus stored cords, built once per version of what is stored and reused.

    Validating a stored entry and building its curves costs about 3 ms a cord, on every request that
    reads the catalogue. The key is the stored entries themselves (id, origin and the JSON text as
    stored, read as text so that a hit decodes nothing): a cord test that rewrites an entry, an
    approval or a deletion changes it, so a stale catalogue is never served, and every server sharing
    a database sees the same. Callers get a copy (cheap: the cords are immutable), so none can change
    another's.
    """

    def __init__(self, size: int):
        self._built: BoundedCache[tuple, _Built] = BoundedCache(size)

    @staticmethod
    def _key(base: Catalog, stored: list[tuple[_StoredEntry, str]]) -> tuple:
        return id(base), tuple((entry.id, origin, entry.spec_json) for entry, origin in stored)

    def _hit(self, key: tuple, base: Catalog) -> Catalog | None:
        hit = self._built.get(key)
        return hit.catalog.copy() if hit is not None and hit.base is base else None

    def cached(self, base: Catalog, stored: list[tuple[_StoredEntry, str]]) -> Catalog | None:
        """A copy of the merged catalogue if it is built already, else None (nothing is built)."""
        return self._hit(self._key(base, stored), base)

    def get(self, base: Catalog, stored: list[tuple[_StoredEntry, str]]) -> Catalog:
        key = self._key(base, stored)
        hit = self._hit(key, base)
        if hit is not None:
            return hit
        merged = _merge(base, stored)
        self._built.put(key, _Built(base, merged))
        return merged.copy()


@dataclass(frozen=True)
class _Built:
    base: Catalog        # held so that the id in the key cannot be reused by another base while cached
    catalog: Catalog


_merged = _MergedCatalogs(MERGED_CACHE_SIZE)


def _merge(base: Catalog, stored: list[tuple[_StoredEntry, str]]) -> Catalog:
    """The base catalogue plus the stored cords. A stored cord whose id the base has taken since (a new built-in
    or user-file entry), or that today's rules refuse, is left out with a warning rather than failing requests."""
    catalog = base.copy()
    for entry, origin in stored:
        try:
            catalog.add(CordSpec.from_dict(json.loads(entry.spec_json), origin=f"stored cord {entry.id}"),
                        origin=origin)
        except (DuplicateCordError, CordSpecError) as exc:
            log.warning("stored cord %s left out of the catalogue: %s", entry.id, exc)
    return catalog


def _stored_rows(session: Session) -> list[UserCord]:
    with read_transaction(session):
        return list(session.scalars(select(UserCord).where(UserCord.deleted_at.is_(None))
                                    .order_by(UserCord.created_at, UserCord.id)))


#: The stored cords not deleted, oldest first, with their entries as JSON text. Built once: constructing the
#: statement on each read cost more than running it.
_STORED_ENTRIES = (select(UserCord.id, UserCord.created_by, UserCord.approved_at.is_not(None),
                          cast(UserCord.spec, Text))
                   .where(UserCord.deleted_at.is_(None)).order_by(UserCord.created_at, UserCord.id))


#: The same statement as SQLite runs it, for :class:`app.core.db.LoopReader` (it has no parameters).
_STORED_ENTRIES_SQL = LoopReader.sql(_STORED_ENTRIES)


def _entries(rows) -> list[_StoredEntry]:
    return [_StoredEntry(cord_id, created_by, bool(approved), spec_json)
            for cord_id, created_by, approved, spec_json in rows]


def _stored_entries(session: Session) -> list[_StoredEntry]:
    """The stored cords not deleted, oldest first, with their entries as JSON text (no ORM objects, no decoding)."""
    with read_transaction(session):
        return _entries(session.execute(_STORED_ENTRIES).all())


def _visible(entries: list[_StoredEntry], pending: bool) -> list[tuple[_StoredEntry, str]]:
    """The stored cords the caller sees, each with its origin."""
    actor = current_actor()
    return [(entry, origin) for entry in entries for origin in [_origin(entry, actor, pending)] if origin]


def catalog_for(session: Session, base: Catalog, *, pending: bool = False) -> Catalog:
    """The catalogue as the caller sees it now: the base, approved cords, the caller's own, and (``pending``, for
    an admin's listing) the cords awaiting approval. Searches never take ``pending``."""
    return _merged.get(base, _visible(_stored_entries(session), pending))


async def catalog_now(session: Session, base: Catalog, reader: LoopReader | None) -> Catalog:
    """:func:`catalog_for` from the event loop: the stored entries read on the loop by ``reader`` (an SQLite
    file) and the merged catalogue taken from the cache; a read the reader cannot make now, another database,
    or a catalogue not yet built (validating stored cords takes milliseconds) go to a thread."""
    rows = reader.rows(_STORED_ENTRIES_SQL) if reader is not None else None
    if rows is None:
        return await run_in_threadpool(catalog_for, session, base)
    visible = _visible(_entries(rows), pending=False)
    hit = _merged.cached(base, visible)
    return hit if hit is not None else await run_in_threadpool(_merged.get, base, visible)


def provenance(catalog: Catalog, cord_id: str) -> str:
    """built-in, user-approved, user-own or user-pending."""
    return _PROVENANCE.get(catalog.origin(cord_id), "built-in")


def cord_entry(catalog: Catalog, cord_id: str, row: UserCord | None = None) -> dict[str, Any]:
    """One cord as GET /api/v1/cords/{id} shows it: curve, limits, sources, builtin, provenance."""
    entry = cord_api_dict(catalog, cord_id)
    entry["origin"] = catalog.origin(cord_id)
    entry["provenance"] = provenance(catalog, cord_id)
    if row is not None:
        entry["created_by"], entry["approved_by"] = row.created_by, row.approved_by
    return entry


def entries(session: Session, base: Catalog, pending: bool) -> list[dict[str, Any]]:
    """Every cord the caller sees, each with who added and approved it where a user did."""
    rows = {row.id: row for row in _stored_rows(session)}
    catalog = catalog_for(session, base, pending=pending)
    return [cord_entry(catalog, cord_id, rows.get(cord_id)) for cord_id in catalog.ids]


def entry(session: Session, base: Catalog, cord_id: str, pending: bool) -> dict[str, Any]:
    catalog = catalog_for(session, base, pending=pending)
    if cord_id not in catalog:
        raise not_found("cord", cord_id)
    with read_transaction(session):
        row = session.get(UserCord, cord_id)
    return cord_entry(catalog, cord_id, row)


def _stored_cord(session: Session, base: Catalog, cord_id: str, doing: str) -> UserCord:
    """The live stored cord ``cord_id`` (inside a write transaction); 409 for a built-in one, 404 for none."""
    if cord_id in base:
        raise Problem(409, f"cord {cord_id!r} is built in ({base.origin(cord_id)}): only cords users added can be "
                           f"{doing}", slug="conflict", title="A built-in cord", cord_id=cord_id)
    row = session.get(UserCord, cord_id)
    if row is None or row.deleted_at is not None:
        raise not_found("added cord", cord_id)
    return row


def approve(session: Session, base: Catalog, cord_id: str) -> dict[str, Any]:
    """An admin approves an added cord: from now on everyone's default searches may use it (audited)."""
    with write_transaction(session):
        row = _stored_cord(session, base, cord_id, "approved")
        if row.approved_at is None:
            row.approved_at, row.approved_by = utc_now(), current_actor()
            keys.audit(session, "approve", "cord", cord_id, owner=row.created_by)
    return entry(session, base, cord_id, pending=True)


def delete(session: Session, base: Catalog, cord_id: str) -> None:
    """Soft delete an added cord (audited): it leaves the catalogue; cases that used it keep their figures."""
    with write_transaction(session):
        row = _stored_cord(session, base, cord_id, "deleted")
        row.deleted_at, row.deleted_by = utc_now(), current_actor()
        keys.audit(session, "delete", "cord", cord_id, owner=row.created_by)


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
            existing = session.get(UserCord, spec.id)
            if existing is not None:
                raise _conflict(spec.id, "a cord added with POST /api/v1/cords"
                                         + (", since deleted" if existing.deleted_at else ""))
            row = UserCord(id=spec.id, spec=spec.to_dict(), created_by=current_actor())
            session.add(row)
    except IntegrityError:                  # a concurrent POST of the same id won (PostgreSQL)
        raise _conflict(spec.id, "a cord added with POST /api/v1/cords") from None
    catalog = base.copy()
    try:
        catalog.add(spec, origin=OWN_ORIGIN)
    except DuplicateCordError as exc:       # pragma: no cover - checked above
        raise _conflict(spec.id, exc.existing_origin) from None
    return cord_entry(catalog, spec.id, row)
