"""API keys and roles, on an application of its own (keys, once made, hold for its database).

The role rule is checked on every route the application has, read from
the application itself, so a route added later is covered by the same test.
"""

from __future__ import annotations

import copy
import hashlib
import hmac
import re
import time
from collections.abc import Iterator

import pytest
from fastapi.routing import APIRoute
from fastapi.testclient import TestClient
from sqlalchemy import select

from app.main import create_app
from app.models import ApiKey, DesignCase, UserCord
from app.schemas.examples import CORD_EXAMPLE, DESIGN_EXAMPLE
from tests.app.helpers import assert_problem, make_settings, sqlite_url

ROLES = ("viewer", "engineer", "admin")
#: What each method needs by default; the exceptions, each with the role its route needs (None: public).
DEFAULT = {"GET": "viewer", "POST": "engineer", "DELETE": "admin"}
EXPECTED_EXCEPTIONS = {("GET", "/health"): None, ("GET", "/static/{name}"): None, ("GET", "/login"): None,
                       ("POST", "/login"): None, ("GET", "/api/v1/keys"): "admin", ("POST", "/api/v1/keys"): "admin",
                       ("GET", "/api/v1/audit"): "admin", ("POST", "/api/v1/cords/{cord_id}/approve"): "admin"}


@pytest.fixture(scope="module")
def app_client(tmp_path_factory) -> Iterator[TestClient]:
    url = sqlite_url(tmp_path_factory.mktemp("access") / "access.sqlite3")
    with TestClient(create_app(make_settings(url))) as client:
        yield client


@pytest.fixture(scope="module")
def keys(app_client) -> dict[str, dict]:
    """The first key is made while the server runs open (the only way in); then one of each role by that admin."""
    first = app_client.post("/api/v1/keys", json={"role": "admin", "name": "first admin"})
    assert first.status_code == 201, first.text
    made = {"admin": first.json()}
    for role in ("viewer", "engineer"):
        response = app_client.post("/api/v1/keys", json={"role": role, "name": f"a {role}"},
                                   headers=bearer(made["admin"]))
        assert response.status_code == 201, response.text
        made[role] = response.json()
    made["engineer2"] = app_client.post("/api/v1/keys", json={"role": "engineer", "name": "another engineer"},
                                        headers=bearer(made["admin"])).json()
    return made


def bearer(key: dict) -> dict[str, str]:
    return {"Authorization": f"Bearer {key['key']}"}


def concrete(path: str) -> str:
    return re.sub(r"\{[^}]+\}", "x", path)


def routes(client: TestClient) -> list[tuple[str, str]]:
    """(method, path) of every FastAPI operation of the application (its routers are added flat)."""
    return sorted({(method, route.path) for route in client.app.routes if isinstance(route, APIRoute)
                   for method in route.methods})


#: Bodies that cannot pass validation, so that a write that gets past the role check stops at a 422.
BODIES = {"POST": {"json": {"not a field": 1}}}


def expected_role(method: str, path: str) -> str | None:
    return EXPECTED_EXCEPTIONS.get((method, path), DEFAULT.get(method, "admin"))


def test_open_while_no_key_exists_then_keys_for_everything(app_client, keys):
    health = app_client.get("/health").json()
    assert health["access"]["mode"] == "keys"
    assert "worker_pids" not in health["solver"]                 # process ids only for an admin
    assert "worker_pids" in app_client.get("/health", headers=bearer(keys["admin"])).json()["solver"]
    document = assert_problem(app_client.get("/api/v1/designs"), 401)
    assert document["type"] == "/problems/unauthorized"
    assert app_client.get("/api/v1/designs").headers["www-authenticate"].startswith("Bearer")


