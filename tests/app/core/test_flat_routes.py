"""Routers added flat serve and document what the same routers included would."""

from __future__ import annotations

from typing import Annotated

import pytest
from fastapi import APIRouter, Depends, FastAPI, Header, Response
from fastapi.routing import APIRoute
from fastapi.testclient import TestClient
from pydantic import BaseModel
from starlette.routing import Mount

from app.api.access import authorize
from app.api.router import API_ROOT
from app.core import openapi
from app.core.config import Settings
from app.core.flat_routes import add_flat
from app.core.strict_json import StrictJSONRoute
from app.main import ROUTERS, create_app


def _service_shaped(flat: bool) -> FastAPI:
    """An application with the service's routers and application-wide settings, added flat or included."""
    app = FastAPI(dependencies=[Depends(authorize)], generate_unique_id_function=openapi.operation_id)
    for prefix, router in ROUTERS:
        if flat:
            add_flat(app, router, prefix)
        else:
            app.include_router(router, prefix=prefix)
    return app


def test_the_service_routers_document_the_same_operations_flat_as_included():
    flat, included = _service_shaped(flat=True).openapi(), _service_shaped(flat=False).openapi()
    assert list(flat["paths"]) == list(included["paths"])                  # the same order too
    assert flat == included


class Item(BaseModel):
    name: str
    extra: str = "default"


def _toy(flat: bool) -> tuple[FastAPI, list[str]]:
    """A router with its own prefix, tags, dependencies and route class, under application-wide dependencies; the
    list records the order the dependencies ran in."""
    ran: list[str] = []

    def application_wide():
        ran.append("application")

    def router_wide():
        ran.append("router")

    def route_own(x_tag: Annotated[str, Header()] = "none"):
        ran.append(f"route {x_tag}")

    router = APIRouter(prefix="/items", tags=["items"], dependencies=[Depends(router_wide)],
                       route_class=StrictJSONRoute)

    @router.post("", status_code=201, response_model=Item, dependencies=[Depends(route_own)], summary="Make one")
    def make(item: Item) -> dict:
        return {"name": item.name.upper(), "ignored": 1}

    @router.get("/{item_id}", responses={404: {"description": "none"}})
    def read(item_id: int, response: Response) -> Item:
        response.headers["X-Read"] = str(item_id)
        return Item(name=f"item {item_id}")

    app = FastAPI(dependencies=[Depends(application_wide)])
    if flat:
        add_flat(app, router, "/v1")
    else:
        app.include_router(router, prefix="/v1")
    return app, ran


@pytest.mark.parametrize("flat", [False, True], ids=["included", "flat"])
def test_a_flat_route_runs_the_dependencies_and_answers_as_an_included_one(flat):
    app, ran = _toy(flat)
    client = TestClient(app)
    made = client.post("/v1/items", json={"name": "cord"}, headers={"X-Tag": "t"})
    assert (made.status_code, made.json()) == (201, {"name": "CORD", "extra": "default"})   # the response model
    assert ran == ["application", "router", "route t"]
    read = client.get("/v1/items/7")
    assert (read.status_code, read.json(), read.headers["X-Read"]) == (200, {"name": "item 7", "extra": "default"}, "7")
    assert client.get("/v1/items/x").status_code == 422                     # the path's type
    assert client.delete("/v1/items").status_code == 405
    assert client.get("/items/7").status_code == 404                         # only under the prefix
    if flat:
        assert {type(route) for route in app.routes if isinstance(route, APIRoute)} == {StrictJSONRoute}


def test_the_toy_router_documents_the_same_operations_flat_as_included():
    assert _toy(flat=True)[0].openapi() == _toy(flat=False)[0].openapi()


def test_the_service_application_has_only_plain_routes():
    """No included-router node is left for a request to resolve: what flat means."""
    app = create_app(Settings(database_url="sqlite://", worker_processes=0, warm_up_solver=False))
    api_routes = [route for route in app.routes if isinstance(route, APIRoute)]
    assert {type(route).__name__ for route in app.routes} <= {"APIRoute", "StrictJSONRoute", "Route", "Mount"}
    assert sum(len(router.routes) for _, router in ROUTERS) <= len(api_routes)
    (design_post,) = [route for route in api_routes if route.path == f"{API_ROOT}/designs" and "POST" in route.methods]
    assert isinstance(design_post, StrictJSONRoute)


def test_a_router_holding_anything_but_fastapi_routes_is_refused():
    router = APIRouter()
    router.routes.append(Mount("/files", app=FastAPI()))
    with pytest.raises(TypeError, match="include its router"):
        add_flat(FastAPI(), router)
