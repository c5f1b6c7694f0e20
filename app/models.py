"""Database tables (SQLAlchemy 2 typed declarative). Portable: SQLite and PostgreSQL.

Requests and answers are stored as JSON documents exactly as the API sent
them, so a stored case reads back the same however the code evolves.
"""

from __future__ import annotations

import uuid
from datetime import datetime, timezone
from typing import Any

from sqlalchemy import JSON, DateTime, Float, ForeignKey, Index, Integer, MetaData, String, Text, UniqueConstraint
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column, relationship
from sqlalchemy.types import TypeDecorator

from app.core.auth import current_actor

NAMING_CONVENTION = {
    "ix": "ix_%(column_0_label)s",
    "uq": "uq_%(table_name)s_%(column_0_name)s",
    "ck": "ck_%(table_name)s_%(constraint_name)s",
    "fk": "fk_%(table_name)s_%(column_0_name)s_%(referred_table_name)s",
    "pk": "pk_%(table_name)s",
}


def utc_now() -> datetime:
    return datetime.now(timezone.utc)


def new_id() -> str:
    return str(uuid.uuid4())


def created_by_column() -> Mapped[str]:
    """Who created the row: the caller's key id, or ``anonymous`` on an open server."""
    return mapped_column(String(64), default=current_actor, server_default="anonymous")


class UtcDateTime(TypeDecorator[datetime]):
    """A timezone-aware UTC timestamp on every backend (SQLite stores it naive, in UTC)."""

    impl = DateTime(timezone=True)
    cache_ok = True

    def process_bind_param(self, value: datetime | None, dialect) -> datetime | None:
        if value is None:
            return None
        if value.tzinfo is None:
            raise ValueError("timestamps must be timezone-aware")
        value = value.astimezone(timezone.utc)
        return value.replace(tzinfo=None) if dialect.name == "sqlite" else value

    def process_result_value(self, value: datetime | None, dialect) -> datetime | None:
        if value is None:
            return None
        return value.replace(tzinfo=timezone.utc) if value.tzinfo is None else value.astimezone(timezone.utc)


class Base(DeclarativeBase):
    metadata = MetaData(naming_convention=NAMING_CONVENTION)
    type_annotation_map = {dict[str, Any]: JSON, list[Any]: JSON, datetime: UtcDateTime}


class UserCord(Base):
    """A cord a user added with POST /api/v1/cords (the validated spec, as JSON)."""

    __tablename__ = "user_cords"

    id: Mapped[str] = mapped_column(String(100), primary_key=True)
    created_at: Mapped[datetime] = mapped_column(default=utc_now)
    spec: Mapped[dict[str, Any]]
    created_by: Mapped[str] = created_by_column()
    approved_at: Mapped[datetime | None]
    approved_by: Mapped[str | None] = mapped_column(String(64))
    deleted_at: Mapped[datetime | None]
    deleted_by: Mapped[str | None] = mapped_column(String(64))


class SimulationRecord(Base):
    """One POST /api/v1/simulations: request, answer and time histories."""

    __tablename__ = "simulations"

    id: Mapped[str] = mapped_column(String(36), primary_key=True, default=new_id)
    created_at: Mapped[datetime] = mapped_column(default=utc_now, index=True)
    request: Mapped[dict[str, Any]]
    response: Mapped[dict[str, Any]]
    trajectory: Mapped[dict[str, Any]]
    created_by: Mapped[str] = created_by_column()


class StoredCase:
    """The columns of a stored case: the request with defaults filled and the answer, as answered."""

    id: Mapped[str] = mapped_column(String(36), primary_key=True, default=new_id)
    created_at: Mapped[datetime] = mapped_column(default=utc_now)
    name: Mapped[str | None] = mapped_column(String(200))
    status: Mapped[str] = mapped_column(String(16))
    request: Mapped[dict[str, Any]]
    response: Mapped[dict[str, Any]]
    created_by: Mapped[str] = created_by_column()
    #: Soft delete: a deleted case is gone from every read; the audit log says who deleted it.
    deleted_at: Mapped[datetime | None]
    deleted_by: Mapped[str | None] = mapped_column(String(64))


class DesignCase(StoredCase, Base):
    """One sizing run: the request with defaults filled, the answer, and the best design's time histories."""

    __tablename__ = "designs"
    __table_args__ = (Index("ix_designs_created_at_id", "created_at", "id"),)

    trajectory: Mapped[dict[str, Any] | None]
    #: The fingerprint of the response model ``response`` was stored under (:func:`app.schemas.base.served_form`):
    #: a read sends the stored JSON as it is when it is the current one. None: stored before it was kept.
    served_form: Mapped[str | None] = mapped_column(String(32))


class Batch(Base):
    """A set of design cases run in the background."""

    __tablename__ = "batches"

    id: Mapped[str] = mapped_column(String(36), primary_key=True, default=new_id)
    created_at: Mapped[datetime] = mapped_column(default=utc_now)
    name: Mapped[str | None] = mapped_column(String(200))
    total: Mapped[int] = mapped_column(Integer)
    created_by: Mapped[str] = created_by_column()
    items: Mapped[list[BatchItem]] = relationship(
        back_populates="batch", order_by="BatchItem.position", cascade="all, delete-orphan")


