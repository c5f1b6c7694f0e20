"""Initial schema: user cords, simulations, design cases, batches and their items.

Revision ID: 0001
Revises:
Create Date: 2026-12-13

Timestamps are stored as UTC (``DateTime(timezone=True)``; SQLite keeps them
naive, app.models.UtcDateTime reads them back as UTC). Migrations do not
import the models, so they keep describing the schema as it was.
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0001"
down_revision: str | None = None
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def _timestamp(name: str, nullable: bool = False) -> sa.Column:
    return sa.Column(name, sa.DateTime(timezone=True), nullable=nullable)


def upgrade() -> None:
    op.create_table(
        "user_cords",
        sa.Column("id", sa.String(100), nullable=False),
        _timestamp("created_at"),
        sa.Column("spec", sa.JSON(), nullable=False),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_user_cords")),
    )
    op.create_table(
        "simulations",
        sa.Column("id", sa.String(36), nullable=False),
        _timestamp("created_at"),
        sa.Column("request", sa.JSON(), nullable=False),
        sa.Column("response", sa.JSON(), nullable=False),
        sa.Column("trajectory", sa.JSON(), nullable=False),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_simulations")),
    )
    op.create_index(op.f("ix_simulations_created_at"), "simulations", ["created_at"])
    op.create_table(
        "designs",
        sa.Column("id", sa.String(36), nullable=False),
        _timestamp("created_at"),
        sa.Column("name", sa.String(200), nullable=True),
        sa.Column("status", sa.String(16), nullable=False),
        sa.Column("request", sa.JSON(), nullable=False),
        sa.Column("response", sa.JSON(), nullable=False),
        sa.Column("trajectory", sa.JSON(), nullable=True),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_designs")),
    )
    op.create_index("ix_designs_created_at_id", "designs", ["created_at", "id"])
    op.create_table(
        "batches",
        sa.Column("id", sa.String(36), nullable=False),
        _timestamp("created_at"),
        sa.Column("name", sa.String(200), nullable=True),
        sa.Column("total", sa.Integer(), nullable=False),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_batches")),
    )
    op.create_table(
        "batch_items",
        sa.Column("id", sa.String(36), nullable=False),
        sa.Column("batch_id", sa.String(36), nullable=False),
        sa.Column("position", sa.Integer(), nullable=False),
        sa.Column("status", sa.String(16), nullable=False),
        sa.Column("request", sa.JSON(), nullable=False),
        sa.Column("design_id", sa.String(36), nullable=True),
        sa.Column("error", sa.JSON(), nullable=True),
        sa.Column("attempts", sa.Integer(), nullable=False),
        sa.Column("claimed_by", sa.String(64), nullable=True),
        _timestamp("lease_expires_at", nullable=True),
        _timestamp("created_at"),
        _timestamp("started_at", nullable=True),
        _timestamp("finished_at", nullable=True),
        sa.ForeignKeyConstraint(["batch_id"], ["batches.id"], name=op.f("fk_batch_items_batch_id_batches"),
                                ondelete="CASCADE"),
        sa.ForeignKeyConstraint(["design_id"], ["designs.id"], name=op.f("fk_batch_items_design_id_designs"),
                                ondelete="SET NULL"),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_batch_items")),
        sa.UniqueConstraint("batch_id", "position", name=op.f("uq_batch_items_batch_id")),
    )
    op.create_index(op.f("ix_batch_items_batch_id"), "batch_items", ["batch_id"])
    op.create_index("ix_batch_items_status_created_at", "batch_items", ["status", "created_at"])


def downgrade() -> None:
    op.drop_table("batch_items")
    op.drop_table("batches")
    op.drop_table("designs")
    op.drop_table("simulations")
    op.drop_table("user_cords")
