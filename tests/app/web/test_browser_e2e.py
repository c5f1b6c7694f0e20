"""End to end in headless Chromium (Debian's ``chromium``, driven by Playwright) against the real server.

``python -m app`` runs on a free port with a temporary SQLite database (the
session's open server, ``open_server``); the
browser opens the list, submits the form with the paper's case (once with a
bad value, to see the message next to its field), follows the redirect to
the report and checks the figures it shows against the JSON of the same case
fetched over HTTP and against the requirement computed here. Screenshots (and
a PDF of the print layout) go to ``var/artifacts`` (``CATAPULT_ARTIFACTS_DIR``).

Without ``/usr/bin/chromium`` (installed by ``scripts/ci/install-chromium.sh``)
or Playwright the test is skipped, and fails where ``CI`` is set.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import httpx
import pytest

from tests.app.helpers import ROOT

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]
ARTIFACTS = Path(os.environ.get("CATAPULT_ARTIFACTS_DIR", ROOT / "var" / "artifacts"))
REQUIRED_SPEED_M_S = 1.15 * 18.7            # the paper's requirement: 15 % above the 18.7 m/s stall speed
REPORT_PATH = re.compile(r"/designs/[0-9a-f-]{36}$")
REDOC_CREDIT_LOGO = "https://cdn.redoc.ly/redoc/logo-mini.svg"


def _require_browser() -> None:
    reason = None
    if not CHROMIUM.exists():
        reason = f"{CHROMIUM} is missing (install it with scripts/ci/install-chromium.sh)"
    else:
        try:
            import playwright.sync_api  # noqa: F401
        except ImportError:
            reason = "Playwright for Python is missing (pip install -e '.[dev]')"
    if reason:
        if os.environ.get("CI"):
            pytest.fail(f"CI must run the browser test: {reason}")
        pytest.skip(reason)


@pytest.fixture(scope="module")
def server(open_server) -> str:
    # the session's open server: one solver process, built on first use rather than warmed at start (the warm-up
    # builds every NLP: ~15 s)
    base_url, _ = open_server
    return base_url


@pytest.fixture(scope="module")
def page(server):
    _require_browser()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        context = browser.new_context(base_url=server, viewport={"width": 1280, "height": 900})
        context.set_default_timeout(30_000)
        try:
            yield context.new_page()
        finally:
            context.close()
            browser.close()


def shown(page, testid: str) -> tuple[str, float]:
    """The text a figure shows and the stored value it was rendered from."""
    element = page.get_by_test_id(testid)
    return element.inner_text().strip(), float(element.get_attribute("data-value"))


def test_list_form_report_in_chromium(server, page):
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    page.goto("/")
    assert page.locator("h1").inner_text() == "Design cases"
    page.locator("main a.button", has_text="New design").click()
    page.wait_for_url("**/designs/new")
    prefilled = {"uav.mass_kg": "65", "cradle.mass_kg": "5", "cradle.friction_coefficient": "0.1",
                 "uav.thrust.thrust_n": "250", "rail.stroke_m": "5", "rail.elevation_deg": "15",
                 "rail.cord_path_length_m": "14.5", "rail.roller_travel_m": "1", "uav.stall_speed_m_s": "18.7"}
    for name, value in prefilled.items():
        assert page.locator(f"[name='{name}']").input_value() == value, name
    assert page.locator("[name='uav.thrust.kind']").input_value() == "constant"
    assert page.locator("[name='search.cord_ids']").evaluate("s => [...s.selectedOptions].map(o => o.value)") \
        == ["sandow-18"]

    # A bad value comes back with its message next to the field (422), the other values kept.
    page.fill("[name='uav.stall_speed_m_s']", "-1")
    with page.expect_response(lambda r: r.url.endswith("/designs/new") and r.request.method == "POST") as answer:
        page.click("#submit-design")
    assert answer.value.status == 422
    field = page.locator("#f-uav-stall_speed_m_s-field")
    assert "greater than 0" in field.locator(".error").inner_text()
    assert page.locator("[name='rail.cord_path_length_m']").input_value() == "14.5"
    page.screenshot(path=ARTIFACTS / "form-errors.png", full_page=True)

    page.fill("[name='uav.stall_speed_m_s']", "18.7")
    page.click("#submit-design")
    page.wait_for_url(REPORT_PATH)
    design_id = page.url.rsplit("/", 1)[-1]
    stored = httpx.get(f"{server}/api/v1/designs/{design_id}", timeout=30).json()
    design, performance = stored["design"], stored["performance"]

    assert page.get_by_test_id("status").inner_text().lower() == stored["status"] == "optimal"
    text, exit_speed = shown(page, "exit-speed")
    assert exit_speed == performance["exit_speed_m_s"] and text == f"{exit_speed:.3f} m/s"
    assert exit_speed >= REQUIRED_SPEED_M_S * (1 - 1e-9)
    text, required = shown(page, "required-speed")
    assert required == pytest.approx(REQUIRED_SPEED_M_S, rel=1e-12) == stored["required_speed_m_s"]
    assert f"{REQUIRED_SPEED_M_S:.3f} m/s" in text
    text, peak = shown(page, "peak-acceleration")
    assert peak == performance["peak_acceleration_g"] <= 10.0 and text == f"{peak:.2f} g"
    assert page.get_by_test_id("key-count").inner_text() == str(design["count"])
    assert page.get_by_test_id("key-cord-id").inner_text() == design["cord_id"] == "sandow-18"
    for margin in stored["margins"]:
        row = page.locator(f"tr[data-constraint='{margin['name']}']")
        assert row.count() == 1 and ("binding" in row.inner_text()) == margin["binding"]

    for figure in ("plot-trajectory", "plot-cord"):              # both SVGs loaded and drawn
        image = page.get_by_test_id(figure)
        image.scroll_into_view_if_needed()
        assert image.evaluate("img => img.complete && img.naturalWidth") > 0, figure
    assert page.get_by_test_id("link-json").get_attribute("href") == f"/api/v1/designs/{design_id}"
    csv = httpx.get(server + page.get_by_test_id("link-csv").get_attribute("href"), timeout=30)
    assert csv.status_code == 200 and csv.headers["content-type"].startswith("text/csv")

    page.screenshot(path=ARTIFACTS / "report.png", full_page=True)
    page.pdf(path=ARTIFACTS / "report.pdf", format="A4", print_background=True)

    page.goto("/")
    assert page.locator("table.cases tbody tr").first.get_attribute("data-design-id") == design_id


def test_api_docs_render_with_the_network_cut_off(server, page):
    """/docs (Swagger UI) and /redoc load every asset from the service: anything not on loopback is refused."""
    from urllib.parse import urlsplit

    refused: list[str] = []

    def loopback_only(route) -> None:
        if urlsplit(route.request.url).hostname in ("127.0.0.1", "localhost", "::1"):
            route.continue_()
        else:
            refused.append(route.request.url)
            route.abort("internetdisconnected")

    context = page.context.browser.new_context(base_url=server, viewport={"width": 1280, "height": 900})
    context.set_default_timeout(30_000)
    try:
        context.route("**/*", loopback_only)
        docs = context.new_page()
        docs.goto("/docs")
        docs.locator(".swagger-ui .info .title").wait_for()
        assert "Bungee catapult sizing service" in docs.locator(".swagger-ui .info .title").inner_text()
        operation = docs.locator("#operations-designs-create_design")
        operation.wait_for()
        assert "/api/v1/designs" in operation.inner_text()
        docs.screenshot(path=ARTIFACTS / "docs-offline.png")

        docs.goto("/redoc")
        docs.get_by_role("heading", name=re.compile("Bungee catapult sizing service")).first.wait_for()
        assert docs.get_by_text("Size a catapult (stored; Location names the case)").count() > 0
        docs.screenshot(path=ARTIFACTS / "redoc-offline.png")
    finally:
        context.close()
    # Redoc's sidebar credit line always asks for its maker's logo; offline the image hides itself (onError)
    assert [url for url in refused if url != REDOC_CREDIT_LOGO] == [], f"the docs asked the internet for {refused}"
