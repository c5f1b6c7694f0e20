"""The OpenAPI document as a client generator reads it.

* ``operationId`` is the route function's name (``create_design``,
  ``get_trajectory``): :func:`operation_id`, given to FastAPI as
  ``generate_unique_id_function``, so every route any module adds gets a
  readable id from its function name. Route functions are therefore named
  ``<verb>_<thing>`` and are unique across the service (a test checks).
* A text body (``text/csv``, ``image/svg+xml``, any ``text/*``) is declared
  with ``schema: {type: string}`` even where a route lists only the media
  type: :func:`declare_text_bodies`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from fastapi import FastAPI
from fastapi.responses import PlainTextResponse, Response
from fastapi.routing import APIRoute

from app.core import json_values

CSV_MEDIA_TYPE = "text/csv"
SVG_MEDIA_TYPE = "image/svg+xml"
_TEXT_SCHEMA = {"type": "string"}


class CSVResponse(PlainTextResponse):
    media_type = CSV_MEDIA_TYPE


class ServedJSON(Response):
    """A JSON document built as its route's response model serves it (:func:`app.schemas.base.as_served`), sent
    as it is: validating it against the model on every request took a share of the request's time in the server."""

    media_type = "application/json"

    def render(self, content: Any) -> bytes:
        return json_values.dumps(content).encode()


def operation_id(route: APIRoute) -> str:
    """The operation's id: the route function's name (``name=`` where the route is added by a factory)."""
    return route.name


def text_response(media_type: str, description: str) -> dict[str, Any]:
    """A ``responses=`` entry for a body served as text (CSV, SVG)."""
    return {"content": {media_type: {"schema": dict(_TEXT_SCHEMA)}}, "description": description}


def _is_text(media_type: str) -> bool:
    return media_type.startswith("text/") or media_type == SVG_MEDIA_TYPE


def declare_text_bodies(schema: dict[str, Any]) -> dict[str, Any]:
    """Give every text media type of every response a string schema (in place; returned)."""
    for operations in schema.get("paths", {}).values():
        for operation in operations.values():
            for response in operation.get("responses", {}).values():
                for media_type, content in response.get("content", {}).items():
                    if _is_text(media_type) and not content.get("schema"):
                        content["schema"] = dict(_TEXT_SCHEMA)
    return schema


def install(app: FastAPI) -> None:
    """Post-process the app's OpenAPI document (after whatever ``app.openapi`` already does)."""
    generate: Callable[[], dict[str, Any]] = app.openapi

    def openapi() -> dict[str, Any]:
        return declare_text_bodies(generate())      # FastAPI caches the document; this is idempotent

    app.openapi = openapi  # type: ignore[method-assign]
