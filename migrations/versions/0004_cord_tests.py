"""Tensile tests of cords: the samples as given, the fit and the answer.

Revision ID: 0004
Revises: 0003
Create Date: 2026-12-14

``cord_tests``: one row per POST /api/v1/cord-tests. The catalogue entry a
test makes is an ordinary ``user_cords`` row (status ``measured``), so
existing rows and tables are untouched.
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0004"
down_revision: str | None = "0003"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table(
        "cord_tests",
        sa.Column("id", sa.String(36), nullable=False),
        sa.Column("cord_id", sa.String(100), nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("temperature_c", sa.Float(), nullable=False),
        sa.Column("request", sa.JSON(), nullable=False),
        sa.Column("raw_text", sa.Text(), nullable=True),
        sa.Column("fit", sa.JSON(), nullable=False),
        sa.Column("response", sa.JSON(), nullable=False),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_cord_tests")),
    )
    op.create_index("ix_cord_tests_cord_id_created_at", "cord_tests", ["cord_id", "created_at"])


def downgrade() -> None:
    op.drop_index("ix_cord_tests_cord_id_created_at", table_name="cord_tests")
    op.drop_table("cord_tests")
