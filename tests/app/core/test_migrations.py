"""Alembic: upgrade head gives the models' schema, downgrade base removes it, and back."""

from __future__ import annotations

from alembic.autogenerate import compare_metadata
from alembic.migration import MigrationContext
from alembic.script import ScriptDirectory
from sqlalchemy import create_engine, inspect

from app.core import migrate
from app.models import Base
from tests.app.helpers import sqlite_url

TABLES = {"user_cords", "simulations", "designs", "batches", "batch_items", "field_results", "robust_designs",
          "trade_studies", "api_keys", "audit_log", "cord_tests", "calibrations", "sweeps"}


def tables(url: str) -> set[str]:
    engine = create_engine(url)
    try:
        return set(inspect(engine).get_table_names()) - {"alembic_version"}
    finally:
        engine.dispose()


def test_upgrade_head_then_downgrade_base(tmp_path):
    url = sqlite_url(tmp_path / "migrations.sqlite3")
    migrate.upgrade(url)
    assert tables(url) == TABLES
    engine = create_engine(url)
    with engine.connect() as connection:
        context = MigrationContext.configure(connection, opts={"render_as_batch": True, "compare_type": True})
        assert compare_metadata(context, Base.metadata) == []          # the models and the migrations agree
        assert context.get_current_revision() == ScriptDirectory.from_config(migrate.alembic_config()).get_current_head()
    engine.dispose()

    migrate.downgrade(url)
    assert tables(url) == set()
    migrate.upgrade(url)                                             # and up again
    assert tables(url) == TABLES


def test_upgrade_is_idempotent(tmp_path):
    url = sqlite_url(tmp_path / "twice.sqlite3")
    migrate.upgrade(url)
    migrate.upgrade(url)
    assert tables(url) == TABLES
