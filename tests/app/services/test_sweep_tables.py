"""A sweep's results table: built anew while any of its items may still be written, kept once it is finished."""

from __future__ import annotations

from sqlalchemy import update

from app.core.db import write_transaction
from app.models import BatchItem, Sweep
from app.services import sweep_store, sweeps
from app.services.batches import new_batch, store_batch

MASSES_KG = (50.0, 60.0, 70.0)


def stored_sweep(sessions, sweep_id: str | None = None) -> str:
    """A sweep over three UAV masses, its items queued (no dispatcher runs here)."""
    new = new_batch("three masses", [{"uav": {"mass_kg": mass}} for mass in MASSES_KG], "anonymous", sweep_id)
    with sessions() as session:
        inserts = new.inserts(session.get_bind().dialect)
        with write_transaction(session):
            store_batch(session, inserts)
            session.add(Sweep(id=new.batch.id, base={}, axes=[{"path": "uav.mass_kg", "values": list(MASSES_KG)}]))
    return new.batch.id


def set_status(sessions, sweep_id: str, status: str, position: int | None = None) -> None:
    with sessions() as session, write_transaction(session):
        chosen = [BatchItem.batch_id == sweep_id] + ([BatchItem.position == position] if position is not None else [])
        session.execute(update(BatchItem).where(*chosen).values(status=status))


def test_a_sweeps_table_is_kept_only_once_none_of_its_items_is_queued_or_running(sessions, monkeypatch):
    sweep_id = stored_sweep(sessions)
    build, builds = sweeps.sweep_rows, []
    monkeypatch.setattr(sweeps, "sweep_rows", lambda *args: builds.append(1) or build(*args))

    def table() -> list[tuple]:
        with sessions() as session:
            return [(row["uav.mass_kg"], row["item_status"]) for row in sweep_store.results(session, sweep_id)["rows"]]

    assert table() == table() == [(mass, "queued") for mass in MASSES_KG] and len(builds) == 2   # queued: anew
    set_status(sessions, sweep_id, "cancelled")
    set_status(sessions, sweep_id, "running", position=1)                       # one item may still be written
    assert table() == table() == [(50.0, "cancelled"), (60.0, "running"), (70.0, "cancelled")] and len(builds) == 4
    set_status(sessions, sweep_id, "cancelled", position=1)                     # finished: built once, then kept
    assert table() == table() == table() == [(mass, "cancelled") for mass in MASSES_KG] and len(builds) == 5


def test_a_kept_table_belongs_to_its_database(tmp_path, sessions):
    """Two databases may hold a sweep of the same id (a copy of a file): each is answered from its own rows."""
    from app.core import migrate
    from app.core.db import create_db_engine, session_factory
    from tests.app.helpers import sqlite_url

    sweep_id = stored_sweep(sessions)
    set_status(sessions, sweep_id, "cancelled")
    url = sqlite_url(tmp_path / "copy.sqlite3")
    migrate.upgrade(url)
    engine = create_db_engine(url)
    try:
        copy = session_factory(engine)
        assert stored_sweep(copy, sweep_id) == sweep_id
        set_status(copy, sweep_id, "failed")
        for where, status in ((sessions, "cancelled"), (copy, "failed"), (sessions, "cancelled")):
            with where() as session:
                assert {row["item_status"] for row in sweep_store.results(session, sweep_id)["rows"]} == {status}
    finally:
        engine.dispose()
