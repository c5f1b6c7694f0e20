"""The per-caller cap on requests in flight: refused before the body is read, with a problem naming the limit.

An app whose requests wait on an event holds requests in flight for as long as
a test wants, so the counts are exact and no test depends on timing.
"""

from __future__ import annotations

import asyncio

import httpx
import pytest

from app.core.auth import KEY_COOKIE
from app.core.caller_limit import CallerInFlightLimit, caller_of_scope, others_in_flight
from app.core.config import Settings
from app.main import create_app


#: A scenario that has not finished by then is stuck (a request the cap should have refused is waiting): fail it.
STUCK_AFTER_S = 60.0


def run(coroutine):
    return asyncio.run(asyncio.wait_for(coroutine, STUCK_AFTER_S))


class HeldApp:
    """Answers 200 once ``release`` is set; counts the requests it saw and the bodies it read."""

    def __init__(self) -> None:
        self.release = asyncio.Event()
        self.entered = 0
        self.bodies_read = 0

    async def __call__(self, scope, receive, send) -> None:
        self.entered += 1
        message = await receive()
        self.bodies_read += bool(message.get("body"))
        if scope["path"] == "/fail":
            raise RuntimeError("the route failed")
        await self.release.wait()
        await send({"type": "http.response.start", "status": 200, "headers": [(b"content-type", b"text/plain")]})
        await send({"type": "http.response.body", "body": b"ok"})


def client_for(app, address: str = "127.0.0.5") -> httpx.AsyncClient:
    transport = httpx.ASGITransport(app=app, raise_app_exceptions=False, client=(address, 40000))
    return httpx.AsyncClient(transport=transport, base_url="http://testserver")


async def until(condition) -> None:
    while not condition():
        await asyncio.sleep(0)


def test_requests_within_the_limit_are_all_served():
    async def scenario():
        held = HeldApp()
        app = CallerInFlightLimit(held, limit=3)
        async with client_for(app) as http:
            tasks = [asyncio.create_task(http.post("/api/v1/designs", content=b"{}")) for _ in range(3)]
            await until(lambda: held.entered == 3)
            assert app.in_flight == {"address:127.0.0.5": 3}
            held.release.set()
            responses = await asyncio.gather(*tasks)
        return responses, app

    responses, app = run(scenario())
    assert [r.status_code for r in responses] == [200, 200, 200]
    assert app.in_flight == {}                       # every one answered: the caller holds nothing


def test_one_past_the_limit_is_a_429_problem_with_retry_after_and_its_body_is_never_read():
    async def scenario():
        held = HeldApp()
        app = CallerInFlightLimit(held, limit=2)
        async with client_for(app) as http:
            tasks = [asyncio.create_task(http.post("/api/v1/batches", content=b'{"cases": []}')) for _ in range(2)]
            await until(lambda: held.entered == 2)
            refused = await http.post("/api/v1/batches", content=b'{"cases": [' + b'{}, ' * 1000 + b'{}]}')
            seen, read = held.entered, held.bodies_read
            held.release.set()
            await asyncio.gather(*tasks)
        return refused, seen, read

    refused, seen, read = run(scenario())
    assert refused.status_code == 429
    assert refused.headers["content-type"] == "application/problem+json"
    assert int(refused.headers["retry-after"]) >= 1
    problem = refused.json()
    assert problem["type"] == "/problems/too-many-requests"
    assert problem["status"] == 429
    assert problem["limit_in_flight"] == 2
    assert "at most 2" in problem["detail"]
    assert problem["instance"] == "/api/v1/batches"
    assert (seen, read) == (2, 2)                    # the refused request never reached the app


def test_other_callers_are_not_affected_by_one_at_its_limit():
    async def scenario():
        held = HeldApp()
        app = CallerInFlightLimit(held, limit=1)
        async with client_for(app, "127.0.0.5") as first, client_for(app, "127.0.0.6") as second:
            blocking = asyncio.create_task(first.get("/api/v1/designs"))
            await until(lambda: held.entered == 1)
            own_again = await first.get("/api/v1/designs")
            other_address = asyncio.create_task(second.get("/api/v1/designs"))
            with_key = asyncio.create_task(first.get("/api/v1/designs", headers={"Authorization": "Bearer k-1"}))
            await until(lambda: held.entered == 3)
            held.release.set()
            return own_again, await blocking, await other_address, await with_key

    own_again, blocking, other_address, with_key = run(scenario())
    assert own_again.status_code == 429
    assert (blocking.status_code, other_address.status_code, with_key.status_code) == (200, 200, 200)


