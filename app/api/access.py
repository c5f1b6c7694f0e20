"""Who may call what: one dependency on every route of the application.

The role a request needs comes from its HTTP method (reads: viewer; writes:
engineer; deletes: admin) unless :data:`EXCEPTIONS` names its route, so a
route added anywhere in the application is covered without being listed.

The key travels as ``Authorization: Bearer <key>`` (browsers may keep it in
the ``catapult_key`` cookie the login page sets). With no key in the
database, a server bound to a loopback address runs open: every caller is
the one local user, ``anonymous``, with every right. Once any key exists,
every request needs one, whatever the address.
"""

from __future__ import annotations

import logging
from typing import Annotated, Any

from fastapi import Depends, FastAPI, Request
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from sqlalchemy.orm import Session, sessionmaker
from starlette.concurrency import run_in_threadpool
from starlette.routing import compile_path

from app.core import auth
from app.core.auth import Principal, Role
from app.core.errors import PROBLEM_MEDIA_TYPE, Problem
from app.services import keys

log = logging.getLogger(__name__)

KEY_COOKIE = auth.KEY_COOKIE

#: The role each method needs, unless :data:`EXCEPTIONS` says otherwise.
METHOD_ROLES = {"GET": Role.VIEWER, "HEAD": Role.VIEWER, "OPTIONS": Role.VIEWER, "POST": Role.ENGINEER,
                "PUT": Role.ENGINEER, "PATCH": Role.ENGINEER, "DELETE": Role.ADMIN}
#: (method, route path) -> the role it needs; ``None``: anyone, key or not. HEAD is checked as GET.
EXCEPTIONS: dict[tuple[str, str], Role | None] = {
    ("GET", "/health"): None,
    ("GET", "/static/{name}"): None,
    ("GET", "/login"): None,
    ("POST", "/login"): None,
    ("GET", "/api/v1/keys"): Role.ADMIN,
    ("POST", "/api/v1/keys"): Role.ADMIN,
    ("GET", "/api/v1/audit"): Role.ADMIN,
    ("POST", "/api/v1/cords/{cord_id}/approve"): Role.ADMIN,
}

bearer = HTTPBearer(auto_error=False, scheme_name="ApiKey",
                    description="An API key (`catapult keys create`, or POST /api/v1/keys): "
                                "`Authorization: Bearer <key>`. Not needed on a server running open (bound to "
                                "127.0.0.1 with no key in its database): see /health.")


class AccessGate:
    """Whether this server runs open, and the principal of a presented key."""

    def __init__(self, sessions: sessionmaker[Session], host: str, database_url: str | None = None):
        self.sessions = sessions
        self.host = host
        self._keys_seen = False          # sticky: once keys exist, they always will (revoked ones count)
        #: Asked on the event loop (an SQLite file); else the session, in a thread.
        self._probe = keys.KeyProbe.for_url(database_url) if database_url else None

    def _keys_exist_now(self) -> bool:
        with self.sessions() as session:
            return keys.any_key_exists(session)

    async def is_open_now(self) -> bool:
        """:meth:`is_open`, on the event loop when the answer needs no session (not loopback, keys seen, or the
        probe can tell), else in a thread."""
        if not auth.is_loopback(self.host) or self._keys_seen:
            return False
        seen = self._probe.keys_exist() if self._probe is not None else None
        if seen is None:
            return await run_in_threadpool(self.is_open)
        self._keys_seen = seen
        return not seen

    def keys_exist(self) -> bool:
        if not self._keys_seen:
            self._keys_seen = self._keys_exist_now()
        return self._keys_seen

    def is_open(self) -> bool:
        """No key exists and only this machine can connect."""
        return auth.is_loopback(self.host) and not self.keys_exist()

    def describe(self) -> dict[str, str]:
        if self.is_open():
            return {"mode": "open", "detail": "no API key exists and the server is bound to a loopback address: "
                                              "every request is served as the one local user (anonymous)"}
        return {"mode": "keys", "detail": "every request needs Authorization: Bearer <key>"}

    def principal_of(self, presented: str) -> Principal | None:
        with self.sessions() as session:
            return keys.authenticate(session, presented)

    async def principal_of_now(self, presented: str) -> Principal | None:
        """:meth:`principal_of`, on the event loop when the probe can tell, else in a thread."""
        if self._probe is not None:
            told, principal = self._probe.principal_of(presented)
            if told:
                return principal
        return await run_in_threadpool(self.principal_of, presented)


