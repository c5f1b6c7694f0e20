"""Fixtures of the service tests."""

from __future__ import annotations

import pytest

from app.core import migrate
from app.core.db import create_db_engine, session_factory
from tests.app.helpers import sqlite_url


@pytest.fixture
def sessions(tmp_path):
    """Sessions on a migrated SQLite file of the test's own."""
    url = sqlite_url(tmp_path / "services.sqlite3")
    migrate.upgrade(url)
    engine = create_db_engine(url)
    yield session_factory(engine)
    engine.dispose()
