"""Start-up of the real server: ``python -m app`` until /health answers 200, and the first design on a fresh worker.

Run: .venv/bin/python bench/startup_time.py [--workers 1 2] [--runs 3] [--tree OTHER_TREE ...]

Each ``--tree`` (default: this one) is started with its own ``.venv/bin/python -m app`` on a fresh SQLite file
and a free loopback port; runs alternate between the trees so that both see the same machine load. Per run:
seconds from the process start to the first /health 200, the first design request (the API's example, on the
built-in catalogue) answered by a worker that has run nothing yet, and how each worker came by its warm solver
(``warmed`` of /health). The load average (``os.getloadavg``) is printed before and after: the figures are only
comparable side by side.
"""

from __future__ import annotations

import argparse
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from app.schemas.examples import DESIGN_EXAMPLE  # noqa: E402


def seconds(runs: list[dict], key: str, digits: int = 2) -> str:
    """``key`` of the runs: median, then each run, in seconds."""
    values = [r[key] for r in runs]
    return f"{statistics.median(values):.{digits}f} s median ({', '.join(f'{x:.{digits}f}' for x in values)})"


def alternate(subjects: list, runs: int, run_one) -> dict:
    """``run_one(subject)`` ``runs`` times for each subject, the subjects in turn (so all see the same load)."""
    results: dict = {subject: [] for subject in subjects}
    for _ in range(runs):
        for subject in subjects:
            results[subject].append(run_one(subject))
    return results


def load_average() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def one_start(tree: Path, workers: int, timeout_s: float = 180.0) -> dict:
    """Start the server of ``tree``; time it to /health 200 and its first design; stop it (SIGINT)."""
    port = free_port()
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "DATABASE_URL": f"sqlite:///{tmp}/startup.sqlite3"}
        started = time.monotonic()
        process = subprocess.Popen(
            [str(tree / ".venv/bin/python"), "-m", "app", "--host", "127.0.0.1", "--port", str(port),
             "--workers", str(workers), "--log-level", "warning"],
            cwd=tree, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        base = f"http://127.0.0.1:{port}"
        try:
            with httpx.Client(base_url=base, timeout=60) as http:
                while True:
                    if time.monotonic() - started > timeout_s or process.poll() is not None:
                        raise RuntimeError(f"{tree}: not healthy (exit code {process.poll()})")
                    try:
                        if (health := http.get("/health", timeout=2)).status_code == 200:
                            break
                    except httpx.TransportError:
                        pass
                    time.sleep(0.05)
                healthy_s = time.monotonic() - started
                sent = time.monotonic()
                design = http.post("/api/v1/designs", json=DESIGN_EXAMPLE)
                design_s = time.monotonic() - sent
                assert design.status_code == 201, design.text
                warmed = [w.get("warmed", "(not reported)") for w in health.json()["solver"]["worker_memory"]]
        finally:
            process.send_signal(2)
            try:
                process.wait(30)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
    return {"healthy_s": healthy_s, "first_design_s": design_s, "warmed": warmed}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--tree", type=Path, action="append", help="a checkout with a .venv (repeatable)")
    arguments = parser.parse_args()
    trees = [t.resolve() for t in (arguments.tree or [ROOT])]
    print(f"load average before: {load_average()}")
    for workers in arguments.workers:
        results = alternate(trees, arguments.runs, lambda tree: one_start(tree, workers))
        for tree, runs in results.items():
            print(f"--workers {workers} {tree}: /health 200 after {seconds(runs, 'healthy_s', 1)}; first design "
                  f"{seconds(runs, 'first_design_s')}; warmed {runs[-1]['warmed']}")
    print(f"load average after: {load_average()}")


if __name__ == "__main__":
    main()
