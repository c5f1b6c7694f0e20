"""Fixtures of the API tests.

``client``: one app for the whole session (solver on one in-process thread,
warmed once, SQLite in a temporary directory), so CasADi builds its
functions once. Tests create what they read and never assume an empty
database. The routes' tests run on PostgreSQL too: set CATAPULT_TEST_DATABASE_URL.

``open_server`` and ``keyed_server``: one real server (``python -m app``, one
solver process built on first use) of each access mode for the whole
session, shared by the tests that neither stop it nor change its settings;
they count their own rows, never all rows.
"""

from __future__ import annotations

import copy
import os
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from app.core.config import Settings
from app.main import create_app
from app.schemas.examples import DESIGN_EXAMPLE, SIMULATION_EXAMPLE
from tests.app.helpers import COLD, check_served_as_model, live_server, make_key, make_settings, sqlite_url


@pytest.fixture(scope="session")
def settings(tmp_path_factory) -> Settings:
    """SQLite in a temporary directory, or the (empty) database CATAPULT_TEST_DATABASE_URL names, e.g.
    postgresql+psycopg://postgres@127.0.0.1:5432/catapult_test."""
    url = os.environ.get("CATAPULT_TEST_DATABASE_URL") or sqlite_url(tmp_path_factory.mktemp("api") / "catapult.sqlite3")
    return make_settings(url, max_batch_cases=60)


@pytest.fixture(scope="session")
def client(settings) -> Iterator[TestClient]:
    with TestClient(create_app(settings)) as test_client:
        test_client.event_hooks = {"response": [check_served_as_model]}
        yield test_client


@pytest.fixture(scope="session")
def open_server(tmp_path_factory) -> Iterator[tuple[str, Path]]:
    """A server open on loopback (no API key exists): its base URL and its log."""
    folder = tmp_path_factory.mktemp("open-server")
    log = folder / "server.log"
    with live_server(sqlite_url(folder / "open.sqlite3"), log, workers=1, **COLD) as (base_url, _):
        yield base_url, log


@dataclass(frozen=True)
class KeyedServer:
    base_url: str
    database_url: str
    #: One key of each role, made with the CLI before the server started (role -> key).
    keys: dict[str, str]


@pytest.fixture(scope="session")
def keyed_server(tmp_path_factory) -> Iterator[KeyedServer]:
    """A server on loopback whose database holds a viewer's, an engineer's and an admin's key, so that every
    request needs one."""
    folder = tmp_path_factory.mktemp("keyed-server")
    database_url = sqlite_url(folder / "keyed.sqlite3")
    keys = {role: make_key(database_url, role, f"a {role}") for role in ("viewer", "engineer", "admin")}
    with live_server(database_url, folder / "server.log", workers=1, **COLD) as (base_url, _):
        yield KeyedServer(base_url, database_url, keys)


@pytest.fixture
def simulation_body() -> dict[str, Any]:
    """The paper's real-cord launch: 4 × (330 N + 979.2 N per unit strain), 8 m, 0.175 rad = 10.0268°."""
    return copy.deepcopy(SIMULATION_EXAMPLE)


@pytest.fixture
def design_body() -> dict[str, Any]:
    """The paper's rail (70 kg, 5 m stroke, 14.5 m path, 250 N, μ 0.1, 15°), stall 18.7 m/s, cord sandow-18."""
    return copy.deepcopy(DESIGN_EXAMPLE)
