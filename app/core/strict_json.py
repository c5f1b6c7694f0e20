"""Strict JSON request bodies: ``NaN``, ``Infinity`` and numbers that overflow to infinity are refused.

Python's :func:`json.loads` accepts ``NaN`` and ``Infinity`` (not JSON) and
turns ``1e400`` into ``inf``; a physics service must not compute with
either. The refusal is a ``json_invalid`` validation error (422) that says
where the number stands. So are the documents Python cannot hold or answer:
nesting deeper than its parser follows (about a thousand levels), integers
longer than Python converts (4300 digits), and strings with a lone UTF-16
surrogate (``"\\ud800"``: a valid JSON escape, but no Unicode text, so no
answer could echo it).
"""

from __future__ import annotations

import json
import math
import re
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


#: A JSON escape of a UTF-16 surrogate (``\\ud800`` ... ``\\udfff``): only these can make a lone one (UTF-8 text
#: cannot hold one), so documents without any skip the search for them.
_SURROGATE_ESCAPE = re.compile(r"\\u[dD][89a-fA-F]")


def _lone_surrogate(value: Any) -> str | None:
    """The dotted path of the first string (or key) holding a lone surrogate, or None. Without recursion."""
    pending: list[tuple[Any, str]] = [(value, "body")]
    while pending:
        item, path = pending.pop()
        if isinstance(item, str):
            try:
                item.encode("utf-8")
            except UnicodeEncodeError:
                return path
        elif isinstance(item, (dict, list)):
            entries = item.items() if isinstance(item, dict) else enumerate(item)
            for key, child in entries:
                pending.append((child, f"{path}.{key}"))
                if isinstance(key, str):
                    pending.append((key, f"{path} (a key)"))
    return None


def loads_strict(document: bytes | str) -> Any:
    """:func:`json.loads` that raises :class:`json.JSONDecodeError` on non-finite numbers, nesting deeper than it
    follows, integers too long to convert and lone surrogates."""
    try:
        text = document.decode("utf-8") if isinstance(document, bytes) else document
    except UnicodeDecodeError as exc:                 # JSON is UTF-8 (RFC 8259): a 422 like any unreadable JSON
        raise json.JSONDecodeError(f"the body is not UTF-8 text ({exc.reason})", "", exc.start) from None
    try:
        value = json.loads(text, parse_constant=_reject_constant, parse_float=_finite_float)
    except _NonFinite as exc:
        raise json.JSONDecodeError(f"{exc.text} is not a finite number (JSON has no NaN or Infinity)",
                                   text, max(text.find(exc.text), 0)) from None
    except json.JSONDecodeError:
        raise
    except RecursionError:                            # nested deeper than the parser can follow
        raise json.JSONDecodeError("arrays and objects nest deeper than the parser follows", text, 0) from None
    except ValueError as exc:                         # an integer longer than Python converts (4300 digits)
        raise json.JSONDecodeError(f"a number cannot be read: {exc}", text, 0) from None
    where = _lone_surrogate(value) if _SURROGATE_ESCAPE.search(text) else None
    if where is not None:
        raise json.JSONDecodeError(f"{where} holds a lone UTF-16 surrogate (an escape such as \\ud800 without its "
                                   "pair): strings must be Unicode text", text, 0)
    return value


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
