"""The served form of a stored design case's answer, so that a read can send it as stored.

Revision ID: 0008
Revises: 0007
Create Date: 2026-12-24

``designs.served_form``: the fingerprint of the response model a case's answer was stored under
(``app.schemas.base.served_form``). A read sends the stored JSON as it is when the fingerprint is the current one;
a case stored before (NULL here) or under another model goes through the model, which fills what it lacks.
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0008"
down_revision: str | None = "0007"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.add_column("designs", sa.Column("served_form", sa.String(32), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("designs") as batch:
        batch.drop_column("served_form")
