"""GET /health."""

from __future__ import annotations

import time

#: How long the solver may take to warm up (it builds its NLPs on start) [s].
WARM_UP_S = 300.0


def test_health_once_database_and_solver_are_ready(client):
    deadline = time.monotonic() + WARM_UP_S
    while (response := client.get("/health")).status_code == 503 and time.monotonic() < deadline:
        assert response.json()["status"] == "starting", response.json()   # warming, not broken
        time.sleep(0.2)
    assert response.status_code == 200
    body = response.json()
    assert body["status"] == "ok" and body["database"] == "ok"
    assert body["solver"]["ready"] is True and body["solver"]["mode"] == "thread"
    assert body["gravity_m_s2"] == 9.81
