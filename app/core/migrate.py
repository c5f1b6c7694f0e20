"""Run the Alembic migrations from code (on start, in tests, from ``python -m app``)."""

from __future__ import annotations

import logging
from pathlib import Path

from alembic import command
from alembic.config import Config
from sqlalchemy import Engine

from app.core.config import checkout_root
from app.core.db import WRITE_OPTIONS, create_db_engine, is_sqlite

log = logging.getLogger(__name__)


def script_location() -> Path:
    """The migrations: the checkout's ``migrations/``, or the copy an installed package ships (app.migrations)."""
    checkout = checkout_root() / "migrations"
    if (checkout / "env.py").is_file():
        return checkout
    return Path(__file__).resolve().parents[1] / "migrations"        # app/migrations in the wheel


def alembic_config() -> Config:
    """The checkout's alembic.ini where there is one; installed, the same settings without a file."""
    ini = checkout_root() / "alembic.ini"
    config = Config(str(ini)) if ini.is_file() else Config()
    config.set_main_option("script_location", str(script_location()))
    config.set_main_option("path_separator", "os")
    config.attributes["configure_logging"] = False
    return config


def _run(engine: Engine, action, *args) -> None:
    config = alembic_config()
    with engine.connect() as connection:
        raw = connection.connection.driver_connection if is_sqlite(str(engine.url)) else None
        if raw is not None:
            # Table rebuilds (batch mode) must not trip or cascade foreign keys;
            # the pragma only takes effect outside a transaction.
            raw.execute("PRAGMA foreign_keys=OFF")
        try:
            connection.execution_options(**WRITE_OPTIONS)
            with connection.begin():
                config.attributes["connection"] = connection
                action(config, *args)
        finally:
            if raw is not None:
                raw.execute("PRAGMA foreign_keys=ON")


def upgrade(database_url: str, revision: str = "head", engine: Engine | None = None) -> None:
    """Upgrade the database at ``database_url`` to ``revision``."""
    owned = engine is None
    engine = engine or create_db_engine(database_url)
    try:
        _run(engine, command.upgrade, revision)
        log.info("database schema at %s", revision)
    finally:
        if owned:
            engine.dispose()


def downgrade(database_url: str, revision: str = "base") -> None:
    engine = create_db_engine(database_url)
    try:
        _run(engine, command.downgrade, revision)
    finally:
        engine.dispose()
