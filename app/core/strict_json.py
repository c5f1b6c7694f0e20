"""Strict JSON request bodies: ``NaN``, ``Infinity`` and numbers that overflow to infinity are refused.

Python's :func:`json.loads` accepts ``NaN`` and ``Infinity`` (not JSON) and
turns ``1e400`` into ``inf``; a physics service must not compute with
either. The refusal is a ``json_invalid`` validation error (422) that says
where the number stands. So are the documents Python cannot hold or answer:
nesting deeper than :data:`MAX_DEPTH`, integers longer than Python converts
(4300 digits), and strings with a lone UTF-16 surrogate (``"\\ud800"``: valid
JSON escapes, but no Unicode text, so no answer could echo them).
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


#: Deepest nesting of arrays and objects accepted (no request of this service nests more than a few levels).
MAX_DEPTH = 64


def _unicode_text(value: str) -> bool:
    try:
        value.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


def _unreadable(value: Any) -> str | None:
    """Why a parsed document cannot be taken: nesting past :data:`MAX_DEPTH`, or the dotted path of the first string
    (or key) holding a lone surrogate; None when it can. One pass over the values, without recursion."""
    pending: list[tuple[Any, str, int]] = [(value, "body", 0)]
    while pending:
        item, path, depth = pending.pop()
        if isinstance(item, str):
            if not _unicode_text(item):
                return f"{path} holds a lone UTF-16 surrogate (an escape such as \\ud800 without its pair): strings " \
                       "must be Unicode text"
        elif isinstance(item, (dict, list)):
            if depth >= MAX_DEPTH:
                return f"arrays and objects nest more than {MAX_DEPTH} deep (at {path})"
            entries = item.items() if isinstance(item, dict) else enumerate(item)
            for key, child in entries:
                if isinstance(key, str) and not _unicode_text(key):
                    return f"a key in {path} holds a lone UTF-16 surrogate: keys must be Unicode text"
                pending.append((child, f"{path}.{key}", depth + 1))
    return None


def loads_strict(document: bytes | str) -> Any:
    """:func:`json.loads` that raises :class:`json.JSONDecodeError` on non-finite numbers, nesting deeper than
    :data:`MAX_DEPTH`, integers too long to convert and lone surrogates."""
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
        raise json.JSONDecodeError(f"arrays and objects nest more than {MAX_DEPTH} deep", text, 0) from None
    except ValueError as exc:                         # an integer longer than Python converts (4300 digits)
        raise json.JSONDecodeError(f"a number cannot be read: {exc}", text, 0) from None
    reason = _unreadable(value)
    if reason is not None:
        raise json.JSONDecodeError(reason, text, 0)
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
