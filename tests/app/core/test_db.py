"""Transactions: writers take the SQLite write lock up front, one process's writers in turn; a unit of work is
written whole or not at all."""

from __future__ import annotations

import json
import sqlite3
import threading

import pytest
from sqlalchemy import event, func, select

from app.core import migrate
from app.core.db import create_db_engine, read_transaction, session_factory, write_transaction
from app.models import Batch, BatchItem
from tests.app.helpers import sent_statements, sqlite_url


@pytest.fixture
def database(tmp_path):
    path = tmp_path / "db.sqlite3"
    migrate.upgrade(sqlite_url(path))
    engine = create_db_engine(sqlite_url(path))
    yield path, session_factory(engine)
    engine.dispose()


def test_sqlite_pragmas(database):
    _, sessions = database
    with sessions() as session, read_transaction(session):
        connection = session.connection()
        assert connection.exec_driver_sql("PRAGMA journal_mode").scalar() == "wal"
        assert connection.exec_driver_sql("PRAGMA foreign_keys").scalar() == 1
        assert connection.exec_driver_sql("PRAGMA busy_timeout").scalar() >= 1000


def test_write_transaction_holds_the_write_lock_from_its_start(database):
    path, sessions = database
    other = sqlite3.connect(path, timeout=0, isolation_level=None)
    with sessions() as session, write_transaction(session):
        session.connection()                       # nothing written yet: BEGIN IMMEDIATE already has the lock
        with pytest.raises(sqlite3.OperationalError, match="locked"):
            other.execute("BEGIN IMMEDIATE")
    other.execute("BEGIN IMMEDIATE")
    other.execute("ROLLBACK")
    other.close()


def test_reads_do_not_take_the_write_lock(database):
    path, sessions = database
    other = sqlite3.connect(path, timeout=0, isolation_level=None)
    with sessions() as session, read_transaction(session):
        session.scalar(select(func.count()).select_from(Batch))
        other.execute("BEGIN IMMEDIATE")
        other.execute("ROLLBACK")
    other.close()


def test_a_failed_unit_of_work_leaves_nothing(database):
    _, sessions = database
    with sessions() as session:
        with pytest.raises(RuntimeError), write_transaction(session):
            batch = Batch(total=1)
            batch.items = [BatchItem(position=0, status="queued", request={}, attempts=0)]
            session.add(batch)
            session.flush()
            raise RuntimeError("the server failed half-way")
        with read_transaction(session):
            assert session.scalar(select(func.count()).select_from(Batch)) == 0
            assert session.scalar(select(func.count()).select_from(BatchItem)) == 0


def test_sessions_never_begin_by_themselves(database):
    _, sessions = database
    with sessions() as session, pytest.raises(Exception, match="[Aa]utobegin"):
        session.scalar(select(func.count()).select_from(Batch))


def test_writers_of_one_process_wait_their_turn_before_asking_sqlite(database):
    """A second writer of the same engine does not begin (and so does not meet SQLite's sleep-and-retry busy
    handler) until the first has committed: it waits on the engine's lock, woken when the first is done."""
    _, sessions = database
    engine = sessions.kw["bind"]
    events: list[str] = []
    with engine.connect(), engine.connect():
        pass                                       # two pooled connections, set up (setting WAL takes a lock)

    @event.listens_for(engine, "before_cursor_execute")
    def _asked(connection, cursor, statement, *_) -> None:
        if statement.startswith("BEGIN"):
            events.append(f"{statement} {threading.current_thread().name}")

    def second_writer() -> None:
        with sessions() as session, write_transaction(session):
            session.add(Batch(total=2))

    with sessions() as session, write_transaction(session):
        session.add(Batch(total=1))
        session.flush()
        second = threading.Thread(target=second_writer, name="second")
        second.start()
        second.join(0.3)                           # time enough to begin, if it did not wait its turn
        assert second.is_alive()
        events.append("first done")
    second.join(10)
    assert not second.is_alive()
    assert events == [f"BEGIN IMMEDIATE {threading.current_thread().name}", "first done", "BEGIN IMMEDIATE second"]
    with sessions() as session, read_transaction(session):
        assert sorted(session.scalars(select(Batch.total))) == [1, 2]


