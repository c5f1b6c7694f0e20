"""POST/GET /api/v1/cord-tests: tensile tests become measured catalogue entries (JSON, or a rig's CSV)."""

from __future__ import annotations

import json
from typing import Any

from fastapi import APIRouter, Request, Response
from pydantic import ValidationError
from starlette.concurrency import run_in_threadpool
from starlette.exceptions import HTTPException

from app.api.deps import BaseCatalogDep, DrawnPlotsDep, SessionDep
from app.core.errors import Problem, validation_problem
from app.core.strict_json import loads_strict
from app.schemas.cord_tests import CordTestRequest, CordTestResponse
from app.schemas.problem import problem_responses
from app.services import cord_tests

router = APIRouter(prefix="/cord-tests", tags=["cords"])

#: Form fields of the CSV upload: the JSON body's metadata, dotted or bare.
_FORM_FIELDS = {
    "cord.id": ("cord", "id"), "cord_id": ("cord", "id"), "id": ("cord", "id"),
    "cord.name": ("cord", "name"), "name": ("cord", "name"),
    "cord.diameter_mm": ("cord", "diameter_mm"), "diameter_mm": ("cord", "diameter_mm"),
    "cord.manufacturer": ("cord", "manufacturer"), "manufacturer": ("cord", "manufacturer"),
    "specimen.gauge_length_m": ("specimen", "gauge_length_m"), "gauge_length_m": ("specimen", "gauge_length_m"),
    "specimen.temperature_c": ("specimen", "temperature_c"), "temperature_c": ("specimen", "temperature_c"),
    "specimen.mass_kg": ("specimen", "mass_kg"), "mass_kg": ("specimen", "mass_kg"),
    "specimen.length_m": ("specimen", "length_m"), "length_m": ("specimen", "length_m"),
}
_NUMBERS = {"diameter_mm", "gauge_length_m", "temperature_c", "mass_kg", "length_m"}

def _inlined(schema: dict[str, Any]) -> dict[str, Any]:
    """A model's JSON schema with its ``$defs`` put in place (the body is read by hand, so FastAPI does not
    register the model under ``components``)."""
    defs = schema.pop("$defs", {})

    def walk(node: Any) -> Any:
        if isinstance(node, dict):
            ref = node.get("$ref", "")
            if ref.startswith("#/$defs/"):
                return walk(dict(defs[ref.removeprefix("#/$defs/")]))
            return {k: walk(v) for k, v in node.items()}
        if isinstance(node, list):
            return [walk(v) for v in node]
        return node

    return walk(schema)


_OPENAPI_BODY = {"requestBody": {"required": True, "content": {
    "application/json": {"schema": _inlined(CordTestRequest.model_json_schema())},
    "multipart/form-data": {"schema": {"type": "object", "required": ["file"], "properties": {
        "file": {"type": "string", "format": "binary",
                 "description": "CSV with a header: strain or extension_mm, force_n, and optionally cycle, direction"},
        **{name: {"type": "string"} for name in _FORM_FIELDS if "." in name},
        "discard_first_cycle": {"type": "boolean"}}}}}}}


def _form_value(name: str, value: str) -> Any:
    key = _FORM_FIELDS[name][1]
    if key in _NUMBERS:
        try:
            return float(value)
        except ValueError:
            return value                          # the schema refuses it, naming the field
    return value


async def _multipart(request: Request) -> tuple[dict[str, Any], str]:
    try:
        form = await request.form()
    except HTTPException as exc:                 # Starlette's 400 for a body that is not multipart: a form problem
        raise _field_problem("file", f"the multipart body could not be read ({exc.detail}): send a "
                                     "multipart/form-data form with the CSV in the field 'file'") from None
    body: dict[str, Any] = {"cord": {}, "specimen": {}}
    csv_text = None
    for name, value in form.multi_items():
        if name == "file":
            raw = await value.read() if hasattr(value, "read") else str(value).encode()
            try:
                csv_text = raw.decode("utf-8")
            except UnicodeDecodeError:
                raise _field_problem("file", "is not UTF-8 text: upload the CSV the rig writes") from None
        elif name == "discard_first_cycle":
            if value not in ("true", "false"):
                raise _field_problem(name, f"{value!r} is not true or false")
            body[name] = value == "true"
        elif name in ("cord", "specimen"):
            try:
                body[name] = loads_strict(value)
            except json.JSONDecodeError:
                raise _field_problem(name, "is not a JSON object") from None
        elif name in _FORM_FIELDS:
            block, key = _FORM_FIELDS[name]
            body[block][key] = _form_value(name, value)
        else:
            raise _field_problem(name, f"unknown form field: the fields are file, discard_first_cycle and "
                                       f"{', '.join(n for n in _FORM_FIELDS if '.' in n)}")
    if csv_text is None:
        raise _field_problem("file", "is missing: upload the test as a CSV file in the form field 'file'")
    return body, csv_text


def _field_problem(field: str, reason: str) -> Problem:
    return Problem(422, f"{field}: {reason}", slug="validation-error", title="The request is not valid",
                   errors=[{"location": ["body", field], "field": field, "reason": reason, "type": "invalid_form"}])


@router.post("", status_code=201, response_model=CordTestResponse, responses=problem_responses(409, 413, 422),
             openapi_extra=_OPENAPI_BODY,
             summary="Fit a tensile test and make (or refine) the cord's measured catalogue entry",
             description="JSON (cord, specimen, samples) or multipart/form-data with the CSV in `file` and the "
                         "metadata as form fields (`cord.id`, `cord.name`, `cord.diameter_mm`, "
                         "`specimen.gauge_length_m`, `specimen.temperature_c`, ...).")
async def create_cord_test(request: Request, response: Response, session: SessionDep,
                           base: BaseCatalogDep) -> dict[str, Any]:
    content_type = request.headers.get("content-type", "")
    csv_text = None
    if content_type.startswith("multipart/form-data"):
        body, csv_text = await _multipart(request)
    else:
        try:
            body = loads_strict(await request.body())
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise Problem(422, f"the body is not valid JSON: {exc}", slug="validation-error",
                          title="The request is not valid") from None
    try:
        parsed = CordTestRequest.model_validate(body)
    except ValidationError as exc:
        raise validation_problem([{**e, "loc": ("body", *e["loc"])} for e in exc.errors()]) from None
    rows = None
    if csv_text is None:
        if parsed.samples is None:
            raise _field_problem("samples", "is missing: give the readings, or upload a CSV as multipart/form-data")
        rows = [sample.model_dump(exclude_none=True) for sample in parsed.samples]
    stored = await run_in_threadpool(cord_tests.add_test, session, base, parsed, rows=rows, csv_text=csv_text)
    response.headers["Location"] = stored["links"]["self"]
    return stored


@router.get("/{test_id}", response_model=CordTestResponse, responses=problem_responses(404),
            summary="One stored tensile test: the samples as given, the fit and the cord entry")
def get_cord_test(test_id: str, session: SessionDep, base: BaseCatalogDep) -> dict[str, Any]:
    return cord_tests.answer(session, base, cord_tests.get_test(session, test_id).response)


@router.get("/{test_id}/plot.svg", responses={**problem_responses(404), 200: {"content": {"image/svg+xml": {}}}},
            response_class=Response, summary="The raw samples and both fitted branches")
def get_cord_test_plot(test_id: str, session: SessionDep, plots: DrawnPlotsDep) -> Response:
    svg = plots.get_or_draw(("cord-test", test_id), lambda: cord_tests.plot_svg(cord_tests.get_test(session, test_id)))
    return Response(svg, media_type="image/svg+xml")
