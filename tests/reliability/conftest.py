"""Fixtures of the reliability tests: database URLs (SQLite and, where there is one, PostgreSQL) and the figures.

PostgreSQL: ``CATAPULT_TEST_POSTGRES_URL`` names a server and a role that may
create databases, e.g. ``postgresql+psycopg://catapult:catapult@127.0.0.1:54329/catapult_test``
(``scripts/ci/start-postgres.sh`` starts one and prints it). Every test gets a
fresh database of its own on it, dropped afterwards. Without the variable the
PostgreSQL variants are skipped, except under ``CI=true``, where they fail:
CI must not pass by running SQLite alone.

The figures the issue asks for (requests fuzzed, cases generated, load held,
p99, crash runs) are collected in :data:`FIGURES` and printed at the end of
the run.
"""

from __future__ import annotations

import os
import uuid
from collections import defaultdict
from collections.abc import Iterator

import pytest
from sqlalchemy.engine import make_url

from tests.app.helpers import sqlite_url

POSTGRES_ENV = "CATAPULT_TEST_POSTGRES_URL"

#: name -> value, printed in the terminal summary (counts add up across tests).
FIGURES: dict[str, float | str] = defaultdict(float)


def record(name: str, value: float | str, how: str = "add") -> None:
    """Add ``value`` to the figure ``name`` (``how="add"``), keep the largest (``"max"``), or set it (``"set"``)."""
    if how == "add" and not isinstance(value, str):
        FIGURES[name] += value
    elif how == "max" and name in FIGURES:
        FIGURES[name] = max(FIGURES[name], value)
    else:
        FIGURES[name] = value


def pytest_terminal_summary(terminalreporter) -> None:
    if not FIGURES:
        return
    terminalreporter.write_sep("-", "reliability figures")
    for name, value in FIGURES.items():
        shown = f"{value:g}" if isinstance(value, float) else str(value)
        terminalreporter.write_line(f"{name}: {shown}")


def in_ci() -> bool:
    return os.environ.get("CI", "").lower() in ("1", "true", "yes")


def postgres_admin_url() -> str:
    """The PostgreSQL URL from the environment; skips (locally) or fails (CI=true) without one."""
    url = os.environ.get(POSTGRES_ENV)
    if not url:
        message = (f"{POSTGRES_ENV} is not set: no PostgreSQL server to test against "
                   "(scripts/ci/start-postgres.sh starts one)")
        if in_ci():
            pytest.fail(f"CI=true but {message}")
        pytest.skip(message)
    return url


def _libpq(url: str) -> str:
    return make_url(url).set(drivername="postgresql").render_as_string(hide_password=False)


def _admin(sql: str, admin_url: str) -> None:
    import psycopg

    try:
        with psycopg.connect(_libpq(admin_url), autocommit=True, connect_timeout=5) as connection:
            connection.execute(sql)
    except psycopg.OperationalError as exc:
        pytest.fail(f"PostgreSQL at {make_url(admin_url).render_as_string()} is not reachable: {exc}")


@pytest.fixture
def fresh_postgres_url() -> Iterator[str]:
    """A new, empty PostgreSQL database (dropped afterwards)."""
    admin = postgres_admin_url()
    name = f"catapult_rel_{uuid.uuid4().hex[:12]}"
    _admin(f'CREATE DATABASE "{name}"', admin)
    try:
        yield make_url(admin).set(database=name).render_as_string(hide_password=False)
    finally:
        _admin(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)', admin)


#: Parametrize a test with ``@pytest.mark.parametrize("backend", BACKENDS)`` and take ``database_url``.
BACKENDS = ["sqlite", "postgresql"]


@pytest.fixture
def database_url(request, tmp_path) -> str:
    """An empty database of the test's ``backend`` parameter (SQLite file, or a fresh PostgreSQL database)."""
    backend = getattr(request, "param", None) or request.getfixturevalue("backend")
    if backend == "sqlite":
        return sqlite_url(tmp_path / "reliability.sqlite3")
    return request.getfixturevalue("fresh_postgres_url")