def test_every_route_without_a_key_is_401_and_each_role_gets_exactly_its_share(app_client, keys):
    """Every operation of the application, read from the application: public ones pass, the rest ask for a key;
    a key below the route's role is a 403, a key at or above it gets past the check (whatever the route then
    says: 404 for the made-up ids, 422 for the empty bodies)."""
    checked = 0
    for method, path in routes(app_client):
        needed = expected_role(method, path)
        url = concrete(path)
        anonymous = app_client.request(method, url)
        if needed is None:
            assert "www-authenticate" not in anonymous.headers and anonymous.status_code != 403, (method, path)
            continue
        assert_problem(anonymous, 401)
        for role in ROLES:
            response = app_client.request(method, url, headers=bearer(keys[role]), **BODIES.get(method, {}))
            if ROLES.index(role) < ROLES.index(needed):
                document = assert_problem(response, 403)
                assert document["required_role"] == needed and document["role"] == role
            else:
                assert response.status_code not in (401, 403), (method, path, role, response.text)
        checked += 1
    assert checked >= 15


def test_bad_keys_are_401_with_a_challenge(app_client, keys):
    real = keys["viewer"]["key"]
    for presented in ("nonsense", real[:-2] + "xx", real.replace(keys["viewer"]["id"], "0" * 12)):
        response = app_client.get("/api/v1/cords", headers={"Authorization": f"Bearer {presented}"})
        assert_problem(response, 401)
        assert 'error="invalid_token"' in response.headers["www-authenticate"]


def test_the_key_is_shown_once_and_stored_as_a_salted_digest(app_client, keys):
    key = keys["engineer"]
    listed = app_client.get("/api/v1/keys", headers=bearer(keys["admin"])).json()["items"]
    assert key["id"] in {item["id"] for item in listed}
    assert all("key" not in item and "digest" not in item for item in listed)
    with app_client.app.state.sessions() as session, session.begin():
        rows = session.scalars(select(ApiKey)).all()
    row = next(r for r in rows if r.id == key["id"])
    secret = key["key"].split("_", 2)[2]
    assert key["key"] not in {r.digest for r in rows} and secret not in row.digest
    assert row.digest == hmac.new(bytes.fromhex(row.salt), secret.encode(), hashlib.sha256).hexdigest()
    assert len({r.salt for r in rows}) == len(rows)              # a salt per key
    assert len(secret) >= 43                                     # 32 random bytes, base64


def test_a_revoked_key_is_refused(app_client, keys):
    made = app_client.post("/api/v1/keys", json={"role": "viewer", "name": "short-lived"},
                           headers=bearer(keys["admin"])).json()
    assert app_client.get("/api/v1/cords", headers=bearer(made)).status_code == 200
    assert app_client.delete(f"/api/v1/keys/{made['id']}", headers=bearer(keys["admin"])).status_code == 204
    assert_problem(app_client.get("/api/v1/cords", headers=bearer(made)), 401)


def test_soft_deletes_are_audited_and_a_batch_item_says_its_design_was_deleted(app_client, keys):
    body = copy.deepcopy(DESIGN_EXAMPLE)
    body["search"]["alternatives"] = 0
    batch = app_client.post("/api/v1/batches", json={"cases": [body]}, headers=bearer(keys["engineer"]))
    assert batch.status_code == 202, batch.text
    assert batch.json()["created_by"] == keys["engineer"]["id"]
    for _ in range(600):
        finished = app_client.get(batch.headers["location"], headers=bearer(keys["viewer"])).json()
        if finished["done"] == finished["total"]:
            break
        time.sleep(0.1)
    item = finished["items"][0]
    assert item["status"] == "succeeded" and item["design_status"] == "optimal"
    design_url = f"/api/v1/designs/{item['design_id']}"
    design = app_client.get(design_url, headers=bearer(keys["viewer"])).json()
    assert design["created_by"] == keys["engineer"]["id"]               # solved on the batch owner's behalf

    assert_problem(app_client.delete(design_url, headers=bearer(keys["engineer"])), 403)
    assert app_client.delete(design_url, headers=bearer(keys["admin"])).status_code == 204
    assert_problem(app_client.get(design_url, headers=bearer(keys["admin"])), 404)
    listed = app_client.get("/api/v1/designs", params={"limit": 200}, headers=bearer(keys["viewer"])).json()
    assert item["design_id"] not in {case["id"] for case in listed["items"]}
    with app_client.app.state.sessions() as session, session.begin():
        row = session.get(DesignCase, item["design_id"])
        assert row.deleted_by == keys["admin"]["id"] and row.deleted_at is not None   # kept, marked

    after = app_client.get(batch.headers["location"], headers=bearer(keys["viewer"])).json()["items"][0]
    assert after["design_id"] == item["design_id"] and after["design_status"] == "deleted"
    audit = app_client.get("/api/v1/audit", headers=bearer(keys["admin"])).json()["items"]
    entry = next(e for e in audit if e["resource_id"] == item["design_id"])
    assert (entry["action"], entry["resource"], entry["actor"]) == ("delete", "design", keys["admin"]["id"])
    assert_problem(app_client.get("/api/v1/audit", headers=bearer(keys["engineer"])), 403)


