"""Helpers of the API tests: settings, problem assertions, and the real server process."""

from __future__ import annotations

import functools
import os
import re
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import httpx

from app.core.config import Settings

ROOT = Path(__file__).resolve().parents[2]


def sqlite_url(path: Path) -> str:
    return f"sqlite:///{path}"


def make_settings(database_url: str, **overrides: Any) -> Settings:
    values = dict(database_url=database_url, worker_processes=0, warm_up_solver=True, batch_poll_interval_s=0.05,
                  solver_time_limit_s=30.0)
    values.update(overrides)
    return Settings(**values)


def assert_problem(response: httpx.Response, status: int) -> dict[str, Any]:
    """The response is an RFC 9457 problem with this status; returns the document."""
    assert response.status_code == status, response.text
    assert response.headers["content-type"].startswith("application/problem+json")
    document = response.json()
    assert document["status"] == status
    for member in ("type", "title", "detail"):
        assert isinstance(document[member], str) and document[member]
    return document


@contextmanager
def sent_statements(engine) -> Iterator[list[str]]:
    """The statements ``engine`` sends to the database inside the block (an executemany counts once)."""
    from sqlalchemy import event

    sent: list[str] = []

    def listener(_connection, _cursor, statement, *_):
        sent.append(statement)

    event.listen(engine, "before_cursor_execute", listener)
    try:
        yield sent
    finally:
        event.remove(engine, "before_cursor_execute", listener)


def check_served_as_model(response: httpx.Response) -> None:
    """An httpx response hook: an answer a route sends without validating it (``ServedJSON``, a stored answer sent
    as stored) must be what its response model would have served (as FastAPI serializes it: by alias), member for
    member, nulls and defaults included."""
    request = response.request
    adapter = next((adapter for (method, path, status), adapter in _served_as_is().items()
                    if method == request.method and status == response.status_code
                    and path.fullmatch(request.url.path)), None)
    if adapter is None:
        return
    response.read()
    sent = response.json()
    assert adapter.dump_python(adapter.validate_python(sent), mode="json", by_alias=True) == sent, \
        f"{request.method} {request.url.path} answered a document its response model would serve otherwise"


@functools.cache
def _served_as_is() -> dict[tuple[str, re.Pattern[str], int], Any]:
    """The routes that send their answer without validating it: (method, path, status) → their response model's
    adapter."""
    from pydantic import TypeAdapter

    from app.schemas.designs import DesignPage, DesignResponse

    design = TypeAdapter(DesignResponse)
    return {("POST", re.compile("/api/v1/designs"), 201): design,
            ("GET", re.compile("/api/v1/designs/[0-9a-f-]{36}"), 200): design,
            ("GET", re.compile("/api/v1/designs"), 200): TypeAdapter(DesignPage)}


def error_fields(document: dict[str, Any]) -> set[str]:
    return {error["field"] for error in document["errors"]}


# -- the real server ------------------------------------------------------------
def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def wait_healthy(base_url: str, process: subprocess.Popen, log: Path, timeout_s: float = 90.0) -> dict[str, Any]:
    deadline = time.monotonic() + timeout_s
    # One client for every poll: each new one loads the TLS certificates (~40 ms of CPU), taken from the server
    # starting beside it.
    with httpx.Client(timeout=2.0) as http:
        while time.monotonic() < deadline:
            if process.poll() is not None:
                raise RuntimeError(f"server exited with {process.returncode}:\n{log.read_text()}")
            try:
                response = http.get(f"{base_url}/health")
                if response.status_code == 200:
                    return response.json()
            except httpx.TransportError:
                pass
            time.sleep(0.2)
    raise TimeoutError(f"server at {base_url} not healthy within {timeout_s} s")


