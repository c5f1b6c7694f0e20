"""Design-space sweeps: the base request and axes of a sweep, whose points are the batch of the same id.

Revision ID: 0007
Revises: 0006
Create Date: 2026-12-14

``sweeps``: one row per POST /api/v1/sweeps, deleted with its batch. Batch
items gain no column: a cancelled item is the status ``cancelled``.
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0007"
down_revision: str | None = "0006"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table(
        "sweeps",
        sa.Column("id", sa.String(36), nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("base", sa.JSON(), nullable=False),
        sa.Column("axes", sa.JSON(), nullable=False),
        sa.ForeignKeyConstraint(["id"], ["batches.id"], name=op.f("fk_sweeps_id_batches"), ondelete="CASCADE"),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_sweeps")),
    )


def downgrade() -> None:
    op.drop_table("sweeps")
