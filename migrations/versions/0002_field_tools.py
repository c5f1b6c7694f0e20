"""Field tools: computed field results of design cases, and robust design cases.

Revision ID: 0002
Revises: 0001
Create Date: 2026-12-20

``field_results``: one row per (design, tool, parameters), deleted with its
design. ``robust_designs``: POST /api/v1/designs/robust, stored whole.
Existing design cases are untouched: their responses simply have no
``engine_out`` / ``sensitivities`` block (the endpoints compute them).
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0002"
down_revision: str | None = "0001"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def _timestamp(name: str, nullable: bool = False) -> sa.Column:
    return sa.Column(name, sa.DateTime(timezone=True), nullable=nullable)


def upgrade() -> None:
    op.create_table(
        "field_results",
        sa.Column("id", sa.String(36), nullable=False),
        sa.Column("design_id", sa.String(36), nullable=False),
        sa.Column("kind", sa.String(32), nullable=False),
        sa.Column("params_key", sa.String(64), nullable=False),
        _timestamp("created_at"),
        sa.Column("params", sa.JSON(), nullable=False),
        sa.Column("result", sa.JSON(), nullable=False),
        sa.ForeignKeyConstraint(["design_id"], ["designs.id"], name=op.f("fk_field_results_design_id_designs"),
                                ondelete="CASCADE"),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_field_results")),
        sa.UniqueConstraint("design_id", "kind", "params_key", name=op.f("uq_field_results_design_id")),
    )
    op.create_table(
        "robust_designs",
        sa.Column("id", sa.String(36), nullable=False),
        _timestamp("created_at"),
        sa.Column("name", sa.String(200), nullable=True),
        sa.Column("status", sa.String(16), nullable=False),
        sa.Column("request", sa.JSON(), nullable=False),
        sa.Column("response", sa.JSON(), nullable=False),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_robust_designs")),
    )
    op.create_index("ix_robust_designs_created_at_id", "robust_designs", ["created_at", "id"])


def downgrade() -> None:
    op.drop_table("robust_designs")
    op.drop_table("field_results")