def test_a_user_cord_is_the_owners_until_an_admin_approves_it(app_client, keys):
    cord = copy.deepcopy(CORD_EXAMPLE)
    cord["id"] = "sandow-18-plus"
    owner, other, admin, viewer = (bearer(keys[k]) for k in ("engineer", "engineer2", "admin", "viewer"))
    added = app_client.post("/api/v1/cords", json=cord, headers=owner)
    assert added.status_code == 201, added.text
    assert (added.json()["provenance"], added.json()["created_by"]) == ("user-own", keys["engineer"]["id"])
    url = "/api/v1/cords/sandow-18-plus"

    assert app_client.get(url, headers=owner).json()["provenance"] == "user-own"
    assert_problem(app_client.get(url, headers=other), 404)
    assert "sandow-18-plus" not in {c["id"] for c in app_client.get("/api/v1/cords", headers=viewer).json()["items"]}
    assert app_client.get(url, headers=admin).json()["provenance"] == "user-pending"

    # Another user's default search (the whole catalogue) does not use it; naming it is as unknown as any id.
    body = copy.deepcopy(DESIGN_EXAMPLE)
    body["search"].update(cord_ids=["sandow-18-plus"], alternatives=0)
    assert_problem(app_client.post("/api/v1/designs", json=body, headers=other), 422)
    mine = app_client.post("/api/v1/designs", json=body, headers=owner)
    assert mine.status_code == 201, mine.text
    assert mine.json()["cord_origins"] == {"sandow-18-plus": "user-own"}

    assert_problem(app_client.post(f"{url}/approve", headers=owner), 403)
    approved = app_client.post(f"{url}/approve", headers=admin)
    assert approved.status_code == 200 and approved.json()["provenance"] == "user-approved"
    assert approved.json()["approved_by"] == keys["admin"]["id"]
    theirs = app_client.post("/api/v1/designs", json=body, headers=other)
    assert theirs.status_code == 201 and theirs.json()["cord_origins"] == {"sandow-18-plus": "user-approved"}

    builtin = next(c for c in app_client.get("/api/v1/cords", headers=viewer).json()["items"] if c["builtin"])
    assert builtin["provenance"] == "built-in"
    assert_problem(app_client.post(f"/api/v1/cords/{builtin['id']}/approve", headers=admin), 409)

    assert app_client.delete(url, headers=admin).status_code == 204
    assert_problem(app_client.get(url, headers=owner), 404)
    with app_client.app.state.sessions() as session, session.begin():
        assert session.get(UserCord, "sandow-18-plus").deleted_by == keys["admin"]["id"]
    actions = {(e["action"], e["resource_id"])
               for e in app_client.get("/api/v1/audit", headers=admin).json()["items"]}
    assert {("approve", "sandow-18-plus"), ("delete", "sandow-18-plus")} <= actions


