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
