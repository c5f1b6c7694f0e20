"""Base models and the one way fields are declared: with a unit, a range and a description."""

from __future__ import annotations

import types
from datetime import datetime
from typing import Annotated, Any, Union, get_args, get_origin

from pydantic import BaseModel, ConfigDict, Field, ValidationInfo, model_validator


def _scalar_types(annotation: Any) -> set[Any]:
    """``bool`` / ``int`` / ``float`` / ``str`` an annotation admits (through ``Annotated``, ``X | None`` and ``list[X]``)."""
    if get_origin(annotation) is Annotated:
        return _scalar_types(get_args(annotation)[0])
    if get_origin(annotation) in (Union, types.UnionType):
        return set().union(*(_scalar_types(arg) for arg in get_args(annotation)))
    if get_origin(annotation) is list:
        return {("list", t) for arg in get_args(annotation) for t in _scalar_types(arg)}
    return {annotation} & {bool, int, float, str}


def _wrong_json_type(value: Any, admitted: set[Any]) -> bool:
    """A value pydantic's lax mode would convert: 0, 1 or "yes" for a boolean; "5" or false for a number."""
    numeric = bool(admitted & {int, float})
    if bool in admitted and not (numeric or str in admitted):
        return value is not None and not isinstance(value, bool)
    if numeric and bool not in admitted:
        return isinstance(value, bool) or (isinstance(value, str) and str not in admitted)
    return False


class _WrongJsonType:
    """A value of the wrong JSON type, wrapped so that the field's own validator refuses it, at its location."""

    def __init__(self, value: Any):
        self.value = value

    def __repr__(self) -> str:
        return repr(self.value)


class RequestModel(BaseModel):
    """Input: unknown fields are errors (a typo must not silently fall back to a default).

    JSON types are taken as the schema declares them: a boolean is ``true`` or
    ``false`` (not ``0``, ``1`` or ``"yes"``) and a number is neither a string
    nor a boolean (pydantic's lax mode would convert all of these).
    """

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, str_strip_whitespace=True)

    @model_validator(mode="before")
    @classmethod
    def _declared_json_types(cls, data: Any) -> Any:
        if not isinstance(data, dict):
            return data
        checked = dict(data)
        for name, value in data.items():
            field = cls.model_fields.get(name)
            if field is None:
                continue
            admitted = _scalar_types(field.annotation)
            if _wrong_json_type(value, admitted):
                checked[name] = _WrongJsonType(value)
            elif isinstance(value, list):
                inner = {t for kind, t in (a for a in admitted if isinstance(a, tuple))}
                checked[name] = [_WrongJsonType(v) if _wrong_json_type(v, inner) else v for v in value]
        return checked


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
    created_by: str | None = Field(None, description="Key id of whoever created it, or anonymous (a server running "
                                                     "open); null for what was stored before keys existed")
