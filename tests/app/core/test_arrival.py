"""The arrival stamp: each source's requests in flight, counted from arrival until the last byte of the answer."""

from __future__ import annotations

import asyncio

import httpx
from starlette.applications import Starlette
from starlette.responses import JSONResponse
from starlette.routing import Route

from app.core import arrival


def counting_app(entered: asyncio.Event | None = None, release: asyncio.Event | None = None):
    """An app whose one route answers how many other requests of the caller's source were in flight on arrival;
    for ``?hold=1`` it sets ``entered`` and waits for ``release``."""
    async def route(request):
        seen = arrival.others_in_flight()
        if request.query_params.get("hold"):
            entered.set()
            await release.wait()
        return JSONResponse({"others": seen})

    return arrival.StampArrival(Starlette(routes=[Route("/", route)]))


def client(app, address: str = "192.0.2.1") -> httpx.AsyncClient:
    return httpx.AsyncClient(transport=httpx.ASGITransport(app=app, client=(address, 4000)), base_url="http://test")


def test_requests_one_after_another_never_overlap():
    async def scenario():
        async with client(counting_app()) as http:
            return [(await http.get("/")).json()["others"] for _ in range(3)]

    assert asyncio.run(scenario()) == [0, 0, 0]


def test_a_request_sent_while_another_of_the_same_source_is_in_flight_sees_it():
    async def scenario():
        entered, release = asyncio.Event(), asyncio.Event()
        app = counting_app(entered, release)
        async with client(app) as http, client(app, "192.0.2.2") as stranger:
            held = asyncio.ensure_future(http.get("/", params={"hold": 1}))
            await entered.wait()
            second = (await http.get("/")).json()["others"]
            other_address = (await stranger.get("/")).json()["others"]
            keyed = (await http.get("/", headers={"Authorization": "Bearer k"})).json()["others"]
            release.set()
            first = (await held).json()["others"]
            after = (await http.get("/")).json()["others"]
        return first, second, other_address, keyed, after

    first, second, other_address, keyed, after = asyncio.run(scenario())
    assert (first, second) == (0, 1)
    assert other_address == 0 and keyed == 0           # another address, or a key: another source
    assert after == 0                                  # the held one has been answered: no longer counted
    assert not arrival._in_flight                      # nothing left counted once every answer is out
