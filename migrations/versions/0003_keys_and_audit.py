"""API keys, the audit log, who created each row, soft deletes, and cord approval.

Revision ID: 0003
Revises: 0002
Create Date: 2026-12-14

Rows stored before keys existed were made by the one local user: their
``created_by`` is ``anonymous`` (the server default). Cords added before
approval existed are left unapproved: they stay visible to the anonymous
user who added them, and an admin approves those others may use.
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0003"
down_revision: str | None = "0002"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

#: Tables whose rows are soft-deleted, and tables that record who created each row.
_SOFT_DELETED = ("user_cords", "designs", "robust_designs")
_CREATED_BY = ("user_cords", "simulations", "designs", "robust_designs", "batches")


def _timestamp(name: str, nullable: bool = False) -> sa.Column:
    return sa.Column(name, sa.DateTime(timezone=True), nullable=nullable)


def _actor(name: str, nullable: bool = True) -> sa.Column:
    if nullable:
        return sa.Column(name, sa.String(64), nullable=True)
    return sa.Column(name, sa.String(64), nullable=False, server_default="anonymous")


def upgrade() -> None:
    op.create_table(
        "api_keys",
        sa.Column("id", sa.String(12), nullable=False),
        sa.Column("name", sa.String(100), nullable=False),
        sa.Column("role", sa.String(16), nullable=False),
        sa.Column("salt", sa.String(32), nullable=False),
        sa.Column("digest", sa.String(64), nullable=False),
        _timestamp("created_at"),
        _actor("created_by", nullable=False),
        _timestamp("revoked_at", nullable=True),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_api_keys")),
    )
    op.create_table(
        "audit_log",
        sa.Column("id", sa.String(36), nullable=False),
        _timestamp("at"),
        sa.Column("actor", sa.String(64), nullable=False),
        sa.Column("action", sa.String(32), nullable=False),
        sa.Column("resource", sa.String(32), nullable=False),
        sa.Column("resource_id", sa.String(100), nullable=False),
        sa.Column("detail", sa.JSON(), nullable=True),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_audit_log")),
    )
    op.create_index("ix_audit_log_at_id", "audit_log", ["at", "id"])
    for table in _CREATED_BY:
        with op.batch_alter_table(table) as batch:
            batch.add_column(_actor("created_by", nullable=False))
            if table in _SOFT_DELETED:
                batch.add_column(_timestamp("deleted_at", nullable=True))
                batch.add_column(_actor("deleted_by"))
            if table == "user_cords":
                batch.add_column(_timestamp("approved_at", nullable=True))
                batch.add_column(_actor("approved_by"))


def downgrade() -> None:
    for table in _CREATED_BY:
        with op.batch_alter_table(table) as batch:
            if table == "user_cords":
                batch.drop_column("approved_by")
                batch.drop_column("approved_at")
            if table in _SOFT_DELETED:
                batch.drop_column("deleted_by")
                batch.drop_column("deleted_at")
            batch.drop_column("created_by")
    op.drop_index("ix_audit_log_at_id", table_name="audit_log")
    op.drop_table("audit_log")
    op.drop_table("api_keys")