def test_the_pages_need_a_key_and_the_login_keeps_it_in_a_cookie(app_client, keys):
    assert_problem(app_client.get("/designs/new"), 401)
    login = app_client.get("/login")
    token = re.search(r'name="csrf_token" value="([^"]+)"', login.text).group(1)
    refused = app_client.post("/login", data={"key": "nonsense", "csrf_token": token})
    assert refused.status_code == 401
    signed_in = app_client.post("/login", data={"key": keys["viewer"]["key"], "csrf_token": token},
                                follow_redirects=False)
    assert signed_in.status_code == 303 and "httponly" in signed_in.headers["set-cookie"].lower()
    try:
        assert app_client.get("/designs/new").status_code == 200
        # A viewer may read the form but not submit it.
        assert_problem(app_client.post("/designs/new", data={"csrf_token": token}), 403)
    finally:
        app_client.cookies.clear()


def test_a_key_made_by_another_process_closes_an_open_server_for_the_very_next_request(tmp_path):
    """The CLI writes the key through a connection of its own; the server, running open, asks on every request
    (through its own read-only connection to the file), so the next request already needs a key."""
    from app.core.auth import Role
    from app.core.db import create_db_engine, session_factory
    from app.services import keys as key_service

    url = sqlite_url(tmp_path / "closing.sqlite3")
    with TestClient(create_app(make_settings(url))) as client:
        gate = client.app.state.access
        assert gate._probe is not None and gate._probe.keys_exist() is False
        assert client.get("/api/v1/designs").status_code == 200
        assert client.get("/health").json()["access"]["mode"] == "open"
        engine = create_db_engine(url)                   # what the CLI does, in its own process
        with session_factory(engine)() as session:
            made = key_service.create(session, Role.VIEWER, "made meanwhile")
        engine.dispose()
        assert_problem(client.get("/api/v1/designs"), 401)
        assert client.get("/api/v1/designs", headers=bearer(made)).status_code == 200


def test_the_key_probe_reads_only_sqlite_files_and_says_when_it_cannot_tell(tmp_path):
    from app.core.db import LoopReader
    from app.services.keys import KeyProbe

    assert KeyProbe.for_url("sqlite://") is None and KeyProbe.for_url("sqlite:///:memory:") is None
    assert KeyProbe.for_url("postgresql+psycopg://u:p@127.0.0.1/db") is None
    assert KeyProbe(LoopReader(str(tmp_path / "missing.sqlite3"))).keys_exist() is None   # no file: ask the session


def test_the_key_probe_checks_a_presented_key_as_the_session_does(tmp_path):
    """On the event loop, through the read-only connection: a valid key's principal; None for a wrong secret, a
    revoked key, an unknown id and something not shaped like a key; and 'cannot tell' for a file it cannot read."""
    from app.core import migrate
    from app.core.auth import Role
    from app.core.db import LoopReader, create_db_engine, session_factory
    from app.services import keys as key_service

    url = sqlite_url(tmp_path / "keys.sqlite3")
    migrate.upgrade(url)
    engine = create_db_engine(url)
    with session_factory(engine)() as session:
        engineer = key_service.create(session, Role.ENGINEER, "an engineer")
        revoked = key_service.create(session, Role.ADMIN, "gone")
        key_service.revoke(session, revoked["id"])
    engine.dispose()
    probe = key_service.KeyProbe.for_url(url)
    told, principal = probe.principal_of(engineer["key"])
    assert told and (principal.key_id, principal.name, principal.role) == (engineer["id"], "an engineer",
                                                                          Role.ENGINEER)
    prefix, key_id, secret = engineer["key"].split("_", 2)
    wrong_secret = f"{prefix}_{key_id}_{'x' * len(secret)}"
    unknown_id = f"{prefix}_{'z' * len(key_id)}_{secret}"
    for presented in (wrong_secret, revoked["key"], unknown_id, "not-a-key", ""):
        assert probe.principal_of(presented) == (True, None), presented
    assert key_service.KeyProbe(LoopReader(str(tmp_path / "missing.sqlite3"))).principal_of(engineer["key"]) == (
        False, None)
