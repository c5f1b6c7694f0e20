"""Keys and roles over real HTTP against ``python -m app``: the start-up rule, the CLI, and a served request of each
kind (open, no key, too low a role, enough, a cross-site form post, HEAD)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys

import httpx

from app.schemas.examples import SIMULATION_EXAMPLE
from tests.app.helpers import COLD, ROOT, assert_problem, free_port, make_key, run_app, sqlite_url, wait_healthy


def test_binding_a_network_address_without_keys_refuses_to_start_and_says_how(tmp_path):
    url = sqlite_url(tmp_path / "refused.sqlite3")
    for how in (["--host", "0.0.0.0", "--port", str(free_port())], []):     # the flag, and HOST as Docker sets it
        refused = run_app(["--workers", "0", *how], url, HOST="0.0.0.0", PORT=str(free_port()))
        assert refused.returncode == 2, refused.stderr
        assert "refusing to serve on 0.0.0.0" in refused.stderr
        assert "keys create --role admin" in refused.stderr


def test_a_network_address_with_a_key_serves_and_every_request_needs_one(tmp_path):
    url, log = sqlite_url(tmp_path / "keyed.sqlite3"), tmp_path / "server.log"
    admin = make_key(url, "admin", "ops")
    port = free_port()
    with log.open("w") as output:
        process = subprocess.Popen([sys.executable, "-m", "app", "--host", "0.0.0.0", "--port", str(port),
                                    "--workers", "0"], cwd=ROOT, env={**os.environ, "DATABASE_URL": url, **COLD},
                                   stdout=output, stderr=subprocess.STDOUT)
        try:
            base = f"http://127.0.0.1:{port}"
            health = wait_healthy(base, process, log)
            assert health["access"]["mode"] == "keys"
            assert_problem(httpx.get(f"{base}/api/v1/cords"), 401)
            assert httpx.get(f"{base}/api/v1/cords", headers={"Authorization": f"Bearer {admin}"}).status_code == 200
        finally:
            process.send_signal(signal.SIGINT)
            process.wait(timeout=30)


def test_open_on_loopback_without_keys_and_the_log_and_health_say_so(open_server):
    base, log = open_server
    with httpx.Client(base_url=base, timeout=60) as http:
        assert http.get("/health").json()["access"]["mode"] == "open"
        assert http.get("/api/v1/cords").status_code == 200
        assert http.head("/health").status_code == 200
    assert "running OPEN on 127.0.0.1" in log.read_text()


def test_roles_over_http(keyed_server):
    url, keys = keyed_server.database_url, keyed_server.keys
    listed = run_app(["keys", "list"], url)
    assert listed.returncode == 0 and all(key not in listed.stdout for key in keys.values())
    as_role = {role: {"Authorization": f"Bearer {key}"} for role, key in keys.items()}
    with httpx.Client(base_url=keyed_server.base_url, timeout=60) as http:
        health = http.get("/health")
        assert health.status_code == 200 and health.json()["access"]["mode"] == "keys"
        assert "worker_pids" not in health.json()["solver"]
        assert "worker_pids" in http.get("/health", headers=as_role["admin"]).json()["solver"]
        assert http.head("/health").status_code == 200

        missing = http.post("/api/v1/simulations", json=SIMULATION_EXAMPLE)
        assert_problem(missing, 401)
        assert missing.headers["www-authenticate"].startswith("Bearer")
        document = assert_problem(http.post("/api/v1/simulations", json=SIMULATION_EXAMPLE,
                                            headers=as_role["viewer"]), 403)
        assert document["required_role"] == "engineer"
        made = http.post("/api/v1/simulations", json=SIMULATION_EXAMPLE, headers=as_role["engineer"])
        assert made.status_code == 201, made.text
        engineer_id = keys["engineer"].split("_")[1]
        assert made.json()["created_by"] == engineer_id
        assert http.get(made.headers["location"], headers=as_role["viewer"]).json() == made.json()

        new_key = http.post("/api/v1/keys", json={"role": "viewer", "name": "over http"},
                            headers=as_role["admin"])
        assert new_key.status_code == 201 and new_key.headers["cache-control"] == "no-store"
        assert http.get("/api/v1/cords", headers={"Authorization": f"Bearer {new_key.json()['key']}"}) \
            .status_code == 200
        assert_problem(http.post("/api/v1/keys", json={"role": "admin", "name": "escalate"},
                                 headers=as_role["engineer"]), 403)

        # The shared server holds the designs of other tests: the forged post must add none to them.
        designs_before = http.get("/api/v1/designs", headers=as_role["viewer"]).json()["total"]
        forged = http.post("/designs/new", data={"uav.mass_kg": "65"},
                           headers={**as_role["engineer"], "Origin": "http://evil.example"})
        assert_problem(forged, 403)
        assert http.get("/api/v1/designs", headers=as_role["viewer"]).json()["total"] == designs_before
        assert http.get("/static/report.css").status_code == 200                # public


def test_keys_cli_refuses_a_bad_name(tmp_path):
    refused = run_app(["keys", "create", "--role", "viewer", "--name", " "], sqlite_url(tmp_path / "k.sqlite3"))
    assert refused.returncode == 2 and "--name" in refused.stderr
    unknown_role = run_app(["keys", "create", "--role", "root", "--name", "x"], sqlite_url(tmp_path / "k.sqlite3"))
    assert unknown_role.returncode == 2 and "invalid choice" in unknown_role.stderr
