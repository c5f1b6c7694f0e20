"""Fixtures of the API tests.

``client``: one app for the whole session (solver on one in-process thread,
warmed once, SQLite in a temporary directory), so CasADi builds its
functions once. Tests create what they read and never assume an empty
database. The routes' tests run on PostgreSQL too: set CATAPULT_TEST_DATABASE_URL.
"""

from __future__ import annotations

import copy
import os
from collections.abc import Iterator
from typing import Any

import pytest
from fastapi.testclient import TestClient

from app.core.config import Settings
from app.main import create_app
from app.schemas.examples import DESIGN_EXAMPLE, SIMULATION_EXAMPLE
from tests.app.helpers import make_settings, sqlite_url


@pytest.fixture(scope="session")
def settings(tmp_path_factory) -> Settings:
    """SQLite in a temporary directory, or the (empty) database CATAPULT_TEST_DATABASE_URL names, e.g.
    postgresql+psycopg://postgres@127.0.0.1:5432/catapult_test."""
    url = os.environ.get("CATAPULT_TEST_DATABASE_URL") or sqlite_url(tmp_path_factory.mktemp("api") / "catapult.sqlite3")
    return make_settings(url, max_batch_cases=60)


@pytest.fixture(scope="session")
def client(settings) -> Iterator[TestClient]:
    with TestClient(create_app(settings)) as test_client:
        yield test_client


@pytest.fixture
def simulation_body() -> dict[str, Any]:
    """The paper's real-cord launch: 4 × (330 N + 979.2 N per unit strain), 8 m, 0.175 rad = 10.0268°."""
    return copy.deepcopy(SIMULATION_EXAMPLE)


@pytest.fixture
def design_body() -> dict[str, Any]:
    """The paper's rail (70 kg, 5 m stroke, 14.5 m path, 250 N, μ 0.1, 15°), stall 18.7 m/s, cord sandow-18."""
    return copy.deepcopy(DESIGN_EXAMPLE)
