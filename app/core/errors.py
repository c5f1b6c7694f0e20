"""Errors as ``application/problem+json`` (RFC 9457).

Every error the service answers has ``type``, ``title``, ``status``,
``detail`` and ``instance``; validation errors add ``errors``, one entry per
bad field with its ``location``, dotted ``field``, ``reason`` and, where the
schema has one, the ``limit`` it broke. Domain errors (a configuration that
cannot launch) add the solver's ``reason`` code and the figures that say by
how much.
"""

from __future__ import annotations

import json
import logging
from http import HTTPStatus
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.routing import compile_path

from app.core.json_values import json_safe
from app.core.solver_fields import in_request_terms, request_path
from solver.domain import LaunchError

log = logging.getLogger(__name__)

PROBLEM_MEDIA_TYPE = "application/problem+json"
#: ``type`` URIs are relative to the service; docs/api.md lists them.
PROBLEM_TYPE_PREFIX = "/problems/"


def _rebuilt_problem(status: int, detail: str, members: dict[str, Any]) -> "Problem":
    return Problem(status, detail, **members)


class ProblemResponse(JSONResponse):
    media_type = PROBLEM_MEDIA_TYPE

    def render(self, content: Any) -> bytes:
        # A problem may echo what it was sent; text that is not Unicode (a lone surrogate) is escaped, not a 500.
        return json.dumps(content, ensure_ascii=False, allow_nan=False, separators=(",", ":")) \
            .encode("utf-8", "backslashreplace")


class Problem(Exception):
    """An error answered as a problem document; raise it anywhere below a route."""

    def __init__(self, status: int, detail: str, *, slug: str | None = None, title: str | None = None,
                 errors: list[dict[str, Any]] | None = None, headers: dict[str, str] | None = None,
                 **extensions: Any):
        super().__init__(detail)
        self.status = status
        self.detail = detail
        self.slug = slug
        self.title = title or HTTPStatus(status).phrase
        self.errors = errors
        self.headers = headers
        self.extensions = extensions

    def __reduce__(self):
        # Whole across a pickle (a problem raised in a solver worker reaches the server as raised): an exception
        # pickles as its class and ``args`` by default, and this one's ``__init__`` takes more than the detail.
        return _rebuilt_problem, (self.status, self.detail, {"slug": self.slug, "title": self.title,
                                                             "errors": self.errors, "headers": self.headers,
                                                             **self.extensions})

    def document(self, instance: str | None = None) -> dict[str, Any]:
        body: dict[str, Any] = {
            "type": PROBLEM_TYPE_PREFIX + self.slug if self.slug else "about:blank",
            "title": self.title,
            "status": self.status,
            "detail": self.detail,
        }
        if instance:
            body["instance"] = instance
        if self.errors is not None:
            body["errors"] = self.errors
        body.update(self.extensions)
        return body

    def response(self, request: Request | None = None) -> ProblemResponse:
        instance = request.url.path if request is not None else None
        return ProblemResponse(self.document(instance), status_code=self.status, headers=self.headers)


def not_found(what: str, identifier: str) -> Problem:
    return Problem(404, f"no {what} with id {identifier!r}", slug="not-found")


def content_too_large(limit_bytes: int) -> Problem:
    return Problem(413, f"the request body exceeds the limit of {limit_bytes} bytes", slug="content-too-large",
                   limit_bytes=limit_bytes)


def launch_problem(reason: str, message: str, details: dict[str, Any],
                   location: tuple[str | int, ...] = ()) -> Problem:
    """A solver :class:`~solver.domain.LaunchError` as a 422 problem (``location``: where its block sits).

    The input the solver names (``details["field"]``, and in ``message``) is named by its request path
    (:mod:`app.core.solver_fields`).
    """
    details = json_safe(details)
    if "field" in details:
        details = {**details, "field": request_path(str(details["field"]))}
    message = in_request_terms(message)
    if reason == "invalid_input":
        path = [*location, *str(details.get("field", "body")).split(".")]
        errors = [{"location": ["body", *path], "field": ".".join(str(p) for p in path), "reason": message,
                   "type": "invalid_input"}]
        return Problem(422, message, slug="invalid-input", title="Invalid input", errors=errors,
                       reason=reason, details=details)
    return Problem(422, message, slug=reason.replace("_", "-"), title="The configuration cannot launch",
                   reason=reason, details=details)


def _field_path(location: tuple[Any, ...]) -> str:
    parts = list(location[1:]) if location and location[0] in ("body", "query", "path", "header") else list(location)
    return ".".join(str(p) for p in parts) or str(location[0] if location else "body")


_LIMIT_KEYS = ("ge", "gt", "le", "lt", "min_length", "max_length", "expected", "pattern")


