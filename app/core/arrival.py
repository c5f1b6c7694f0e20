"""When a request arrived, and from where: the solver pool counts deadlines and fair shares from these.

A pure ASGI middleware stamps every HTTP request as it arrives, before the
body is read or a dependency runs, in context variables that the route's
task (and the solver pool's ``run``) inherit. Work that is not a request
(a batch item the dispatcher runs) has no stamp: its deadline counts from
the moment a worker takes it.
"""

from __future__ import annotations

import time
from contextvars import ContextVar

from starlette.types import ASGIApp, Receive, Scope, Send

_arrived_s: ContextVar[float | None] = ContextVar("catapult_arrived_monotonic_s", default=None)
_client: ContextVar[str | None] = ContextVar("catapult_client_address", default=None)
#: Where the request's time went, phase by phase [s]; sent back in a ``Server-Timing`` header.
_timings: ContextVar[dict[str, float] | None] = ContextVar("catapult_timings", default=None)


def arrived_monotonic_s() -> float | None:
    """The ``time.monotonic()`` instant the request in hand arrived [s]; None outside a request."""
    return _arrived_s.get()


def client_address() -> str | None:
    """The address the request in hand came from; None outside a request."""
    return _client.get()


def stamp(arrived_s: float | None, client: str | None) -> None:
    """Set the arrival and the client of the work in this context (the middleware; tests)."""
    _arrived_s.set(arrived_s)
    _client.set(client)
    _timings.set({} if arrived_s is not None else None)


def note(phase: str, seconds: float) -> None:
    """Record how long a phase of the request in hand took [s] (no-op outside a request)."""
    timings = _timings.get()
    if timings is not None:
        timings[phase] = timings.get(phase, 0.0) + seconds


def mark(phase: str) -> None:
    """Record the time from the arrival of the request in hand to now as ``phase`` [s] (no-op outside a request)."""
    arrived_s = _arrived_s.get()
    if arrived_s is not None:
        note(phase, time.monotonic() - arrived_s)


def server_timing(timings: dict[str, float], total_s: float) -> bytes:
    """The ``Server-Timing`` header value: each phase and the total, in milliseconds."""
    parts = [f"{phase};dur={1e3 * seconds:.2f}" for phase, seconds in timings.items()]
    return ", ".join([*parts, f"total;dur={1e3 * total_s:.2f}"]).encode("latin-1")


class StampArrival:
    """Stamps each HTTP request with its arrival instant and client address."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        client = scope.get("client")
        arrived_s = time.monotonic()
        stamp(arrived_s, client[0] if client else None)
        timings = _timings.get()

        async def send_timed(message) -> None:
            if message["type"] == "http.response.start":
                header = server_timing(timings, time.monotonic() - arrived_s)
                message = {**message, "headers": [*message.get("headers", []), (b"server-timing", header)]}
            await send(message)

        async def receive_timed():
            message = await receive()
            if message["type"] == "http.request" and not message.get("more_body", False) and "body-in" not in timings:
                timings["body-in"] = time.monotonic() - arrived_s    # middleware and routing, then the body's bytes
            return message

        await self.app(scope, receive_timed, send_timed)
