"""Base models and the one way fields are declared: with a unit, a range and a description."""

from __future__ import annotations

import copy
import functools
import hashlib
import json
import types
from datetime import datetime
from typing import Annotated, Any, Union, get_args, get_origin

from pydantic import (BaseModel, BeforeValidator, ConfigDict, Field, GetJsonSchemaHandler,
                      SerializerFunctionWrapHandler, ValidationInfo, model_serializer, model_validator)
from pydantic_core import CoreSchema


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


def _omissible(field: Any) -> bool:
    """A field that may be left out, defaulting to ``None``: absent means omitted, never ``null``."""
    annotation = field.annotation
    if get_origin(annotation) is Annotated:
        annotation = get_args(annotation)[0]
    optional = get_origin(annotation) in (Union, types.UnionType) and type(None) in get_args(annotation)
    return optional and not field.is_required() and field.default is None


@functools.cache
def _omissible_keys(model: type[BaseModel]) -> tuple[str, ...]:
    """A model's omissible members, as serialized, worked out once: walking the annotations on every dump took
    half of a batch case's preparation (the filled request is dumped) and a share of every response."""
    return tuple(field.serialization_alias or name for name, field in model.model_fields.items() if _omissible(field))


class OmittedWhenAbsent(BaseModel):
    """A document whose optional members are left out when they have no value, never sent as ``null``.

    The schema says so (such a member is optional and not nullable), the
    serializer leaves them out, and input refuses an explicit ``null`` for
    them (omit the member instead), so what the schema says, the service
    sends and accepts. A generated client then reads them as "unset or a
    value" rather than "unset, null or a value".
    """

    @model_serializer(mode="wrap")
    def _leave_out_absent(self, handler: SerializerFunctionWrapHandler):  # no return type: the fields' schema
        data = handler(self)
        if isinstance(data, dict):
            for key in _omissible_keys(type(self)):
                if key in data and data[key] is None:
                    del data[key]
        return data

    @classmethod
    def __get_pydantic_json_schema__(cls, core_schema: CoreSchema, handler: GetJsonSchemaHandler) -> dict[str, Any]:
        schema = handler(core_schema)
        target = handler.resolve_ref_schema(schema)
        for name, prop in target.get("properties", {}).items():
            field = cls.model_fields.get(name)
            if field is None or not _omissible(field) or "anyOf" not in prop:
                continue
            values = [option for option in prop.pop("anyOf") if option != {"type": "null"}]
            if len(values) == 1:
                prop.update(values[0])
            else:
                prop["anyOf"] = values
            if "default" in prop and prop["default"] is None:
                del prop["default"]
        if "required" in target:    # serialization mode may list every defaulted member; these may be absent
            target["required"] = [name for name in target["required"]
                                  if not (name in cls.model_fields and _omissible(cls.model_fields[name]))]
            if not target["required"]:
                del target["required"]
        return schema


def _without_nulls(value: Any) -> Any:
    """A stored request with its ``null`` members dropped (stored before they were left out)."""
    if isinstance(value, dict):
        return {key: _without_nulls(item) for key, item in value.items() if item is not None}
    if isinstance(value, list):
        return [_without_nulls(item) for item in value]
    return value


#: A stored request, read back as the request model (``null`` members, as older cases stored them, dropped).
StoredRequest = BeforeValidator(_without_nulls)


class _ExplicitNull:
    """``null`` for a member that is omitted when absent: refused by the field's own validator, at its location."""

    explicit_null = True            # app.core.errors words the refusal

    def __repr__(self) -> str:
        return "null"


class _WrongJsonType:
    """A value of the wrong JSON type, wrapped so that the field's own validator refuses it, at its location."""

    def __init__(self, value: Any):
        self.value = value

    def __repr__(self) -> str:
        return repr(self.value)


@functools.cache
def _json_type_plan(model: type[BaseModel]) -> dict[str, tuple[set[Any], bool]]:
    """Per request model, each field's admitted JSON scalar types and whether it is omissible: worked out once, not
    on every validation (walking the annotations took most of a large batch's validation time)."""
    return {name: (_scalar_types(field.annotation), _omissible(field)) for name, field in model.model_fields.items()}


