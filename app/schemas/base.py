"""Base models and the one way fields are declared: with a unit, a range and a description."""

from __future__ import annotations

from datetime import datetime
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationInfo


class RequestModel(BaseModel):
    """Input: unknown fields are errors (a typo must not silently fall back to a default)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, str_strip_whitespace=True)


class ResponseModel(BaseModel):
    """Output: documents what the service answers."""

    model_config = ConfigDict(extra="allow")


def quantity(default: Any = ..., *, description: str, unit: str | None = None, **constraints: Any) -> Any:
    """A field with its unit (``[unit]`` in the description and ``x-unit`` in the schema) and range."""
    text = f"{description} [{unit}]" if unit else description
    extra = {"x-unit": unit} if unit else None
    return Field(default, description=text, json_schema_extra=extra, **constraints)


def above_field(value: float, info: ValidationInfo, other: str, unit: str = "", why: str = "") -> float:
    """For a field validator: ``value`` must exceed the (already validated) field ``other``."""
    bound = info.data.get(other)
    if bound is not None and value <= bound:
        unit = f" {unit}" if unit else ""
        raise ValueError(f"must exceed {other} ({bound:g}{unit}), got {value:g}{unit}{': ' + why if why else ''}")
    return value


class StoredResource(ResponseModel):
    """Something the service stored: its id and when."""

    id: str
    created_at: datetime
