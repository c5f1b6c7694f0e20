"""Persistence, migrations and batches on every database the service supports: SQLite and PostgreSQL.

Each test runs once per backend on an empty database of its own (see
conftest.py: the PostgreSQL variant needs CATAPULT_TEST_POSTGRES_URL, and is
skipped without it, except in CI where it fails).
"""

from __future__ import annotations

import copy
import threading
import time
from collections import Counter

import pytest
from alembic.autogenerate import compare_metadata
from alembic.migration import MigrationContext
from alembic.script import ScriptDirectory
from fastapi.testclient import TestClient
from sqlalchemy import create_engine, func, inspect, select

from app.core import migrate
from app.core.db import create_db_engine, read_transaction, session_factory, write_transaction
from app.main import create_app
from app.models import Base, Batch, BatchItem, DesignCase, SimulationRecord, UserCord
from app.schemas.examples import CORD_EXAMPLE, DESIGN_EXAMPLE, SIMULATION_EXAMPLE
from app.services.cords import base_catalog
from app.services.dispatcher import BatchDispatcher
from app.services.solver_pool import SolverPool
from tests.app.helpers import make_settings
from tests.reliability.conftest import BACKENDS

#: Every table of the models (other modules' tables included as they are added); at least the core ones.
TABLES = set(Base.metadata.tables)
assert {"user_cords", "simulations", "designs", "batches", "batch_items"} <= TABLES


def head_revision() -> str:
    return ScriptDirectory.from_config(migrate.alembic_config()).get_current_head()

pytestmark = pytest.mark.parametrize("backend", BACKENDS)


def table_names(url: str) -> set[str]:
    engine = create_engine(url)
    try:
        return set(inspect(engine).get_table_names()) - {"alembic_version"}
    finally:
        engine.dispose()


def count_rows(url: str, model, *where) -> int:
    engine = create_db_engine(url)
    try:
        with session_factory(engine)() as session, read_transaction(session):
            return session.scalar(select(func.count()).select_from(model).where(*where))
    finally:
        engine.dispose()


def test_migrations_upgrade_to_head_and_down_to_base(backend, database_url):
    migrate.upgrade(database_url)
    assert table_names(database_url) == TABLES
    engine = create_engine(database_url)
    try:
        with engine.connect() as connection:
            context = MigrationContext.configure(connection, opts={"render_as_batch": True, "compare_type": True})
            assert compare_metadata(context, Base.metadata) == [], "models and migrations disagree"
            assert context.get_current_revision() == head_revision()
    finally:
        engine.dispose()
    migrate.upgrade(database_url)                                   # idempotent
    migrate.downgrade(database_url, "base")
    assert table_names(database_url) == set()
    migrate.upgrade(database_url, "head")                          # and up again
    assert table_names(database_url) == TABLES


def _app(url: str, **overrides) -> TestClient:
    return TestClient(create_app(make_settings(url, warm_up_solver=False, **overrides)))


def test_everything_stored_reads_back_after_a_restart(backend, database_url):
    cord = {**CORD_EXAMPLE, "id": f"rel-{backend}"}
    with _app(database_url) as client:
        added = client.post("/api/v1/cords", json=cord)
        assert added.status_code == 201, added.text
        simulation = client.post("/api/v1/simulations", json=SIMULATION_EXAMPLE)
        assert simulation.status_code == 201, simulation.text
        design = client.post("/api/v1/designs", json=DESIGN_EXAMPLE)
        assert design.status_code == 201 and design.json()["status"] == "optimal", design.text
        own = copy.deepcopy(DESIGN_EXAMPLE)
        own["search"]["cord_ids"] = [cord["id"]]
        own_design = client.post("/api/v1/designs", json=own)
        assert own_design.status_code == 201, own_design.text
        doomed = client.post("/api/v1/designs", json=DESIGN_EXAMPLE).json()
        assert client.delete(f"/api/v1/designs/{doomed['id']}").status_code == 204
        trajectory = client.get(f"{design.headers['location']}/trajectory").json()
        csv = client.get(f"{design.headers['location']}/trajectory", params={"format": "csv"}).text

    with _app(database_url) as client:                             # a new process on the same database
        assert client.get(design.headers["location"]).json() == design.json()
        assert client.get(own_design.headers["location"]).json() == own_design.json()
        assert client.get(simulation.headers["location"]).json() == simulation.json()
        assert client.get(added.headers["location"]).json() == added.json()
        assert client.get(f"{design.headers['location']}/trajectory").json() == trajectory
        assert client.get(f"{design.headers['location']}/trajectory", params={"format": "csv"}).text == csv
        assert client.get(f"/api/v1/designs/{doomed['id']}").status_code == 404
        listed = client.get("/api/v1/designs", params={"limit": 10}).json()
        assert [item["id"] for item in listed["items"]] == [own_design.json()["id"], design.json()["id"]]
        assert listed["total"] == 2
    # Deletes are soft: the deleted case's row stays, marked, and only the two live ones are read.
    assert count_rows(database_url, DesignCase) == 3
    assert count_rows(database_url, DesignCase, DesignCase.deleted_at.is_(None)) == 2
    assert count_rows(database_url, SimulationRecord) == 1
    assert count_rows(database_url, UserCord) == 1