def test_the_documents_a_write_transaction_is_given_are_encoded_before_it_begins(database, monkeypatch):
    """The JSON a unit of work writes is encoded before the write lock is taken, and stored as the columns' encoder
    gives it; a document not given (or an equal copy of one) is encoded as it is written."""
    from app.core import db
    from app.models import DesignCase, new_id, utc_now

    _, sessions = database
    engine = sessions.kw["bind"]
    request, response = {"uav": {"mass_kg": 25.0}, "name": "ü"}, {"status": "feasible", "design": None}
    events: list[str] = []
    encode = db.json_values.dumps
    monkeypatch.setattr(db.json_values, "dumps", lambda document: events.append(f"encode {sorted(document)}")
                        or encode(document))

    @event.listens_for(engine, "before_cursor_execute")
    def _asked(connection, cursor, statement, *_) -> None:
        events.append(statement.split()[0])

    case = DesignCase(id=new_id(), created_at=utc_now(), name="encoded", status="feasible", request=request,
                      response=response, trajectory=dict(request), created_by="anonymous")
    with sessions() as session, write_transaction(session, [request, response]):
        session.add(case)
    # The two given, then BEGIN; only the trajectory (an equal copy, not the same document) is encoded in the lock.
    assert events == ["encode ['name', 'uav']", "encode ['design', 'status']", "BEGIN", "encode ['name', 'uav']",
                      "INSERT"]
    monkeypatch.undo()
    with sessions() as session, read_transaction(session):
        stored = session.get(DesignCase, case.id)
        raw = session.connection().exec_driver_sql("SELECT request FROM designs WHERE id = ?", (case.id,)).scalar()
    assert (stored.request, stored.response, stored.trajectory) == (request, response, request)
    assert json.loads(raw) == request and raw == db.json_values.dumps(request)   # the text encoded ahead


def test_json_documents_are_a_rows_json_column_values(database):
    from app.core.db import json_documents
    from app.models import DesignCase, RobustDesignCase

    request, response, trajectory = {"r": 1}, {"s": 2}, {"t": [0.0, 1.0]}
    documents = json_documents(DesignCase(request=request, response=response, trajectory=trajectory),
                               RobustDesignCase(request=request, response=response))
    assert sorted(map(id, (d for d in documents if d is not None))) == sorted(
        map(id, [request, response, trajectory, request, response]))


def test_insert_row_writes_the_given_values_and_the_defaults_of_the_rest(database):
    """One INSERT, in the transaction: the attributes given, the columns' defaults for the others (a new id and
    the time), and on a failed unit of work nothing."""
    from datetime import datetime, timezone

    from app.core.db import insert_row
    from app.models import DesignCase

    _, sessions = database
    before = datetime.now(timezone.utc).replace(tzinfo=None)
    request, response = {"uav": {"mass_kg": 25.0}}, {"status": "infeasible", "design": None}
    given = DesignCase(name="given", status="infeasible", request=request, response=response, created_by="anonymous")
    with sessions() as session, write_transaction(session, [request, response]):
        insert_row(session, given)
        assert given not in session                  # written, not tracked
    with sessions() as session, read_transaction(session):
        (stored,) = session.scalars(select(DesignCase)).all()
        assert (stored.name, stored.status, stored.request, stored.response, stored.trajectory) == (
            "given", "infeasible", request, response, None)
        assert len(stored.id) == 36 and stored.created_at.replace(tzinfo=None) >= before
        assert (stored.deleted_at, stored.deleted_by, stored.created_by) == (None, None, "anonymous")
    with sessions() as session:
        with pytest.raises(RuntimeError), write_transaction(session):
            insert_row(session, DesignCase(name="half", status="feasible", request={}, response={},
                                           created_by="anonymous"))
            raise RuntimeError("the server failed half-way")
        with read_transaction(session):
            assert session.scalar(select(func.count()).select_from(DesignCase)) == 1


