"""The merged catalogue is reused while the stored entries are the same, and rebuilt when one changes.

Routes read it on the event loop (``cords.catalog_now`` with an SQLite file's ``LoopReader``); every check
runs through that path as well as through the session, and the two must see the same catalogue.

The entries go through a migrated database, as the service stores them, so the key read back as JSON text
is the one the service uses. The references are the stored entries themselves: a cord's force at a strain
is read back from the entry's own table (a point of the curve), not from the catalogue code's output.
"""

from __future__ import annotations

import asyncio
import copy
import threading

import pytest
from sqlalchemy import update

from app.core.auth import NOBODY, owner, set_principal
from app.core.db import LoopReader, write_transaction
from app.models import UserCord, utc_now
from app.services import cords
from catalog.loader import builtin_catalog

ENTRY = {"id": "cache-test", "name": "Cache test cord", "manufacturer": "", "diameter_mm": 12.0,
         "elongation": [0.1, 0.5, 0.9], "force_n": [200.0, 420.0, 700.0], "mass_kg_per_m": 0.12}


def spec(entry: dict) -> dict:
    return cords.cord_spec_from_api_dict(entry).to_dict()


def store(session, entry: dict, created_by: str = "tester") -> None:
    with write_transaction(session):
        session.add(UserCord(id=entry["id"], spec=spec(entry), created_by=created_by))


def as_caller(actor: str) -> None:
    set_principal(owner(actor))


@pytest.fixture(autouse=True)
def nobody_afterwards():
    """The caller is a context variable of the test's thread: leave it as the next test expects it."""
    yield
    set_principal(NOBODY)


@pytest.fixture(params=["session", "event loop"])
def catalog_of(request):
    """The caller's catalogue as a route gets it: through the session in a thread, or read on the event loop."""
    if request.param == "session":
        return cords.catalog_for

    def on_the_loop(session, base):
        reader = LoopReader(session.get_bind().url.database)
        return asyncio.run(cords.catalog_now(session, base, reader))
    return on_the_loop


def test_same_entries_reuse_the_built_cords_and_callers_get_their_own_copy(sessions, catalog_of):
    base = builtin_catalog()
    with sessions() as session:
        store(session, ENTRY)
        as_caller("tester")
        first, second = catalog_of(session, base), catalog_of(session, base)
    assert first is not second                                   # each caller its own catalogue...
    assert first.get("cache-test") is second.get("cache-test")    # ...holding the same immutable cord
    assert float(first.get("cache-test").loading.force_n(0.5)) == 420.0
    assert "cache-test" not in base


def test_a_rewritten_entry_or_another_origin_is_never_served_stale(sessions, catalog_of):
    base = builtin_catalog()
    with sessions() as session:
        store(session, ENTRY)
        as_caller("tester")
        before = catalog_of(session, base)
        changed = copy.deepcopy(ENTRY)
        changed["force_n"] = [250.0, 480.0, 760.0]
        with write_transaction(session):                         # as a later cord test rewrites the entry
            session.execute(update(UserCord).where(UserCord.id == "cache-test").values(spec=spec(changed)))
        after = catalog_of(session, base)
        as_caller("someone-else")
        unseen = catalog_of(session, base)                # not approved: not theirs to see
        with write_transaction(session):
            session.execute(update(UserCord).where(UserCord.id == "cache-test")
                            .values(approved_at=utc_now(), approved_by="admin"))
        approved = catalog_of(session, base)
        with write_transaction(session):
            session.execute(update(UserCord).where(UserCord.id == "cache-test").values(deleted_at=utc_now()))
        deleted = catalog_of(session, base)
    assert float(before.get("cache-test").loading.force_n(0.5)) == 420.0
    assert float(after.get("cache-test").loading.force_n(0.5)) == 480.0
    assert cords.provenance(after, "cache-test") == "user-own"
    assert "cache-test" not in unseen
    assert approved.origin("cache-test") == cords.APPROVED_ORIGIN
    assert "cache-test" not in deleted


def test_the_event_loop_reads_the_entries_but_builds_a_catalogue_in_a_thread(sessions, monkeypatch):
    """Building a stored cord takes milliseconds: never on the loop. A hit is served on it."""
    built_on = []
    merge = cords._merge
    monkeypatch.setattr(cords, "_merge", lambda base, stored: built_on.append(threading.current_thread()) or
                        merge(base, stored))
    base = builtin_catalog().copy()                      # a base of its own: nothing cached for it yet

    async def twice(session, reader):
        loop_thread = threading.current_thread()
        first = await cords.catalog_now(session, base, reader)
        second = await cords.catalog_now(session, base, reader)
        return loop_thread, first, second

    with sessions() as session:
        store(session, ENTRY)
        as_caller("tester")
        loop_thread, first, second = asyncio.run(twice(session, LoopReader(session.get_bind().url.database)))
    assert len(built_on) == 1 and built_on[0] is not loop_thread      # built once, off the loop; then a hit
    assert float(second.get("cache-test").loading.force_n(0.5)) == 420.0 and "cache-test" in first


def test_a_file_the_loop_cannot_read_sends_the_read_to_the_session(sessions, tmp_path):
    base = builtin_catalog()
    missing = LoopReader(str(tmp_path / "missing.sqlite3"))
    assert missing.rows("SELECT 1") is None
    with sessions() as session:
        store(session, ENTRY)
        as_caller("tester")
        catalog = asyncio.run(cords.catalog_now(session, base, missing))
        no_reader = asyncio.run(cords.catalog_now(session, base, None))     # another database than SQLite
    assert float(catalog.get("cache-test").loading.force_n(0.5)) == 420.0
    assert float(no_reader.get("cache-test").loading.force_n(0.5)) == 420.0


def test_the_loop_reader_does_not_wait_for_a_writer(sessions):
    """Under WAL a reader sees the last commit while another connection holds the write lock."""
    with sessions() as session:
        store(session, ENTRY)
        reader = LoopReader(session.get_bind().url.database)
        with write_transaction(session):                 # BEGIN IMMEDIATE: the write lock is held
            session.execute(update(UserCord).where(UserCord.id == "cache-test").values(created_by="writer"))
            rows = reader.rows(cords._STORED_ENTRIES_SQL)
    assert [row[:2] for row in rows] == [("cache-test", "tester")]    # the committed row, not the pending one