class RequestModel(OmittedWhenAbsent):
    """Input: unknown fields are errors (a typo must not silently fall back to a default).

    An optional member is omitted, not ``null`` (:class:`OmittedWhenAbsent`).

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
        plan = _json_type_plan(cls)
        for name, value in data.items():
            if name not in plan:
                continue
            admitted, omissible = plan[name]
            if value is None and omissible:
                checked[name] = _ExplicitNull()
            elif _wrong_json_type(value, admitted):
                checked[name] = _WrongJsonType(value)
            elif isinstance(value, list):
                inner = {t for kind, t in (a for a in admitted if isinstance(a, tuple))}
                checked[name] = [_WrongJsonType(v) if _wrong_json_type(v, inner) else v for v in value]
        return checked


class ResponseModel(BaseModel):
    """Output: documents what the service answers.

    Every member is always sent (a defaulted one too), so the schema lists
    them all as required; ``null`` only where the type says a value can be
    absent.
    """

    model_config = ConfigDict(extra="allow", json_schema_serialization_defaults_required=True)


def _response_model_in(annotation: Any) -> tuple[str, type[ResponseModel]] | None:
    """The response model an annotation holds, and how: ``("one", M)`` for ``M`` or ``M | None``, ``("list", M)``
    for a list of them, ``("dict", M)`` for a mapping to them; None for anything else (a scalar, a request model)."""
    if get_origin(annotation) is Annotated:
        return _response_model_in(get_args(annotation)[0])
    if get_origin(annotation) in (Union, types.UnionType):
        held = [found for arg in get_args(annotation) if arg is not type(None)
                for found in [_response_model_in(arg)] if found is not None]
        return held[0] if len(held) == 1 and len(get_args(annotation)) <= 2 else None
    if get_origin(annotation) is list:
        inner = _response_model_in(get_args(annotation)[0])
        return ("list", inner[1]) if inner is not None and inner[0] == "one" else None
    if get_origin(annotation) is dict:
        inner = _response_model_in(get_args(annotation)[1])
        return ("dict", inner[1]) if inner is not None and inner[0] == "one" else None
    if isinstance(annotation, type) and issubclass(annotation, ResponseModel):
        return ("one", annotation)
    return None


@functools.cache
def _served_plan(model: type[ResponseModel]) -> tuple[tuple[tuple[str, Any], ...],
                                                      tuple[tuple[str, str, type[ResponseModel]], ...]]:
    """Per response model, worked out once: the members with a plain default (None, a number, an empty list...),
    and the members that hold response models."""
    defaults, nested = [], []
    for name, field in model.model_fields.items():
        key = field.serialization_alias or name
        if not field.is_required():
            default = field.get_default(call_default_factory=True)
            if default is None or isinstance(default, (bool, int, float, str, list, dict)):
                defaults.append((key, default))
        held = _response_model_in(field.annotation)
        if held is not None:
            nested.append((key, *held))
    return tuple(defaults), tuple(nested)


def as_served(model: type[ResponseModel], document: dict[str, Any]) -> dict[str, Any]:
    """``document`` (changed in place, and returned) with every member ``model`` sends: a member left out gets its
    default, as validating the document and serializing it would give it, in the nested response models too.

    A route that answers a document built this way can send its JSON as it is, without validating it against its
    response model on every request (the tests check that the two agree)."""
    defaults, nested = _served_plan(model)
    for key, default in defaults:
        if key not in document:
            document[key] = copy.copy(default)
    for key, how, inner in nested:
        value = document.get(key)
        if how == "one" and isinstance(value, dict):
            as_served(inner, value)
        elif how == "list" and isinstance(value, list):
            for item in value:
                if isinstance(item, dict):
                    as_served(inner, item)
        elif how == "dict" and isinstance(value, dict):
            for item in value.values():
                if isinstance(item, dict):
                    as_served(inner, item)
    return document


@functools.cache
def served_form(model: type[ResponseModel]) -> str:
    """A fingerprint of the documents ``model`` serves: the digest of its JSON schema as served (its members, their
    types and defaults, in the nested models too). A document :func:`as_served` made under a model of the same
    fingerprint is what that model serves, so a stored one can be sent as stored; the fingerprint changes with
    any change to the model, and documents stored before then go through the model again."""
    schema = json.dumps(model.model_json_schema(mode="serialization"), sort_keys=True)
    return hashlib.sha256(schema.encode()).hexdigest()[:32]


def served_instant(instant: datetime) -> str:
    """An instant as a response model serves a ``datetime``: ISO 8601, UTC written ``Z``."""
    text = instant.isoformat()
    return text[:-6] + "Z" if text.endswith("+00:00") else text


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