def test_prepared_inserts_write_what_sqlalchemys_insert_writes_in_few_statements(database):
    """Every column as SQLAlchemy's own executemany stores it (JSON, timestamps, nulls), in one statement per
    999 parameters rather than one per row, and nothing on a failed unit of work."""
    from datetime import datetime, timezone

    from sqlalchemy import insert

    from app.core import db
    from app.models import new_id

    _, sessions = database
    now = datetime(2026, 12, 23, 18, 30, 5, 123456, tzinfo=timezone.utc)

    def rows(batch_id: str) -> list[dict]:
        return [{"id": new_id(), "batch_id": batch_id, "position": position, "status": "queued",
                 "request": {"uav": {"mass_kg": 20.0 + position}, "name": "é\u00e9", "big": 2**40},
                 "attempts": 0, "created_at": now, "design_id": None, "error": None if position % 2 else {"x": [1]}}
                for position in range(250)]

    def stored(batch_id: str) -> list[tuple]:
        with sessions() as session, read_transaction(session):
            return [tuple(row) for row in session.execute(
                select(BatchItem.__table__).where(BatchItem.batch_id == batch_id).order_by(BatchItem.position))]

    with sessions() as session, write_transaction(session):
        session.add_all([Batch(id="by-rows", total=250), Batch(id="by-sqlalchemy", total=250)])
        session.flush()
        with sent_statements(session.get_bind()) as statements:
            db.run_insert(session, db.prepare_insert(session.get_bind().dialect, BatchItem.__table__,
                                                     rows("by-rows")))
        session.execute(insert(BatchItem.__table__), rows("by-sqlalchemy"))
    assert len(statements) == -(-250 // (999 // 9)) == 3
    ours, theirs = stored("by-rows"), stored("by-sqlalchemy")
    assert len(ours) == 250
    assert [row[2:] for row in ours] == [row[2:] for row in theirs]     # all but the id and the batch
    with sessions() as session:
        with pytest.raises(RuntimeError), write_transaction(session):
            session.add(Batch(id="half", total=250))
            session.flush()
            db.run_insert(session, db.prepare_insert(session.get_bind().dialect, BatchItem.__table__,
                                                     rows("half")))
            raise RuntimeError("the server failed half-way")
    assert stored("half") == []


def test_background_checkpoints_copy_the_wal_that_the_writers_leave(tmp_path):
    """Writers told to leave checkpoints to a thread never copy the WAL into the database file themselves, however
    long it grows; the thread does, and the writers need not wait for it."""
    import os
    import time

    from app.core.db import BackgroundCheckpoints

    path = tmp_path / "db.sqlite3"
    migrate.upgrade(sqlite_url(path))
    engine = create_db_engine(sqlite_url(path), checkpoints_in_background=True)
    sessions = session_factory(engine)
    wal = tmp_path / "db.sqlite3-wal"
    try:
        for number in range(40):                  # 6 MB of WAL, ~1 500 pages: past SQLite's own threshold of 1 000
            with sessions() as session, write_transaction(session):
                session.add(Batch(id=f"b{number}", name="x" * 150_000, total=1))
        with sessions() as session, read_transaction(session):
            assert session.connection().exec_driver_sql("PRAGMA wal_autocheckpoint").scalar() == 0
        before = os.path.getsize(path)
        assert os.path.getsize(wal) > 5_000_000 and before < 1_000_000     # all of it still in the WAL
        checkpoints = BackgroundCheckpoints(str(path), interval_s=0.05)
        checkpoints.start()
        deadline = time.monotonic() + 10
        while os.path.getsize(path) < before + 5_000_000 and time.monotonic() < deadline:
            time.sleep(0.02)
        checkpoints.stop()
        assert os.path.getsize(path) >= before + 5_000_000                  # copied by the thread
        with sessions() as session, read_transaction(session):
            assert session.scalar(select(func.count()).select_from(Batch)) == 40
    finally:
        engine.dispose()


def test_insert_row_now_writes_on_a_free_database_and_never_waits_for_a_busy_one(database):
    """On the event loop: the row when no one else writes, as insert_row writes it (the values given, the columns'
    defaults for the others); WriterBusy, nothing written, when a writer of this process has its turn or another
    connection holds SQLite's write lock, asked with a busy timeout of 0 on a connection of its own (the sessions'
    keep theirs), taken from the pool only when one is idle there, closed with the engine; WriterBusy too for a
    database in memory, which another connection would not see."""
    from app.core import db
    from app.models import DesignCase

    path, sessions = database
    def values(name: str) -> dict:
        return {"name": name, "status": "infeasible", "request": {"uav": {"mass_kg": 25.0}, "name": "é"},
                "response": {"status": "infeasible", "design": None, "big": 2**40}, "created_by": "anonymous"}

    def case(name: str) -> DesignCase:
        return DesignCase(**values(name))

    def an_idle_connection_in_the_pool():
        with sessions() as session, read_transaction(session):
            session.scalar(select(func.count()).select_from(Batch))

    table = DesignCase.__table__
    with sessions() as session, pytest.raises(db.WriterBusy):
        db.insert_row_now(session, table, values("before-any-connection"))   # taking one could wait
    an_idle_connection_in_the_pool()
    with sessions() as session:
        db.insert_row_now(session, table, values("now"))
    with sessions() as session, write_transaction(session):
        db.insert_row(session, case("by-the-session"))

    other = sqlite3.connect(path, timeout=0, isolation_level=None)
    other.execute("BEGIN IMMEDIATE")                                     # another process's writer
    with sessions() as session, pytest.raises(db.WriterBusy):
        db.insert_row_now(session, table, values("while-locked"))
    other.execute("ROLLBACK")
    other.close()

    holding, release = threading.Event(), threading.Event()

    def writer_of_this_process():
        with sessions() as session, write_transaction(session):
            holding.set()
            release.wait(10)

    thread = threading.Thread(target=writer_of_this_process)
    thread.start()
    holding.wait(10)
    with sessions() as session, pytest.raises(db.WriterBusy):
        db.insert_row_now(session, table, values("while-its-turn"))
    release.set()
    thread.join(10)
    with sessions() as session, read_transaction(session):
        stored = {row.name: row for row in session.scalars(select(DesignCase))}
        assert sorted(stored) == ["by-the-session", "now"]
        now, theirs = stored["now"], stored["by-the-session"]
        assert len(now.id) == 36 and now.id != theirs.id
        assert abs((now.created_at - theirs.created_at).total_seconds()) < 5
        columns = ("status", "request", "response", "trajectory", "created_by", "deleted_at", "deleted_by")
        assert [getattr(now, c) for c in columns] == [getattr(theirs, c) for c in columns]
        assert session.connection().exec_driver_sql("PRAGMA busy_timeout").scalar() == db.SQLITE_BUSY_TIMEOUT_MS
    engine = sessions.kw["bind"]
    writer = db._loop_writer(engine)
    assert writer.execute("PRAGMA busy_timeout").fetchone() == (0,)
    engine.dispose()
    with pytest.raises(sqlite3.ProgrammingError):
        writer.execute("SELECT 1")
    an_idle_connection_in_the_pool()
    with sessions() as session:                                          # a disposed engine writes on a new one
        db.insert_row_now(session, table, values("after-dispose"))
    with sessions() as session, read_transaction(session):
        assert session.scalar(select(func.count()).select_from(DesignCase)) == 3
    in_memory = create_db_engine("sqlite://")
    with session_factory(in_memory)() as session, pytest.raises(db.WriterBusy):
        db.insert_row_now(session, table, values("in-memory"))
    in_memory.dispose()
