"""Database engine and transactions.

SQLite gets WAL, a busy timeout and foreign keys, and every transaction is
begun by us: ``BEGIN IMMEDIATE`` for writes, so a writer takes the lock up
front instead of upgrading a read lock later (which can deadlock two
writers), ``BEGIN`` for reads. PostgreSQL needs none of this.

Sessions never begin by themselves (``autobegin=False``): code says whether
it reads or writes with :func:`read_transaction` / :func:`write_transaction`.
One write goes around the session: :func:`insert_row_now`, a single new row
written from the event loop through an SQLite connection of the engine's
kept out of its pool for that.

The writers of one process take turns on a lock of the engine's before they
ask SQLite for its write lock. SQLite makes a writer who finds the lock taken
sleep and retry (1, 2, 5, 10, 15, 20, 25 ms ... apart), so it can wake well
after the lock was freed, or lose it to a writer that came later; a thread
waiting on the engine's lock is woken the moment it is released.
Writers of other processes (a second server, the CLI) still meet SQLite's
busy timeout.
"""

from __future__ import annotations

import functools
import sqlite3
import threading
import weakref
from collections.abc import Iterable, Iterator
from contextlib import closing, contextmanager, nullcontext
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sqlalchemy import JSON, Engine, Insert, Table, create_engine, event, insert, inspect
from sqlalchemy.dialects import sqlite as sqlite_dialect
from sqlalchemy.engine import Dialect, make_url
from sqlalchemy.orm import Session, sessionmaker

from app.core import json_values

SQLITE_BUSY_TIMEOUT_MS = 10_000
_BEGIN_MODE = "catapult_sqlite_begin"
#: Execution options of a connection or session that is about to write.
WRITE_OPTIONS = {_BEGIN_MODE: "IMMEDIATE"}
#: Each SQLite engine's writers' turn (see the module docstring).
_WRITER_TURNS: weakref.WeakKeyDictionary[Engine, threading.RLock] = weakref.WeakKeyDictionary()
#: Per engine on an SQLite file, the connection :func:`insert_row_now` writes through, with its pool wrapper (None
#: until the first write).
_LOOP_WRITERS: weakref.WeakKeyDictionary[Engine, Any] = weakref.WeakKeyDictionary()


#: This thread's JSON documents encoded ahead of its write transaction: id -> (document, text).
_ENCODED_AHEAD = threading.local()


def _json_serializer(value: Any) -> str:
    """How JSON columns are encoded (:func:`app.core.json_values.dumps`); a document given to
    :func:`write_transaction` as it was encoded before the transaction."""
    entry = getattr(_ENCODED_AHEAD, "documents", {}).get(id(value))
    if entry is not None and entry[0] is value:
        return entry[1]
    return json_values.dumps(value)


def json_documents(*rows: Any) -> list[Any]:
    """The values of the JSON columns of ORM ``rows`` (for :func:`write_transaction` to encode beforehand)."""
    return [getattr(row, attribute.key) for row in rows for attribute in inspect(row).mapper.column_attrs
            if isinstance(attribute.columns[0].type, JSON)]


def insert_row(session: Session, row: Any) -> None:
    """INSERT the new ORM ``row`` as one statement, in the session's transaction.

    For one row added alone, the unit of work's flush (change tracking, the dependency sort, the identity map)
    costs more than the write itself. Its columns get the values its attributes were given, and their defaults
    otherwise; the row stays out of the session, and the object is not given those defaults (set what is read back).
    """
    state = inspect(row)
    given = state.dict
    values = {prop.columns[0].key: given[prop.key] for prop in state.mapper.column_attrs if prop.key in given}
    session.execute(_insert_into(state.mapper.local_table), values)


@functools.cache
def _insert_into(table: Table) -> Insert:
    return insert(table)


#: Parameters per multi-row INSERT: within every SQLite's limit (999 before 3.32) and PostgreSQL's (65 535).
_MAX_PARAMETERS_PER_STATEMENT = 999
_PLACEHOLDERS = {"qmark": "?", "format": "%s", "pyformat": "%s"}


@dataclass(frozen=True)
class PreparedInsert:
    """New rows of a table as multi-row INSERT statements whose values are converted already (:func:`prepare_insert`),
    for :func:`run_insert` to send in a write transaction."""

    table: Table
    rows: list[dict[str, Any]]
    #: (SQL, values) per statement; None for a driver with named parameters (SQLAlchemy's own statement runs then).
    statements: tuple[tuple[str, tuple[Any, ...]], ...] | None