class BatchItem(Base):
    """One case of a batch and where it is: queued → running → succeeded | failed.

    A running item belongs to the server named in ``claimed_by`` until
    ``lease_expires_at``; the owner renews the lease while it solves, so an
    item whose lease ran out was left by a server that died.
    """

    __tablename__ = "batch_items"
    __table_args__ = (
        UniqueConstraint("batch_id", "position"),
        Index("ix_batch_items_status_created_at", "status", "created_at"),
    )

    id: Mapped[str] = mapped_column(String(36), primary_key=True, default=new_id)
    batch_id: Mapped[str] = mapped_column(ForeignKey("batches.id", ondelete="CASCADE"), index=True)
    position: Mapped[int] = mapped_column(Integer)
    status: Mapped[str] = mapped_column(String(16), default="queued")
    request: Mapped[dict[str, Any]]
    design_id: Mapped[str | None] = mapped_column(ForeignKey("designs.id", ondelete="SET NULL"))
    error: Mapped[dict[str, Any] | None]
    attempts: Mapped[int] = mapped_column(Integer, default=0)
    claimed_by: Mapped[str | None] = mapped_column(String(64))
    lease_expires_at: Mapped[datetime | None]
    created_at: Mapped[datetime] = mapped_column(default=utc_now)
    started_at: Mapped[datetime | None]
    finished_at: Mapped[datetime | None]
    batch: Mapped[Batch] = relationship(back_populates="items")


class FieldResult(Base):
    """A field tool computed for a stored design (setting chart, its SVG, sensitivities, engine-out).

    One row per (design, tool, parameters): written whole once, then read back
    as computed; deleted with its design.
    """

    __tablename__ = "field_results"
    __table_args__ = (UniqueConstraint("design_id", "kind", "params_key"),)

    id: Mapped[str] = mapped_column(String(36), primary_key=True, default=new_id)
    design_id: Mapped[str] = mapped_column(ForeignKey("designs.id", ondelete="CASCADE"))
    kind: Mapped[str] = mapped_column(String(32))
    params_key: Mapped[str] = mapped_column(String(64))
    created_at: Mapped[datetime] = mapped_column(default=utc_now)
    params: Mapped[dict[str, Any]]
    result: Mapped[dict[str, Any]]


class RobustDesignCase(StoredCase, Base):
    """One robust sizing run (POST /api/v1/designs/robust): request with defaults filled, and the answer."""

    __tablename__ = "robust_designs"
    __table_args__ = (Index("ix_robust_designs_created_at_id", "created_at", "id"),)


class TradeStudy(StoredCase, Base):
    """One launcher-type trade study (POST /api/v1/trade-studies): the request as understood, and the answer."""

    __tablename__ = "trade_studies"
    __table_args__ = (Index("ix_trade_studies_created_at_id", "created_at", "id"),)


class ApiKey(Base):
    """An API key: its public id, label and role; the secret only as a salted HMAC-SHA-256 digest."""

    __tablename__ = "api_keys"

    id: Mapped[str] = mapped_column(String(12), primary_key=True)
    name: Mapped[str] = mapped_column(String(100))
    role: Mapped[str] = mapped_column(String(16))
    salt: Mapped[str] = mapped_column(String(32))
    digest: Mapped[str] = mapped_column(String(64))
    created_at: Mapped[datetime] = mapped_column(default=utc_now)
    created_by: Mapped[str] = created_by_column()
    revoked_at: Mapped[datetime | None]


class AuditRecord(Base):
    """Who did what to which resource, and when (deletes, approvals, keys made and revoked)."""

    __tablename__ = "audit_log"
    __table_args__ = (Index("ix_audit_log_at_id", "at", "id"),)

    id: Mapped[str] = mapped_column(String(36), primary_key=True, default=new_id)
    at: Mapped[datetime] = mapped_column(default=utc_now)
    actor: Mapped[str] = mapped_column(String(64), default=current_actor)
    action: Mapped[str] = mapped_column(String(32))
    resource: Mapped[str] = mapped_column(String(32))
    resource_id: Mapped[str] = mapped_column(String(100))
    detail: Mapped[dict[str, Any] | None]


class CordTest(Base):
    """One tensile test of a cord specimen (POST /api/v1/cord-tests): the samples as given, the fit and the answer.

    The cord entry it made (or refined, with a test at another temperature) is a ``user_cords`` row.
    """

    __tablename__ = "cord_tests"
    __table_args__ = (Index("ix_cord_tests_cord_id_created_at", "cord_id", "created_at"),)

    id: Mapped[str] = mapped_column(String(36), primary_key=True, default=new_id)
    cord_id: Mapped[str] = mapped_column(String(100))
    created_at: Mapped[datetime] = mapped_column(default=utc_now)
    temperature_c: Mapped[float] = mapped_column(Float)
    request: Mapped[dict[str, Any]]
    raw_text: Mapped[str | None] = mapped_column(Text)
    fit: Mapped[dict[str, Any]]
    response: Mapped[dict[str, Any]]


class CalibrationRecord(Base):
    """One POST /api/v1/calibrations: the request with defaults filled, the answer, and what its plot draws."""

    __tablename__ = "calibrations"

    id: Mapped[str] = mapped_column(String(36), primary_key=True, default=new_id)
    created_at: Mapped[datetime] = mapped_column(default=utc_now, index=True)
    name: Mapped[str | None] = mapped_column(String(200))
    cord_id: Mapped[str] = mapped_column(String(100))
    request: Mapped[dict[str, Any]]
    response: Mapped[dict[str, Any]]
    plot: Mapped[dict[str, Any]]
class Sweep(Base):
    """A design-space sweep: a base design request and its axes, run as the batch of the same id.

    The grid's points are that batch's items, in grid order (the first axis varying slowest).
    """

    __tablename__ = "sweeps"

    id: Mapped[str] = mapped_column(String(36), ForeignKey("batches.id", ondelete="CASCADE"), primary_key=True)
    created_at: Mapped[datetime] = mapped_column(default=utc_now)
    base: Mapped[dict[str, Any]]
    axes: Mapped[list[Any]]