#: The exceptions as (method, compiled path pattern, role): matched against the request's path, so the table
#: needs nothing from the router's internals.
_EXCEPTION_PATTERNS = [(method, compile_path(path)[0], role) for (method, path), role in EXCEPTIONS.items()]


def required_role(method: str, path: str) -> Role | None:
    """The role ``method path`` needs (``None``: public)."""
    method = "GET" if method == "HEAD" else method
    for listed_method, pattern, role in _EXCEPTION_PATTERNS:
        if listed_method == method and pattern.match(path):
            return role
    return METHOD_ROLES.get(method, Role.ADMIN)


def unauthorized(detail: str, error: str | None = None) -> Problem:
    challenge = 'Bearer realm="catapult"' + (f', error="{error}"' if error else "")
    return Problem(401, detail, slug="unauthorized", title="An API key is needed",
                   headers={"WWW-Authenticate": challenge})


async def authorize(request: Request,
                    credentials: Annotated[HTTPAuthorizationCredentials | None, Depends(bearer)]) -> Principal | None:
    """The caller of this request (``None`` on a public route without a valid key); 401 / 403 problems otherwise.

    Sets the request's principal (:func:`app.core.auth.set_principal`) for what the route writes.
    """
    gate: AccessGate = request.app.state.access
    needed = required_role(request.method, request.url.path)
    presented = credentials.credentials if credentials else request.cookies.get(KEY_COOKIE)
    principal: Principal | None = None
    if presented:
        principal = await gate.principal_of_now(presented)
        if principal is None and needed is not None:
            raise unauthorized("the API key is not valid (unknown, revoked or mistyped)", "invalid_token")
    elif await gate.is_open_now():
        principal = auth.OPEN_PRINCIPAL
    if needed is None:
        if principal is not None:
            auth.set_principal(principal)
        return principal
    if principal is None:
        browser = "" if request.url.path.startswith("/api/") else " (in a browser: sign in at /login)"
        raise unauthorized(f"{request.method} {request.url.path} needs an API key with role {needed.value} or "
                           f"higher: send it as Authorization: Bearer <key>{browser}")
    if not principal.role.allows(needed):
        raise Problem(403, f"{request.method} {request.url.path} needs role {needed.value}; the key "
                           f"{principal.key_id} ({principal.name}) has role {principal.role.value}",
                      slug="forbidden", title="The key's role is too low", required_role=needed.value,
                      role=principal.role.value)
    auth.set_principal(principal)
    return principal


#: The caller in a route (the same call as the application's dependency: FastAPI runs it once per request).
PrincipalDep = Annotated[Principal | None, Depends(authorize)]


def document_access(app: FastAPI) -> None:
    """Say in the OpenAPI document what :func:`authorize` answers: 401 (with its challenge) on every operation that
    needs a key, 403 on those that need more than a viewer's."""
    generate = app.openapi

    def openapi() -> dict[str, Any]:
        schema = generate()
        problem = {PROBLEM_MEDIA_TYPE: {"schema": {"$ref": "#/components/schemas/ProblemDocument"}}}
        for path, operations in schema.get("paths", {}).items():
            for method, operation in operations.items():
                # A server running open needs no key: the key is one way in, "none" ({}) the other.
                if {} not in operation.setdefault("security", [{"ApiKey": []}]):
                    operation["security"].append({})
                needed = required_role(method.upper(), path)
                if needed is None:
                    continue
                responses = operation.setdefault("responses", {})
                responses.setdefault("401", {
                    "description": "No API key, or one that is not valid", "content": problem,
                    "headers": {"WWW-Authenticate": {"description": "Bearer: how to send the key",
                                                     "schema": {"type": "string"}}}})
                if needed is not Role.VIEWER:
                    responses.setdefault("403", {"description": f"The key's role is below {needed.value}",
                                                 "content": problem})
        return schema

    app.openapi = openapi  # type: ignore[method-assign]
