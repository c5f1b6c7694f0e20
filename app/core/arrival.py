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


class StampArrival:
    """Stamps each HTTP request with its arrival instant and client address."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http":
            client = scope.get("client")
            stamp(time.monotonic(), client[0] if client else None)
        await self.app(scope, receive, send)