def parent_pid(pid: int) -> int | None:
    """The parent of a live process (Linux ``/proc``); None once it is gone."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return int(stat.rsplit(")", 1)[1].split()[1])      # the name in parentheses may hold spaces


def child_pids(pid: int) -> list[int]:
    """The live children of a process (Linux ``/proc``)."""
    return sorted(int(p.name) for p in Path("/proc").iterdir() if p.name.isdigit() and parent_pid(int(p.name)) == pid)


#: A server whose solver is built on first use, not at start: for tests about something else, on a shared machine.
COLD = {"CATAPULT_WARM_UP_SOLVER": "false"}


def run_app(args: list[str], database_url: str, timeout_s: float = 120.0, **env: str) -> subprocess.CompletedProcess:
    """``python -m app ARGS`` (the CLI, or a server that is expected to exit) on ``database_url``."""
    environment = {**os.environ, "DATABASE_URL": database_url, **env}
    return subprocess.run([sys.executable, "-m", "app", *args], cwd=ROOT, env=environment, capture_output=True,
                          text=True, timeout=timeout_s)


def make_key(database_url: str, role: str, name: str) -> str:
    """An API key made with the CLI, which prints it alone on stdout, once."""
    made = run_app(["keys", "create", "--role", role, "--name", name], database_url)
    assert made.returncode == 0, made.stderr
    lines = made.stdout.splitlines()
    assert len(lines) == 1 and lines[0].startswith("cpk_")           # the key, alone on stdout, once
    assert "shown only this once" in made.stderr
    return lines[0]


def stop_server(process: subprocess.Popen) -> None:
    """SIGINT (a graceful stop), SIGKILL after 30 s; nothing if it has exited already."""
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(timeout=30)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


@contextmanager
def live_server(database_url: str, log: Path, workers: int = 2,
                **env: str) -> Iterator[tuple[str, subprocess.Popen]]:
    """``python -m app`` on a free loopback port (output appended to ``log``); stopped with SIGINT (graceful)
    unless the test killed it."""
    port = free_port()
    environment = {**os.environ, "DATABASE_URL": database_url, "CATAPULT_BATCH_POLL_INTERVAL_S": "0.1", **env}
    output = log.open("a")
    process = subprocess.Popen(
        [sys.executable, "-m", "app", "--host", "127.0.0.1", "--port", str(port), "--workers", str(workers),
         "--log-level", "warning"],
        cwd=ROOT, env=environment, stdout=output, stderr=subprocess.STDOUT, text=True)
    base_url = f"http://127.0.0.1:{port}"
    try:
        wait_healthy(base_url, process, log)
        yield base_url, process
    finally:
        stop_server(process)
        output.close()


class LoopReaderStandIn:
    """The app's loop reader, recording what it is asked; ``answer_none``: it cannot read now (a busy file)."""

    def __init__(self, reader, answer_none: bool) -> None:
        self.reader, self.answer_none, self.asked = reader, answer_none, []

    def rows(self, sql, parameters=()):
        self.asked.append(parameters)
        return None if self.answer_none else self.reader.rows(sql, parameters)


@contextmanager
def loop_reader_turns(app) -> Iterator[Iterator[LoopReaderStandIn | None]]:
    """Turns of the app's loop reader: iterating sets a stand-in that reads, then one that cannot read now (a busy
    file), as the app's reader, and yields it. Without a loop reader (not an SQLite file) the one turn is None, the
    thread's read alone. The app's own reader is put back on exit, whatever the test asserted."""
    reader = app.state.loop_reader
    stand_ins = [None] if reader is None else [LoopReaderStandIn(reader, answer_none) for answer_none in (False, True)]

    def turns() -> Iterator[LoopReaderStandIn | None]:
        for stand_in in stand_ins:
            app.state.loop_reader = stand_in
            yield stand_in

    try:
        yield turns()
    finally:
        app.state.loop_reader = reader


def assert_read_again_without_drawing(client, url: str, monkeypatch, owner: Any, drawing: str) -> bytes:
    """Read the plot at ``url``, make ``owner.drawing`` (the function that draws it) fail, and read it again: the
    same bytes come back, from :class:`app.services.drawn_plots.DrawnPlots`. Returns them."""
    first = client.get(url)
    assert first.status_code == 200, first.text
    assert first.headers["content-type"].startswith("image/svg+xml") and b"<svg" in first.content

    def refuse(*args: Any, **kwargs: Any) -> bytes:
        raise AssertionError(f"{url} was drawn again")

    monkeypatch.setattr(owner, drawing, refuse)
    again = client.get(url)
    assert again.status_code == 200 and again.content == first.content
    return first.content