def prepare_insert(dialect: Dialect, table: Table, rows: list[dict[str, Any]]) -> PreparedInsert:
    """The INSERT statements of many new rows (each a dict of every column ``rows[0]`` names), a few multi-row
    ``VALUES`` statements rather than one per row, with the values already through each column's own type (JSON
    encoding, timestamps) as SQLAlchemy's insert would convert them.

    Made before the write transaction: under load the conversion of a 200-case batch's values, each step of which
    waits for the interpreter lock, held the write lock that every other writer waits for. And a statement per row
    (``executemany``) hands the interpreter lock back and forth at every row while the database steps it: 200
    batch items took 15-37 ms of the write lock on a busy server, against 4.5 ms alone.
    """
    plan = _insert_plan(dialect, table, tuple(rows[0])) if rows else None
    if plan is None:
        return PreparedInsert(table, rows, None if rows else ())
    into, one_row, names, convert = plan
    per_statement = max(1, _MAX_PARAMETERS_PER_STATEMENT // len(names))
    statements = []
    for start in range(0, len(rows), per_statement):
        chunk = rows[start:start + per_statement]
        values = [value if process is None else process(value)
                  for row in chunk for value, process in zip((row[name] for name in names), convert)]
        statements.append((into + ", ".join([one_row] * len(chunk)), tuple(values)))
    return PreparedInsert(table, rows, tuple(statements))


@functools.lru_cache(maxsize=256)
def _insert_plan(dialect: Dialect, table: Table, names: tuple[str, ...]
                 ) -> tuple[str, str, tuple[str, ...], tuple[Any, ...]] | None:
    """What :func:`prepare_insert` needs of a table's columns: the statement's head, one row's placeholders, and
    each column's value converter; None for a driver with named parameters. Made once per table and columns: it
    took 12 µs a time, against 69 µs for converting a design case's values (back to back; both about three times
    that in the server, where every request's code runs cold)."""
    placeholder = _PLACEHOLDERS.get(dialect.paramstyle)
    if placeholder is None:
        return None
    columns = [table.c[name] for name in names]
    convert = tuple(column.type.dialect_impl(dialect).bind_processor(dialect) for column in columns)
    quoted = ", ".join(dialect.identifier_preparer.quote(column.name) for column in columns)
    one_row = "(" + ", ".join([placeholder] * len(names)) + ")"
    return f"INSERT INTO {dialect.identifier_preparer.format_table(table)} ({quoted}) VALUES ", one_row, names, convert


@functools.cache
def _column_defaults(table: Table) -> tuple[tuple[str, Any], ...]:
    """The columns of ``table`` that have a Python-side default, with it."""
    return tuple((column.key, column.default) for column in table.columns if column.default is not None)


@functools.lru_cache(maxsize=None)
def offline_dialect(drivername: str) -> Dialect:
    """The dialect of an engine on a ``drivername`` URL (``sqlite``, ``postgresql+psycopg``: ``engine.url.drivername``)
    as far as :func:`prepare_insert` uses it, made without a database: for another process (a solver worker accepting
    a batch) to make the statements the engine's process sends."""
    return make_url(f"{drivername}://").get_dialect()(json_serializer=_json_serializer)


def run_insert(session: Session, prepared: PreparedInsert) -> None:
    """Send a :func:`prepare_insert`'s statements in the session's transaction."""
    if prepared.statements is None:
        session.execute(_insert_into(prepared.table), prepared.rows)
        return
    connection = session.connection()
    for sql, values in prepared.statements:
        connection.exec_driver_sql(sql, values)


def is_sqlite(url: str) -> bool:
    return make_url(url).get_backend_name() == "sqlite"


def sqlite_file(url: str) -> str | None:
    """The path of the SQLite file database at ``url``; None for another database, in memory or a ``file:`` URI."""
    database = make_url(url).database if is_sqlite(url) else None
    if not database or database == ":memory:" or database.startswith("file:"):
        return None
    return database


class LoopReader:
    """Short reads of an SQLite file on the event loop, through a read-only connection of its own.

    A read of a few rows takes tens of microseconds, less than handing it to a thread and back (a wake-up and a
    hand-over of the interpreter lock each way on a busy server). It never waits: under WAL a reader does not
    wait for writers, and the connection's busy timeout is zero, so a file that is busy, missing or not yet
    migrated answers ``None``, and the caller reads through its session in a thread instead.
    """

    def __init__(self, path: str) -> None:
        self.path = path
        self._connection: sqlite3.Connection | None = None
        self._lock = threading.Lock()

    @classmethod
    def for_url(cls, url: str | None) -> "LoopReader | None":
        """A reader of the database at ``url``; None unless it is an SQLite file."""
        database = sqlite_file(url) if url else None
        return None if database is None else cls(database)

    @staticmethod
    def sql(statement: Any) -> str:
        """A SQLAlchemy statement as SQLite runs it (``?`` for each parameter, in order), for :meth:`rows`."""
        return str(statement.compile(dialect=sqlite_dialect.dialect()))

    def rows(self, sql: str, parameters: tuple[Any, ...] = ()) -> list[tuple[Any, ...]] | None:
        """Every row of ``sql`` with its ``?`` ``parameters`` (read whole, so that no read transaction stays open),
        or None when it cannot be read now."""
        with self._lock:
            try:
                if self._connection is None:
                    self._connection = sqlite3.connect(f"file:{self.path}?mode=ro", uri=True, timeout=0,
                                                       check_same_thread=False)
                return self._connection.execute(sql, parameters).fetchall()
            except sqlite3.Error:
                return None


class BackgroundCheckpoints:
    """Checkpoints an SQLite file's WAL from a thread of its own, so that no writer's commit does.

    By default the commit that takes the WAL past 1 000 pages copies them into the database file before it
    returns: under a stream of large writes (batches of 64-cord cases) that was a commit of 15-30 ms every
    second or so, with the engine's write turn held, and a small design's store waited behind it. A PASSIVE
    checkpoint waits for no reader or writer: writers go on appending to the WAL while it copies. The engine's
    connections are told not to checkpoint (:func:`create_db_engine` with ``checkpoints_in_background``).
    """

    def __init__(self, path: str, interval_s: float = 0.5) -> None:
        self.path = path
        self.interval_s = interval_s
        self._stopping = threading.Event()
        self._thread: threading.Thread | None = None

    @classmethod
    def for_url(cls, url: str, interval_s: float = 0.5) -> "BackgroundCheckpoints | None":
        """Checkpoints of the database at ``url``; None unless it is an SQLite file."""
        database = sqlite_file(url)
        return None if database is None else cls(database, interval_s)

    def start(self) -> None:
        self._thread = threading.Thread(target=self._run, name="sqlite-checkpoints", daemon=True)
        self._thread.start()

    def stop(self) -> None:
        """Stop after a last checkpoint."""
        self._stopping.set()
        if self._thread is not None:
            self._thread.join(10)

    def checkpoint(self, connection: sqlite3.Connection) -> tuple[int, int, int] | None:
        """One PASSIVE checkpoint: (busy, WAL frames, frames copied), or None when it could not run."""
        try:
            return tuple(connection.execute("PRAGMA wal_checkpoint(PASSIVE)").fetchone())
        except sqlite3.Error:
            return None

    def _run(self) -> None:
        connection = sqlite3.connect(self.path, timeout=0, check_same_thread=False, isolation_level=None)
        with closing(connection):
            while not self._stopping.wait(self.interval_s):
                self.checkpoint(connection)
            self.checkpoint(connection)


def ensure_sqlite_directory(url: str) -> None:
    """Create the directory an SQLite file database lives in."""
    database = sqlite_file(url)
    if database is not None:
        Path(database).expanduser().resolve().parent.mkdir(parents=True, exist_ok=True)


def _configure_sqlite(engine: Engine, checkpoints_in_background: bool) -> None:
    @event.listens_for(engine, "connect")
    def _on_connect(dbapi_connection, _record) -> None:
        dbapi_connection.isolation_level = None      # we emit BEGIN ourselves
        cursor = dbapi_connection.cursor()
        cursor.execute("PRAGMA journal_mode=WAL")
        cursor.execute(f"PRAGMA busy_timeout={SQLITE_BUSY_TIMEOUT_MS}")
        cursor.execute("PRAGMA foreign_keys=ON")
        cursor.execute("PRAGMA synchronous=NORMAL")
        if checkpoints_in_background:
            cursor.execute("PRAGMA wal_autocheckpoint=0")
        cursor.close()

    @event.listens_for(engine, "begin")
    def _on_begin(connection) -> None:
        connection.exec_driver_sql(f"BEGIN {connection.get_execution_options().get(_BEGIN_MODE, 'DEFERRED')}")


def create_db_engine(url: str, checkpoints_in_background: bool = False) -> Engine:
    """An engine for ``url``; SQLite files get their directory and the settings above.

    ``checkpoints_in_background``: its connections never checkpoint the WAL themselves; a
    :class:`BackgroundCheckpoints` of the process must (the server runs one).
    """
    if is_sqlite(url):
        ensure_sqlite_directory(url)
        engine = create_engine(url, connect_args={"check_same_thread": False, "timeout": SQLITE_BUSY_TIMEOUT_MS / 1000},
                               json_serializer=_json_serializer)
        _configure_sqlite(engine, checkpoints_in_background)
        _WRITER_TURNS[engine] = threading.RLock()
        if sqlite_file(url) is not None:       # (in memory, a connection out of the pool would be another database)
            _LOOP_WRITERS[engine] = None
            event.listen(engine, "engine_disposed", _close_loop_writer)
        return engine
    return create_engine(url, pool_pre_ping=True, json_serializer=_json_serializer)


def session_factory(engine: Engine) -> sessionmaker[Session]:
    return sessionmaker(engine, autobegin=False, expire_on_commit=False)


@contextmanager
def read_transaction(session: Session) -> Iterator[Session]:
    """A read-only unit of work (committed, so nothing is held open afterwards)."""
    with session.begin():
        yield session


class WriterBusy(Exception):
    """Another writer has the database now (:func:`insert_row_now`): nothing was written."""


@contextmanager
def _encoded_ahead(documents: Iterable[Any]) -> Iterator[None]:
    """``documents`` encoded now, for :func:`_json_serializer` to take while the unit of work writes them."""
    encoded = {id(document): (document, json_values.dumps(document)) for document in documents if document is not None}
    outer = getattr(_ENCODED_AHEAD, "documents", {})
    _ENCODED_AHEAD.documents = {**outer, **encoded}
    try:
        yield
    finally:
        _ENCODED_AHEAD.documents = outer


def insert_row_now(session: Session, table: Table, values: dict[str, Any]) -> None:
    """A new row of ``table`` (``values`` by column key) in a write transaction of its own that never waits, for the
    event loop: :class:`WriterBusy` at once, nothing written, when another writer of this process has its turn,
    another process holds SQLite's write lock, or the database is not an SQLite file (a write over the network would
    hold the loop). The columns not given get their defaults, as :func:`insert_row` gives them. Given as a dict, not
    an ORM object: making the object and reading its values back took a fifth of the write.

    On the loop a small write is spared two hand-overs to a thread and back, each a wake-up and a wait for the
    interpreter lock on a busy server. It goes through a connection of the engine's kept for it out of the pool
    (:func:`_loop_writer`), the statement made by :func:`prepare_insert`: the session's transaction, events and
    execution contexts doubled the cost of a design case's store (0.71-1.0 ms against 0.37-0.42 ms repeated back
    to back; 1.05-2.0 ms against 1.1-1.2 ms after other work, as in the server).
    """
    engine = session.get_bind()
    turn = _WRITER_TURNS.get(engine)
    if turn is None or engine not in _LOOP_WRITERS or not turn.acquire(blocking=False):
        raise WriterBusy
    try:
        values = dict(values)
        for key, default in _column_defaults(table):
            if key not in values:
                values[key] = default.arg(None) if default.is_callable else default.arg
        (statement,) = prepare_insert(engine.dialect, table, [values]).statements
        connection = _loop_writer(engine)
        try:
            connection.execute("BEGIN IMMEDIATE")
        except sqlite3.OperationalError as exc:
            if "locked" in str(exc) or "busy" in str(exc):
                raise WriterBusy from None
            raise
        try:
            connection.execute(*statement)
            connection.commit()
        except BaseException:
            connection.rollback()
            raise
    finally:
        turn.release()


def _loop_writer(engine: Engine) -> sqlite3.Connection:
    """The engine's connection for :func:`insert_row_now` (used with the engine's writer turn held): one of its
    own, set up as every connection of the engine is, but with a busy timeout of 0 for good. Setting the timeout
    to 0 and back around each write, on a connection of the pool, cost a fifth of the write. Taken out of the pool
    on the first write that finds one idle there (:class:`WriterBusy` until then); closed when the engine is
    disposed."""
    writer = _LOOP_WRITERS[engine]
    if writer is None:
        if not engine.pool.checkedin():
            raise WriterBusy                   # taking one from a pool with none idle could wait for a thread's
        pooled = engine.raw_connection()
        writer = pooled.driver_connection, pooled
        pooled.detach()                        # out of the pool: no session ever gets its busy timeout of 0
        writer[0].execute("PRAGMA busy_timeout=0")
        _LOOP_WRITERS[engine] = writer
    return writer[0]


def _close_loop_writer(engine: Engine) -> None:
    writer = _LOOP_WRITERS.get(engine)
    if writer is not None:
        _LOOP_WRITERS[engine] = None           # a disposed engine may still be used: it opens a new one then
        writer[1].close()


@contextmanager
def write_transaction(session: Session, documents: Iterable[Any] = ()) -> Iterator[Session]:
    """A unit of work that writes: all of it is committed, or none of it (``BEGIN IMMEDIATE`` on SQLite, after the
    process's other writers: see the module docstring).

    ``documents``: the JSON documents (dicts, lists) the unit writes to JSON columns, encoded here before the
    write lock is taken (encoding a batch's items or a group's answers in it would hold every other writer up).
    They are written as they were at this point: a document changed inside the unit must not be among them.
    """
    turn = _WRITER_TURNS.get(session.get_bind())
    with _encoded_ahead(documents), turn if turn is not None else nullcontext(), session.begin():
        session.connection(execution_options=WRITE_OPTIONS)
        yield session
