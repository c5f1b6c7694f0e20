"""The error document (RFC 9457 problem details), for the OpenAPI description."""

from __future__ import annotations

from typing import Any

from pydantic import Field

from app.core.errors import PROBLEM_MEDIA_TYPE
from app.schemas.base import ResponseModel


class FieldError(ResponseModel):
    location: list[str | int] = Field(description="Path of the bad field, starting with body, query or path")
    field: str = Field(description="The same path, dotted, without the leading part")
    reason: str = Field(description="What is wrong and, where there is one, the limit")
    type: str = Field(description="Machine-readable error code (pydantic's, or the service's)")
    limit: dict[str, Any] | None = Field(None, description="The bound the value broke, e.g. {\"le\": 45}")
    input: Any = Field(None, description="The value given, when it is a single value")


class ProblemDocument(ResponseModel):
    type: str = Field(description="A URI naming the kind of problem (/problems/<slug>; about:blank when only "
                                  "the status says it)")
    title: str
    status: int
    detail: str
    instance: str | None = Field(None, description="The request path")
    errors: list[FieldError] | None = Field(None, description="For validation errors: one entry per bad field")
    reason: str | None = Field(None, description="For a configuration that cannot launch: cannot_start, "
                                                 "stops_on_rail, elongation_out_of_range or invalid_input")
    details: dict[str, Any] | None = Field(None, description="The solver's figures that say by how much")


_DESCRIPTIONS = {
    400: "The body could not be read",
    401: "No API key, or one that is not valid (WWW-Authenticate says how to send one)",
    403: "The key's role is too low for this operation",
    404: "No such resource",
    409: "The id is taken",
    413: "The body exceeds the service's max_body_bytes",
    422: "Invalid input (errors lists each field), or a configuration that cannot launch (reason, details)",
    503: "The solver is unavailable or a worker died; retry",
    504: "The solver did not answer within the time limit",
}


def problem_responses(*statuses: int) -> dict[int | str, dict[str, Any]]:
    """``responses=`` for a route: these statuses answer a :class:`ProblemDocument`."""
    return {status: {"model": ProblemDocument, "description": _DESCRIPTIONS[status],
                     "content": {PROBLEM_MEDIA_TYPE: {}}} for status in statuses}
