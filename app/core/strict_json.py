"""Strict JSON request bodies: ``NaN``, ``Infinity`` and numbers that overflow to infinity are refused.

Python's :func:`json.loads` accepts ``NaN`` and ``Infinity`` (not JSON) and
turns ``1e400`` into ``inf``; a physics service must not compute with
either. The refusal is a ``json_invalid`` validation error (422) that says
where the number stands.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Coroutine
from typing import Any

from fastapi import Request, Response
from fastapi.routing import APIRoute


class _NonFinite(ValueError):
    def __init__(self, text: str):
        super().__init__(text)
        self.text = text


def _reject_constant(name: str) -> float:
    raise _NonFinite(name)


def _finite_float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise _NonFinite(text)
    return value


def loads_strict(document: bytes | str) -> Any:
    """:func:`json.loads` that raises :class:`json.JSONDecodeError` on non-finite numbers."""
    try:
        text = document.decode("utf-8") if isinstance(document, bytes) else document
    except UnicodeDecodeError as exc:                 # JSON is UTF-8 (RFC 8259): a 422 like any unreadable JSON
        raise json.JSONDecodeError(f"the body is not UTF-8 text ({exc.reason})", "", exc.start) from None
    try:
        return json.loads(text, parse_constant=_reject_constant, parse_float=_finite_float)
    except _NonFinite as exc:
        raise json.JSONDecodeError(f"{exc.text} is not a finite number (JSON has no NaN or Infinity)",
                                   text, max(text.find(exc.text), 0)) from None


class StrictJSONRequest(Request):
    async def json(self) -> Any:
        if not hasattr(self, "_json"):
            self._json = loads_strict(await self.body())
        return self._json


class StrictJSONRoute(APIRoute):
    """Route whose JSON body is parsed by :func:`loads_strict`."""

    def get_route_handler(self) -> Callable[[Request], Coroutine[Any, Any, Response]]:
        handler = super().get_route_handler()

        async def strict_handler(request: Request) -> Response:
            return await handler(StrictJSONRequest(request.scope, request.receive))

        return strict_handler
