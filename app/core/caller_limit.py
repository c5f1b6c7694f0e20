"""A cap on each caller's requests in flight, applied before the body is read: more are a 429 problem.

The solver pool bounds the work each caller may queue, but only once a
request has been parsed and validated, and the server parses every body on
its one event loop: a caller sending many large bodies at once (the largest
batches, whole-catalogue designs) holds that loop before its requests ever
reach the queue, and everyone else's requests wait behind it. This pure ASGI
middleware counts each caller's requests from their arrival to their answer
and refuses the one past ``limit`` at once, for the cost of reading its
headers.

A caller is whoever the pool shares its workers between: the API key (the
``Authorization: Bearer`` credential, or the browser's key cookie), else the
client's address. The credential is not checked here (that needs the
database): it is told apart by a digest of what was presented, so a forged
key never counts against the real one, and is refused 401 before its body is
validated. ``/health`` and the static assets are never capped.

The count also tells the solver pool whether a caller keeps several requests
going at once (:func:`others_in_flight`), however short each one: a request
stops counting once the last byte of its answer is sent, since from then on
the client may send its next one.
"""

from __future__ import annotations

import hashlib
from collections import Counter
from collections.abc import Callable
from contextvars import ContextVar

from starlette.datastructures import Headers
from starlette.requests import Request, cookie_parser
from starlette.types import ASGIApp, Receive, Scope, Send

from app.core.auth import KEY_COOKIE
from app.core.errors import Problem

#: Paths never capped: load balancers' health checks and the pages' assets.
UNCAPPED_PREFIXES = ("/health", "/static/")
#: What a refused caller is told to wait [s]: its own requests in flight finish in about this time or free a place.
RETRY_AFTER_S = 1

#: How many requests the caller of the request in hand has in flight now (set by the middleware).
_callers_count: ContextVar[Callable[[], int] | None] = ContextVar("catapult_callers_in_flight", default=None)


def others_in_flight() -> int:
    """How many other requests of the caller of the request in hand are in flight now; 0 outside a request."""
    count = _callers_count.get()
    return max(0, count() - 1) if count is not None else 0


def credential(headers: Headers) -> str | None:
    """The key the request presents (``Authorization: Bearer <key>``, else the key cookie), or None."""
    scheme, _, value = headers.get("authorization", "").partition(" ")
    if scheme.lower() == "bearer" and value.strip():
        return value.strip()
    return cookie_parser(headers.get("cookie", "")).get(KEY_COOKIE) or None


def caller_of_scope(scope: Scope) -> str:
    """Who sent the request: ``key:<digest of the presented key>``, else ``address:<client address>``."""
    presented = credential(Headers(scope=scope))
    if presented is not None:
        return "key:" + hashlib.sha256(presented.encode("utf-8", "surrogatepass")).hexdigest()[:24]
    client = scope.get("client")
    return f"address:{client[0]}" if client else "anonymous"


def too_many_in_flight(limit: int) -> Problem:
    return Problem(429, f"too many requests in flight: at most {limit} of one caller (API key, or address without "
                        "one) are served at once; wait for an answer, or retry after the Retry-After seconds",
                   slug="too-many-requests", title="Too many requests in flight",
                   headers={"Retry-After": str(RETRY_AFTER_S)}, limit_in_flight=limit)


class CallerInFlightLimit:
    """Refuses a caller's request while ``limit`` of its requests are in flight (see the module docstring)."""

    def __init__(self, app: ASGIApp, limit: int) -> None:
        self.app = app
        self.limit = limit
        #: Requests in flight per caller; a caller leaves it when its last one is answered.
        self.in_flight: Counter[str] = Counter()

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http" or scope["path"].startswith(UNCAPPED_PREFIXES):
            await self.app(scope, receive, send)
            return
        caller = caller_of_scope(scope)
        if self.in_flight[caller] >= self.limit:
            await too_many_in_flight(self.limit).response(Request(scope))(scope, receive, send)
            return
        counted = True

        def answered() -> None:
            nonlocal counted
            if counted:
                counted = False
                self.in_flight[caller] -= 1
                if self.in_flight[caller] <= 0:
                    del self.in_flight[caller]

        async def send_counted(message) -> None:
            if message["type"] == "http.response.body" and not message.get("more_body", False):
                answered()                # before the send: once it is out, the client's next request may come
            await send(message)

        self.in_flight[caller] += 1
        _callers_count.set(lambda: self.in_flight[caller])
        try:
            await self.app(scope, receive, send_counted)
        finally:
            answered()
