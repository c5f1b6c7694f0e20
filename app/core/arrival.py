"""When a request arrived, and from where: the solver pool counts deadlines and fair shares from these.

A pure ASGI middleware stamps every HTTP request as it arrives, before the
body is read or a dependency runs, in context variables that the route's
task (and the solver pool's ``run``) inherit. Work that is not a request
(a batch item the dispatcher runs) has no stamp: its deadline counts from
the moment a worker takes it.

It also counts each source's requests in flight (arrived, answer not yet
sent; a source is the ``Authorization`` header, else the client address),
so the solver pool can tell a caller who keeps several requests going at
once from one who sends one at a time, however short each request is.
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar

from starlette.types import ASGIApp, Receive, Scope, Send

_arrived_s: ContextVar[float | None] = ContextVar("catapult_arrived_monotonic_s", default=None)
_client: ContextVar[str | None] = ContextVar("catapult_client_address", default=None)
#: Where the request's time went, phase by phase [s]; sent back in a ``Server-Timing`` header.
_timings: ContextVar[dict[str, float] | None] = ContextVar("catapult_timings", default=None)
_source: ContextVar[bytes | None] = ContextVar("catapult_request_source", default=None)
#: Requests in flight per source, in this process (touched only on the event loop).
_in_flight: Counter[bytes] = Counter()


def arrived_monotonic_s() -> float | None:
    """The ``time.monotonic()`` instant the request in hand arrived [s]; None outside a request."""
    return _arrived_s.get()


def client_address() -> str | None:
    """The address the request in hand came from; None outside a request."""
    return _client.get()


def others_in_flight() -> int:
    """How many other requests of the same source as the request in hand are in flight; 0 outside a request."""
    source = _source.get()
    return max(0, _in_flight[source] - 1) if source is not None else 0


def stamp(arrived_s: float | None, client: str | None, source: bytes | None = None) -> None:
    """Set the arrival, the client and the source of the work in this context (the middleware; tests)."""
    _arrived_s.set(arrived_s)
    _client.set(client)
    _source.set(source)
    _timings.set({} if arrived_s is not None else None)


def source_of(scope: Scope) -> bytes:
    """Who sent the request, as far as the headers say before any key is looked up: its ``Authorization``
    header (one key used from several machines is one source), else its client address."""
    for name, value in scope.get("headers", ()):
        if name == b"authorization":
            return b"auth " + value
    client = scope.get("client")
    return b"address " + (client[0].encode() if client else b"")


@contextmanager
def in_flight(source: bytes) -> Iterator[Callable[[], None]]:
    """Count a request of ``source`` in flight for the block; the callable it yields ends the count early
    (once the last byte of the answer is sent, the client may send its next request)."""
    counted = [True]

    def done() -> None:
        if counted[0]:
            counted[0] = False
            _in_flight[source] -= 1
            if _in_flight[source] <= 0:
                del _in_flight[source]

    _in_flight[source] += 1
    try:
        yield done
    finally:
        done()


def note(phase: str, seconds: float) -> None:
    """Record how long a phase of the request in hand took [s] (no-op outside a request)."""
    timings = _timings.get()
    if timings is not None:
        timings[phase] = timings.get(phase, 0.0) + seconds


def server_timing(timings: dict[str, float], total_s: float) -> bytes:
    """The ``Server-Timing`` header value: each phase and the total, in milliseconds."""
    parts = [f"{phase};dur={1e3 * seconds:.1f}" for phase, seconds in timings.items()]
    return ", ".join([*parts, f"total;dur={1e3 * total_s:.1f}"]).encode("latin-1")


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
        source = source_of(scope)
        stamp(arrived_s, client[0] if client else None, source)
        timings = _timings.get()
        with in_flight(source) as answered:

            async def send_timed(message) -> None:
                if message["type"] == "http.response.start":
                    header = server_timing(timings, time.monotonic() - arrived_s)
                    message = {**message, "headers": [*message.get("headers", []), (b"server-timing", header)]}
                elif message["type"] == "http.response.body" and not message.get("more_body", False):
                    answered()            # before the send: once it is out, the client's next request may come
                await send(message)

            await self.app(scope, receive, send_timed)
