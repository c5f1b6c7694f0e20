"""Calibrations: launcher models fitted to test shots.

Revision ID: 0005
Revises: 0004
Create Date: 2026-12-14

``calibrations``: POST /api/v1/calibrations, stored whole (request, answer,
and the measured and predicted figures its plot draws).
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0005"
down_revision: str | None = "0004"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table(
        "calibrations",
        sa.Column("id", sa.String(36), nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("name", sa.String(200), nullable=True),
        sa.Column("cord_id", sa.String(100), nullable=False),
        sa.Column("request", sa.JSON(), nullable=False),
        sa.Column("response", sa.JSON(), nullable=False),
        sa.Column("plot", sa.JSON(), nullable=False),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_calibrations")),
    )
    op.create_index(op.f("ix_calibrations_created_at"), "calibrations", ["created_at"])


def downgrade() -> None:
    op.drop_index(op.f("ix_calibrations_created_at"), table_name="calibrations")
    op.drop_table("calibrations")