def _error_entry(error: dict[str, Any]) -> dict[str, Any]:
    location = tuple(error.get("loc", ()))
    context = error.get("ctx") or {}
    if error.get("type") == "json_invalid":          # FastAPI puts the character position in the location
        return {"location": ["body"], "field": "body", "type": "json_invalid",
                "reason": f"invalid JSON at character {location[-1]}: {context.get('error', 'cannot be parsed')}"}
    entry: dict[str, Any] = {
        "location": [json_safe(p) for p in location],
        "field": _field_path(location),
        "reason": error.get("msg", "invalid"),
        "type": error.get("type", "value_error"),
    }
    if getattr(error.get("input"), "explicit_null", False):
        entry.update(reason="null is not accepted here: leave the member out for its default", type="null_not_allowed",
                     input=None)
        return entry
    limits = {k: json_safe(v) for k, v in context.items() if k in _LIMIT_KEYS}
    if limits:
        entry["limit"] = limits
    value = error.get("input")
    if value is None or isinstance(value, (bool, int, float)):
        entry["input"] = json_safe(value)
    elif isinstance(value, str):
        entry["input"] = value[:200]
    return entry


def validation_errors(errors: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Pydantic's errors as problem ``errors`` entries."""
    return [_error_entry(error) for error in errors]


def validation_problem(errors: list[dict[str, Any]]) -> Problem:
    entries = validation_errors(errors)
    summary = "; ".join(f"{e['field']}: {e['reason']}" for e in entries[:5])
    more = f" (and {len(entries) - 5} more)" if len(entries) > 5 else ""
    count = f"{len(entries)} invalid field{'s' if len(entries) != 1 else ''}"
    return Problem(422, f"{count}: {summary}{more}", slug="validation-error",
                   title="The request is not valid", errors=entries)


async def _problem_handler(request: Request, exc: Problem) -> ProblemResponse:
    return exc.response(request)


async def _validation_handler(request: Request, exc: RequestValidationError) -> ProblemResponse:
    return validation_problem(list(exc.errors())).response(request)


def _allowed_methods(request: Request) -> set[str]:
    """Methods of every operation on this path (Starlette's Allow names only the first route's).

    Where a fixed path and a template both match (``/designs/robust`` and ``/designs/{design_id}``), the
    fixed one is what the path names: only the paths with the fewest parameters count.
    """
    matching = [(path.count("{"), operations) for path, operations in request.app.openapi().get("paths", {}).items()
                if compile_path(path)[0].match(request.url.path)]
    fewest = min((count for count, _ in matching), default=0)
    methods = {method.upper() for count, operations in matching if count == fewest for method in operations}
    return methods | ({"HEAD"} if "GET" in methods else set())


async def _http_handler(request: Request, exc: StarletteHTTPException) -> ProblemResponse:
    status = exc.status_code
    headers = dict(exc.headers or {})
    if status == 413:
        return content_too_large(request.app.state.settings.max_body_bytes).response(request)
    detail = exc.detail if isinstance(exc.detail, str) else HTTPStatus(status).phrase
    if status == 404 and detail == "Not Found":
        detail = f"no resource at {request.url.path}"
    elif status == 405:
        headers["Allow"] = ", ".join(sorted(_allowed_methods(request))) or headers.get("Allow", "")
        detail = f"{request.method} is not allowed on {request.url.path}; allowed: {headers['Allow']}"
    slug = {404: "not-found", 405: "method-not-allowed"}.get(status)
    return Problem(status, detail, slug=slug, headers=headers).response(request)


async def _launch_handler(request: Request, exc: LaunchError) -> ProblemResponse:
    return launch_problem(exc.reason, exc.message, exc.details).response(request)


async def _unhandled_handler(request: Request, exc: Exception) -> ProblemResponse:
    log.exception("unhandled error on %s %s", request.method, request.url.path, exc_info=exc)
    return Problem(500, "the service failed on this request; it has been logged", slug="internal-error") \
        .response(request)


def _document_problems(app: FastAPI) -> None:
    """Make the OpenAPI document say what is sent: error responses are ``application/problem+json`` documents.

    FastAPI documents a response ``model`` under ``application/json`` (leaving the problem media type without
    a schema) and adds a default 422 ``HTTPValidationError`` in ``application/json`` to every operation with
    parameters; the handlers above answer both as problem documents.
    """
    generate = app.openapi

    def openapi() -> dict[str, Any]:
        schema = generate()
        if "ProblemDocument" not in schema.get("components", {}).get("schemas", {}):
            return schema
        problem = {"schema": {"$ref": "#/components/schemas/ProblemDocument"}}
        for operations in schema.get("paths", {}).values():
            for operation in operations.values():
                for status, response in operation.get("responses", {}).items():
                    content = response.get("content", {})
                    default_422 = status == "422" and content.get("application/json", {}).get("schema", {}) \
                        .get("$ref", "").endswith("/HTTPValidationError")
                    if PROBLEM_MEDIA_TYPE in content or default_422:
                        response["content"] = {PROBLEM_MEDIA_TYPE: problem}
        return schema

    app.openapi = openapi  # type: ignore[method-assign]


def install_problem_handlers(app: FastAPI) -> None:
    app.add_exception_handler(Problem, _problem_handler)
    app.add_exception_handler(RequestValidationError, _validation_handler)
    app.add_exception_handler(StarletteHTTPException, _http_handler)
    app.add_exception_handler(LaunchError, _launch_handler)
    app.add_exception_handler(Exception, _unhandled_handler)
    _document_problems(app)
