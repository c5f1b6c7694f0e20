"""Routers added to the application flat: each of their routes registered on the application's own router.

Since FastAPI 0.137, ``include_router`` keeps an included router as one node of the application's routes and
resolves it again on every request: it walks the nodes for their routes' versions, sets and restores the route's
effective context in the scope, and matches the route through it. A route registered on the application's router
is matched as Starlette matches it. Added flat, a router's routes are the routes ``include_router`` would serve:
the same paths, dependencies (the application's first, as an inclusion puts them), tags, responses and OpenAPI
operations (``tests/app/core/test_flat_routes.py`` compares the two applications' documents). The README's
performance section has what it saves.
"""

from __future__ import annotations

import inspect

from fastapi import APIRouter, FastAPI
from fastapi.routing import APIRoute

#: What an :class:`~fastapi.routing.APIRoute` is made of, each read back from the route as declared: its router's
#: prefix, tags and dependencies are in it already. The application's router adds its own dependencies and
#: defaults (response class, operation ids) and its dependency overrides as it adds the route.
_DECLARED = tuple(name for name in inspect.signature(APIRoute.__init__).parameters
                  if name not in ("self", "path", "endpoint", "dependency_overrides_provider"))


def add_flat(app: FastAPI, router: APIRouter, prefix: str = "") -> None:
    """Register every route of ``router`` on ``app``'s router, at ``prefix`` + its path, in its order.

    Raises ``TypeError`` for a route that is not a FastAPI route (a mount, a websocket): include that router
    with ``app.include_router`` instead.
    """
    for route in router.routes:
        if not isinstance(route, APIRoute):
            raise TypeError(f"{route!r} in a router added flat: only FastAPI routes are copied; include its router "
                            f"with app.include_router instead")
        app.router.add_api_route(prefix + route.path, route.endpoint, route_class_override=type(route),
                                 **{name: getattr(route, name) for name in _DECLARED})
