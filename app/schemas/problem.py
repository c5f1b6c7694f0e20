"""The error document (RFC 9457 problem details), for the OpenAPI description."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import ConfigDict, Field

from app.core.errors import PROBLEM_MEDIA_TYPE
from app.schemas.base import OmittedWhenAbsent, ResponseModel


class ProblemMember(OmittedWhenAbsent, ResponseModel):
    """A part of a problem document: its optional members are left out when they do not apply."""

    model_config = ConfigDict(json_schema_serialization_defaults_required=False)


class FieldLimit(ProblemMember):
    """The bound a value broke (pydantic's constraint names)."""

    ge: float | None = Field(None, description="Must be at least this")
    gt: float | None = Field(None, description="Must exceed this")
    le: float | None = Field(None, description="Must be at most this")
    lt: float | None = Field(None, description="Must be below this")
    min_length: int | None = Field(None, description="Fewest items or characters")
    max_length: int | None = Field(None, description="Most items or characters")
    expected: str | None = Field(None, description="The values allowed")
    pattern: str | None = Field(None, description="The pattern the text must match")


#: A solver figure: a number, or its name when it is not finite ("inf", "-inf", "nan").
Figure = float | Literal["inf", "-inf", "nan"]


class LaunchDetails(ProblemMember):
    """The solver's figures behind a configuration that cannot launch; which are present depends on ``reason``.

    A figure that is not finite (a cord of vanishing length stretches infinitely) is sent as its name.
    """

    field: str | None = Field(None, description="invalid_input: the dotted path of the input at fault")
    value: str | None = Field(None, description="invalid_input: the value given, as text")
    net_force_n: Figure | None = Field(None, description="cannot_start: net force on the cradle at release [N]")
    travel_reached_m: Figure | None = Field(None, description="stops_on_rail: how far the cradle got [m]")
    shortfall_m: Figure | None = Field(None, description="stops_on_rail: how far short of the rail end [m]")
    start_elongation: Figure | None = Field(None, description="elongation_out_of_range: strain at release [-]")
    limit: Figure | None = Field(None, description="elongation_out_of_range: the cord's strain limit [-]")
    elongation: Figure | None = Field(None, description="elongation_out_of_range: the strain outside the data [-]")
    data_min: Figure | None = Field(None, description="elongation_out_of_range: least strain of the cord's data [-]")
    data_max: Figure | None = Field(None, description="elongation_out_of_range: most strain of the cord's data [-]")


class FieldError(ProblemMember):
    location: list[str | int] = Field(description="Path of the bad field, starting with body, query or path")
    field: str = Field(description="The same path, dotted, without the leading part")
    reason: str = Field(description="What is wrong and, where there is one, the limit")
    type: str = Field(description="Machine-readable error code (pydantic's, or the service's)")
    limit: FieldLimit | None = Field(None, description="The bound the value broke, e.g. {\"le\": 45}")
    input: Any = Field(None, description="The value given, when it is a single value")


class ProblemDocument(ProblemMember):
    type: str = Field(description="A URI naming the kind of problem (/problems/<slug>; about:blank when only "
                                  "the status says it)")
    title: str
    status: int
    detail: str
    instance: str | None = Field(None, description="The request path")
    errors: list[FieldError] | None = Field(None, description="For validation errors: one entry per bad field")
    reason: str | None = Field(None, description="For a configuration that cannot launch: cannot_start, "
                                                 "stops_on_rail, elongation_out_of_range or invalid_input")
    details: LaunchDetails | None = Field(None, description="The solver's figures that say by how much")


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
