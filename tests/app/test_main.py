"""What the application sets for as long as it runs."""

from __future__ import annotations

import sys

from fastapi.testclient import TestClient

from app.main import GIL_SWITCH_INTERVAL_S, create_app
from app.web.routes import templates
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


def test_the_openapi_document_and_the_page_templates_are_built_at_start_up_not_by_the_first_request(tmp_path):
    pages = templates.env.list_templates(filter_func=lambda name: name.endswith(".html"))
    templates.env.cache.clear()                  # the module's templates: another test's app may have compiled them
    with TestClient(create_app(make_settings(sqlite_url(tmp_path / "main.sqlite3"), warm_up_solver=False))) as client:
        built = client.app.openapi_schema
        assert built is not None and "/api/v1/designs" in built["paths"]
        assert client.get("/openapi.json").json() == built
        compiled = {name for _, name in templates.env.cache.keys()}
        assert "report.html" in pages and set(pages) <= compiled
