"""The benches that ``make bench`` runs still run: the HTTP ones start the real server and drive it end to end.

Their figures are timings, which tests never assert on; what is asserted is that every request they send is
answered as the API promises (a sweep's 200 cases all succeed; every design is a 201, which the bench itself
checks), and that the scripts and the server helpers they share still fit together.
"""

from __future__ import annotations

import subprocess
import sys

import pytest

from tests.app.helpers import ROOT


def _run(*args: str, timeout_s: float) -> str:
    finished = subprocess.run([sys.executable, *args], cwd=ROOT, capture_output=True, text=True, timeout=timeout_s)
    assert finished.returncode == 0, finished.stdout + finished.stderr
    return finished.stdout


def test_the_sweep_bench_runs_a_whole_catalogue_sweep_through_the_batch_api():
    out = _run("bench/sweep_throughput.py", timeout_s=600)
    assert "(200 succeeded, 0 failed)" in out, out


@pytest.mark.slow
@pytest.mark.parametrize("with_key", [False, True], ids=["open", "with-key"])
def test_the_http_latency_bench_runs_on_an_open_server_and_on_one_with_a_key(with_key):
    out = _run("bench/http_latency.py", "--rounds", "1", "--requests", "6", *(["--with-key"] if with_key else []),
               timeout_s=600)
    assert "HTTP p50 / in-process p50" in out and "rest: HTTP, event loop, threads" in out, out
    assert "The server's own account" in out and "hand-over to the worker and back" in out, out


@pytest.mark.slow
def test_the_family_bench_times_the_brute_force_and_the_service_side_by_side():
    out = _run("bench/design_family.py", "--passes", "1", timeout_s=600)
    assert "feasible p50" in out and "side by side: brute force" in out and "brute-force ratio" in out, out


def test_the_batch_acceptance_bench_runs_the_services_acceptance_phase_by_phase():
    out = _run("bench/batch_acceptance.py", "--batches", "1", "--cases", "20", timeout_s=300)
    assert "accept (worker)" in out and "of it in the server" in out, out


def test_the_read_bench_reads_cases_of_both_forms_pages_and_the_catalogue():
    out = _run("bench/read_latency.py", "--samples", "5", timeout_s=300)
    assert "page of 20: stored earlier / current form" in out and "GET /api/v1/cords" in out, out


def test_the_lean_http_client_reopens_a_connection_the_server_closed_while_it_was_idle():
    """Between two of its passes the lean client's connection sits idle past uvicorn's keep-alive timeout (5 s)
    while the other client's pass runs, and the server closes it: the next POST must open a new one, not fail with
    a broken pipe. Here a server that closes every connection after one answer, without saying so."""
    import http.server
    import importlib.util
    import threading

    spec = importlib.util.spec_from_file_location("http_latency", ROOT / "bench" / "http_latency.py")
    http_latency = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(http_latency)
    answered = threading.Semaphore(0)

    class AnswerOnceThenClose(http.server.BaseHTTPRequestHandler):
        protocol_version = "HTTP/1.1"            # the answer claims a kept-alive connection

        def do_POST(self):
            self.rfile.read(int(self.headers["Content-Length"]))
            self.send_response(201)
            self.send_header("Content-Length", "2")
            self.send_header("Server-Timing", "total;dur=1.00")
            self.end_headers()
            self.wfile.write(b"{}")
            self.close_connection = True

        def log_message(self, *args):
            pass

    class ClosingServer(http.server.ThreadingHTTPServer):
        def shutdown_request(self, request):
            super().shutdown_request(request)
            answered.release()                  # only once the socket is closed, not when the answer is written

    server = ClosingServer(("127.0.0.1", 0), AnswerOnceThenClose)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    client = http_latency.LeanClient(f"http://127.0.0.1:{server.server_address[1]}", {}, 10)
    try:
        for _ in range(3):
            assert client.post("/api/v1/designs", {"n": 1}) == (201, "total;dur=1.00", b"{}")
            assert answered.acquire(timeout=10)  # the server has closed its end
    finally:
        client.close()
        server.shutdown()
        server.server_close()
