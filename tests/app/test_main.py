"""What the application sets for as long as it runs."""

from __future__ import annotations

import sys

from fastapi.testclient import TestClient

from app.main import GIL_SWITCH_INTERVAL_S, create_app
from tests.app.helpers import make_settings, sqlite_url


def test_the_gil_switch_interval_is_short_while_serving_and_restored_afterwards(tmp_path):
    original = sys.getswitchinterval()
    sys.setswitchinterval(0.004)          # what it is before (another test's application may still be running)
    try:
        with TestClient(create_app(make_settings(sqlite_url(tmp_path / "main.sqlite3"), warm_up_solver=False))):
            assert sys.getswitchinterval() == GIL_SWITCH_INTERVAL_S < 0.004
        assert sys.getswitchinterval() == 0.004
    finally:
        sys.setswitchinterval(original)


def test_the_openapi_document_is_built_at_start_up_not_by_the_first_request_that_reads_it(tmp_path):
    with TestClient(create_app(make_settings(sqlite_url(tmp_path / "main.sqlite3"), warm_up_solver=False))) as client:
        built = client.app.openapi_schema
        assert built is not None and "/api/v1/designs" in built["paths"]
        assert client.get("/openapi.json").json() == built
