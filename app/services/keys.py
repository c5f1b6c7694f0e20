"""API keys (made, listed, revoked, checked) and the audit log.

A key's secret is shown once, when it is made; the database keeps only its
salted digest (:mod:`app.core.auth`). Every key ever made counts for
:func:`any_key_exists`: a server that has had keys never falls back to
running open because its keys were revoked.
"""

from __future__ import annotations

from typing import Any

from sqlalchemy import select
from sqlalchemy.orm import Session

from app.core import auth
from app.core.db import LoopReader, read_transaction, write_transaction
from app.core.errors import not_found
from app.models import ApiKey, AuditRecord, utc_now

API_PREFIX = "/api/v1/keys"
MAX_AUDIT_PAGE = 200


def any_key_exists(session: Session) -> bool:
    with read_transaction(session):
        return session.scalar(select(ApiKey.id).limit(1)) is not None


class KeyProbe:
    """Whether any key exists in an SQLite file, and whose a presented key is, read on the event loop
    (:class:`app.core.db.LoopReader`).

    A server running open asks on every request, so a key made meanwhile with the CLI closes it at once.
    ``None`` when it cannot tell (the file is busy or missing): ask :func:`any_key_exists` then.
    """

    _SQL = f"SELECT 1 FROM {ApiKey.__tablename__} LIMIT 1"
    _KEY_SQL = f"SELECT id, name, role, salt, digest, revoked_at FROM {ApiKey.__tablename__} WHERE id = ?"

    def __init__(self, reader: LoopReader) -> None:
        self._reader = reader

    @classmethod
    def for_url(cls, url: str) -> "KeyProbe | None":
        """A probe of the database at ``url``; None unless it is an SQLite file."""
        reader = LoopReader.for_url(url)
        return None if reader is None else cls(reader)

    def keys_exist(self) -> bool | None:
        rows = self._reader.rows(self._SQL)
        return None if rows is None else bool(rows)

    def principal_of(self, presented: str) -> tuple[bool, auth.Principal | None]:
        """(whether it could tell, :func:`authenticate`'s answer): a key presented on every request is checked on
        the event loop, not in a thread through a session."""
        parts = auth.split_key(presented)
        if parts is None:
            return True, None
        rows = self._reader.rows(self._KEY_SQL, (parts[0],))
        if rows is None:
            return False, None
        return True, (_principal(*rows[0], secret=parts[1]) if rows else None)


def key_document(row: ApiKey) -> dict[str, Any]:
    return {"id": row.id, "kind": "api_key", "name": row.name, "role": row.role, "created_at": row.created_at,
            "created_by": row.created_by, "revoked_at": row.revoked_at}


def audit(session: Session, action: str, resource: str, resource_id: str, **detail: Any) -> None:
    """Record ``action`` on a resource by the current caller (inside the caller's write transaction)."""
    session.add(AuditRecord(action=action, resource=resource, resource_id=resource_id, detail=detail or None))


def create(session: Session, role: auth.Role, name: str) -> dict[str, Any]:
    """Make a key; the answer holds the secret ``key``, which is never shown again."""
    made = auth.new_key()
    with write_transaction(session):
        row = ApiKey(id=made.key_id, name=name, role=auth.Role(role).value, salt=made.salt, digest=made.digest)
        session.add(row)
        session.flush()
        audit(session, "create", "api_key", made.key_id, role=row.role, name=name)
    return {**key_document(row), "key": made.secret_key}


def list_keys(session: Session) -> dict[str, Any]:
    with read_transaction(session):
        rows = session.scalars(select(ApiKey).order_by(ApiKey.created_at, ApiKey.id)).all()
    return {"items": [key_document(row) for row in rows], "total": len(rows)}


def revoke(session: Session, key_id: str) -> None:
    with write_transaction(session):
        row = session.get(ApiKey, key_id)
        if row is None or row.revoked_at is not None:
            raise not_found("active API key", key_id)
        row.revoked_at = utc_now()
        audit(session, "revoke", "api_key", key_id)


def authenticate(session: Session, presented: str) -> auth.Principal | None:
    """The principal of a presented key, or None when it is malformed, unknown, revoked or wrong."""
    parts = auth.split_key(presented)
    if parts is None:
        return None
    key_id, secret = parts
    with read_transaction(session):
        row = session.get(ApiKey, key_id)
    if row is None:
        return None
    return _principal(row.id, row.name, row.role, row.salt, row.digest, row.revoked_at, secret=secret)


def _principal(key_id: str, name: str, role: str, salt: str, digest: str, revoked_at: Any, *,
               secret: str) -> auth.Principal | None:
    """The principal of a stored key's fields, if it is not revoked and ``secret`` is its secret."""
    if revoked_at is not None or not auth.matches(salt, digest, secret):
        return None
    return auth.Principal(key_id, name, auth.Role(role))


def audit_page(session: Session, limit: int, offset: int) -> dict[str, Any]:
    with read_transaction(session):
        rows = session.scalars(select(AuditRecord).order_by(AuditRecord.at.desc(), AuditRecord.id.desc())
                               .limit(limit).offset(offset)).all()
    return {"items": [{"id": r.id, "at": r.at, "actor": r.actor, "action": r.action, "resource": r.resource,
                       "resource_id": r.resource_id, "detail": r.detail} for r in rows],
            "limit": limit, "offset": offset}
