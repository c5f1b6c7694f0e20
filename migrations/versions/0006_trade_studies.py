"""Trade studies: weighted scoring of launcher types, stored whole.

Revision ID: 0006
Revises: 0005
Create Date: 2026-12-14

``trade_studies``: POST /api/v1/trade-studies, the request as understood and
the answer as answered (the same columns as the other stored cases, with who
created it and the soft delete).
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0006"
down_revision: str | None = "0005"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table(
        "trade_studies",
        sa.Column("id", sa.String(36), nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("name", sa.String(200), nullable=True),
        sa.Column("status", sa.String(16), nullable=False),
        sa.Column("request", sa.JSON(), nullable=False),
        sa.Column("response", sa.JSON(), nullable=False),
        sa.Column("created_by", sa.String(64), nullable=False, server_default="anonymous"),
        sa.Column("deleted_at", sa.DateTime(timezone=True), nullable=True),
        sa.Column("deleted_by", sa.String(64), nullable=True),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_trade_studies")),
    )
    op.create_index("ix_trade_studies_created_at_id", "trade_studies", ["created_at", "id"])


def downgrade() -> None:
    op.drop_table("trade_studies")