def test_a_batch_runs_to_completion(backend, database_url):
    cases = []
    for i in range(8):
        case = copy.deepcopy(DESIGN_EXAMPLE)
        case["name"] = f"case {i}"
        case["uav"]["stall_speed_m_s"] = 15.0 + 0.5 * i
        case["search"]["alternatives"] = 1
        cases.append(case)
    cases[-1]["uav"]["stall_speed_m_s"] = 60.0                     # infeasible: an answer, still a success
    with _app(database_url) as client:
        accepted = client.post("/api/v1/batches", json={"name": "sweep", "cases": cases})
        assert accepted.status_code == 202, accepted.text
        deadline = time.monotonic() + 120
        while (state := client.get(accepted.headers["location"]).json())["done"] < 8:
            assert time.monotonic() < deadline, state
            time.sleep(0.05)
        assert state["status"] == "succeeded" and state["succeeded"] == 8
        assert [item["design_status"] for item in state["items"]] == ["optimal"] * 7 + ["infeasible"]
        for item in state["items"]:
            assert item["attempts"] == 1
            design = client.get(f"/api/v1/designs/{item['design_id']}")
            assert design.status_code == 200 and design.json()["name"] == f"case {item['position']}"
    assert count_rows(database_url, DesignCase) == 8
    assert count_rows(database_url, BatchItem) == 8 and count_rows(database_url, Batch) == 1


def test_a_dialect_made_without_the_database_makes_the_engines_statements(backend, database_url):
    """What a solver worker accepting a batch makes its INSERT statements with: the same SQL and values (JSON
    encoded, timestamps converted) as the server's connected engine would make, and they store the rows."""
    from datetime import datetime, timezone

    from app.core.db import offline_dialect, prepare_insert, run_insert

    now = datetime(2026, 12, 23, 18, 30, 5, 123456, tzinfo=timezone.utc)
    rows = [{"id": f"item-{k}", "batch_id": "offline", "position": k, "status": "queued", "attempts": 0,
             "request": {"name": "é", "uav": {"mass_kg": 20.5 + k}}, "created_at": now, "design_id": None,
             "error": None} for k in range(3)]
    migrate.upgrade(database_url)
    engine = create_db_engine(database_url)
    try:
        with session_factory(engine)() as session, write_transaction(session):
            session.add(Batch(id="offline", total=3))
            session.flush()
            ours = prepare_insert(offline_dialect(engine.url.drivername), BatchItem.__table__, rows)
            assert ours.statements is not None       # the SQL is made there, not left to SQLAlchemy here
            engines = prepare_insert(session.connection().dialect, BatchItem.__table__, rows)
            assert [(sql, [str(v) for v in values]) for sql, values in ours.statements] == \
                [(sql, [str(v) for v in values]) for sql, values in engines.statements]
            run_insert(session, ours)
        with session_factory(engine)() as session, read_transaction(session):
            stored = session.scalars(select(BatchItem).where(BatchItem.batch_id == "offline")
                                     .order_by(BatchItem.position)).all()
        assert [(item.request, item.created_at.replace(tzinfo=timezone.utc)) for item in stored] == \
            [(row["request"], now) for row in rows]
    finally:
        engine.dispose()


def test_concurrent_claims_take_each_item_exactly_once(backend, database_url):
    """Four dispatchers (as four servers would) claim from one queue at the same time."""
    migrate.upgrade(database_url)
    engine = create_db_engine(database_url)
    sessions = session_factory(engine)
    try:
        with sessions() as session, write_transaction(session):
            batch = Batch(total=60)
            batch.items = [BatchItem(position=i, request={}, status="queued", attempts=0) for i in range(60)]
            session.add(batch)
        settings = make_settings(database_url)
        dispatchers = [BatchDispatcher(sessions, SolverPool(0, warm_up=False), base_catalog(None), settings)
                       for _ in range(4)]
        claims: dict[str, list[str]] = {d.server_id: [] for d in dispatchers}
        start = threading.Barrier(len(dispatchers))
        errors: list[BaseException] = []

        def claim_all(dispatcher: BatchDispatcher) -> None:
            try:
                start.wait()
                idle = 0
                while idle < 3:                    # claim_next may lose every race once; stop after 3 empty tries
                    item = dispatcher.claim_next()
                    if item is None:
                        idle += 1
                    else:
                        idle = 0
                        claims[dispatcher.server_id].append(item.id)
            except BaseException as exc:      # noqa: BLE001 - reported below
                errors.append(exc)

        threads = [threading.Thread(target=claim_all, args=(d,)) for d in dispatchers]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join(60)
        assert not errors, errors
        claimed = [item for items in claims.values() for item in items]
        assert len(claimed) == 60 and len(set(claimed)) == 60, Counter(claimed).most_common(3)
        with sessions() as session, read_transaction(session):
            rows = session.scalars(select(BatchItem)).all()
        assert {row.status for row in rows} == {"running"} and {row.attempts for row in rows} == {0}
        owner = {item: server for server, items in claims.items() for item in items}
        assert all(row.claimed_by == owner[row.id] for row in rows)
    finally:
        engine.dispose()