class CountingApp:
    """Notes, for each request, how many others of its caller were in flight when it came; ``/held`` answers once
    ``release`` is set, any other path at once."""

    def __init__(self) -> None:
        self.release = asyncio.Event()
        self.seen: list[int] = []

    async def __call__(self, scope, receive, send) -> None:
        self.seen.append(others_in_flight())
        await receive()
        if scope["path"] == "/held":
            await self.release.wait()
        await send({"type": "http.response.start", "status": 200, "headers": [(b"content-type", b"text/plain")]})
        await send({"type": "http.response.body", "body": b"ok"})


def test_the_route_sees_how_many_other_requests_of_its_caller_are_in_flight():
    """The solver pool's signal for a caller keeping several requests going at once: one after another never
    overlap; one sent while another is held sees it; other callers and answered requests do not count."""
    async def scenario():
        counting = CountingApp()
        app = CallerInFlightLimit(counting, limit=8)
        async with client_for(app, "127.0.0.5") as http, client_for(app, "127.0.0.6") as stranger:
            for _ in range(2):
                await http.get("/api/v1/designs")
            held = asyncio.create_task(http.get("/held"))
            await until(lambda: len(counting.seen) == 3)
            await stranger.get("/api/v1/designs")          # another address: another caller
            await http.get("/api/v1/designs")              # sent while the held one is in flight
            counting.release.set()
            await held
            await http.get("/api/v1/designs")
        return counting.seen, app

    seen, app = run(scenario())
    assert seen == [0, 0, 0, 0, 1, 0]
    assert app.in_flight == {}
    assert others_in_flight() == 0                     # outside a request


def test_a_failed_request_gives_its_place_back():
    async def scenario():
        held = HeldApp()
        app = CallerInFlightLimit(held, limit=1)
        async with client_for(app) as http:
            failed = await http.post("/fail", content=b"{}")
            held.release.set()
            again = await http.post("/api/v1/designs", content=b"{}")
        return failed, again, app

    failed, again, app = run(scenario())
    assert failed.status_code == 500
    assert again.status_code == 200
    assert app.in_flight == {}


def test_health_and_static_assets_are_never_capped():
    async def scenario():
        held = HeldApp()
        app = CallerInFlightLimit(held, limit=1)
        async with client_for(app) as http:
            blocking = asyncio.create_task(http.get("/api/v1/designs"))
            await until(lambda: held.entered == 1)
            health = asyncio.create_task(http.get("/health"))
            asset = asyncio.create_task(http.get("/static/app.css"))
            await until(lambda: held.entered == 3)
            held.release.set()
            return await asyncio.gather(blocking, health, asset)

    assert [r.status_code for r in run(scenario())] == [200, 200, 200]


def scope(headers: dict[str, str], address: str = "10.0.0.1") -> dict:
    return {"type": "http", "path": "/", "client": (address, 1),
            "headers": [(k.lower().encode(), v.encode()) for k, v in headers.items()]}


def test_a_caller_is_its_key_wherever_it_comes_from_else_its_address():
    bearer = caller_of_scope(scope({"Authorization": "Bearer cpk_0123456789ab_secret"}, "10.0.0.1"))
    assert bearer == caller_of_scope(scope({"Authorization": "bearer cpk_0123456789ab_secret"}, "10.0.0.2"))
    assert bearer == caller_of_scope(scope({"Cookie": f"theme=dark; {KEY_COOKIE}=cpk_0123456789ab_secret"}))
    assert bearer.startswith("key:") and "secret" not in bearer
    # A forged secret for the same (public) key id is another caller: it cannot use up the real key's share.
    assert bearer != caller_of_scope(scope({"Authorization": "Bearer cpk_0123456789ab_forged"}))
    assert caller_of_scope(scope({}, "10.0.0.7")) == "address:10.0.0.7"
    assert caller_of_scope({"type": "http", "path": "/", "headers": []}) == "anonymous"


def test_the_setting_has_bounds_and_reaches_the_middleware(tmp_path):
    with pytest.raises(ValueError):
        Settings(requests_in_flight_per_caller=0)
    settings = Settings(database_url=f"sqlite:///{tmp_path / 'c.sqlite3'}", requests_in_flight_per_caller=5,
                        worker_processes=0, warm_up_solver=False)
    app = create_app(settings)
    installed = [m for m in app.user_middleware if m.cls is CallerInFlightLimit]
    assert len(installed) == 1 and installed[0].kwargs == {"limit": 5}
