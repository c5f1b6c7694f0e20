"""GET /health."""

from __future__ import annotations


def test_health_once_database_and_solver_are_ready(client):
    response = client.get("/health")
    assert response.status_code == 200
    body = response.json()
    assert body["status"] == "ok" and body["database"] == "ok"
    assert body["solver"]["ready"] is True and body["solver"]["mode"] == "thread"
    assert body["gravity_m_s2"] == 9.81
