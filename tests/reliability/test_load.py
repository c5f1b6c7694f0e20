"""A small run of bench/load.py in CI: the real server (2 solver processes, SQLite), concurrent clients on loopback.

Zero errors, as many stored rows as 201s, integrity_check ok. ``make bench``
(and ``make test-full``) run the 8 × 250 version.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from tests.app.helpers import ROOT
from tests.reliability.conftest import record


def load(tmp_path, clients: int, requests: int) -> dict:
    out = tmp_path / "load.json"
    finished = subprocess.run([sys.executable, "bench/load.py", "--clients", str(clients), "--requests", str(requests),
                               "--workers", "2", "--deadline-s", "600", "--json", str(out)],
                              cwd=ROOT, capture_output=True, text=True, timeout=900)
    print(finished.stdout)
    assert out.exists(), finished.stdout + finished.stderr
    summary = json.loads(out.read_text())
    assert finished.returncode == 0 and summary["errors"] == [], finished.stdout
    assert summary["requests"] == clients * requests
    assert summary["rows"] == {"designs": summary["created_201"]["design"],
                               "simulations": summary["created_201"]["simulation"]}
    assert summary["integrity_check"] == "ok"
    record(f"load {clients}×{requests}: requests without error", summary["requests"])
    record(f"load {clients}×{requests}: p50 / p99 [ms]", f"{summary['p50_ms']} / {summary['p99_ms']}", "set")
    return summary


def test_load_4_clients_x_25(tmp_path):
    summary = load(tmp_path, 4, 25)
    assert summary["created_201"]["design"] > 0 and summary["created_201"]["simulation"] > 0


@pytest.mark.slow
def test_load_8_clients_x_250(tmp_path):
    load(tmp_path, 8, 250)
