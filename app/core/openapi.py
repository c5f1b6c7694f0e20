"""The OpenAPI document as a client generator reads it.

* ``operationId`` is the route function's name (``create_design``,
  ``get_trajectory``): :func:`operation_id`, given to FastAPI as
  ``generate_unique_id_function``, so every route any module adds gets a
  readable id from its function name. Route functions are therefore named
  ``<verb>_<thing>`` and are unique across the service (a test checks).
* A text body (``text/csv``, ``image/svg+xml``, any ``text/*``) is declared
  with ``schema: {type: string}`` even where a route lists only the media
  type: :func:`declare_text_bodies`.
* A request body validated elsewhere than in the route (a batch's cases, in
  a worker process) is still documented as its model: :func:`body_documented_as`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Annotated, Any

from fastapi import Body, FastAPI
from fastapi.responses import PlainTextResponse, Response
from fastapi.routing import APIRoute
from pydantic import BaseModel
from pydantic_core import core_schema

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


@dataclass(frozen=True)
class _DocumentedAs:
    model: type[BaseModel]

    def __get_pydantic_core_schema__(self, source: Any, handler: Any) -> core_schema.CoreSchema:
        # Validates anything; holds the model's schema as a definition, so that the document refers to it by name
        # as it refers to a body of the model's own type.
        model = self.model.__pydantic_core_schema__
        return core_schema.definitions_schema(core_schema.any_schema(), [model])

    def __get_pydantic_json_schema__(self, schema: core_schema.CoreSchema, handler: Any) -> dict[str, Any]:
        handler(schema)                               # generates the definition (the body itself: any JSON)
        return handler(core_schema.definition_reference_schema(self.model.__pydantic_core_schema__["ref"]))


def body_documented_as(model: type[BaseModel]) -> Any:
    """A request body's type: the OpenAPI document (and so a generated client) shows ``model``, the route gets the
    JSON as parsed, unvalidated, and has it validated elsewhere. For a body whose validation is too much work for the
    event loop (a 200-case batch: 7-14 ms on a busy server, in which no other request moves)."""
    return Annotated[Any, Body(), _DocumentedAs(model)]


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
