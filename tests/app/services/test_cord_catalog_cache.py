"""The merged catalogue is reused while the stored entries are the same, and rebuilt when one changes.

The entries go through a migrated database, as the service stores them, so the key read back as JSON text
is the one the service uses. The references are the stored entries themselves: a cord's force at a strain
is read back from the entry's own table (a point of the curve), not from the catalogue code's output.
"""

from __future__ import annotations

import copy

import pytest
from sqlalchemy import update

from app.core.auth import NOBODY, owner, set_principal
from app.core.db import write_transaction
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


def test_same_entries_reuse_the_built_cords_and_callers_get_their_own_copy(sessions):
    base = builtin_catalog()
    with sessions() as session:
        store(session, ENTRY)
        as_caller("tester")
        first, second = cords.catalog_for(session, base), cords.catalog_for(session, base)
    assert first is not second                                   # each caller its own catalogue...
    assert first.get("cache-test") is second.get("cache-test")    # ...holding the same immutable cord
    assert float(first.get("cache-test").loading.force_n(0.5)) == 420.0
    assert "cache-test" not in base


def test_a_rewritten_entry_or_another_origin_is_never_served_stale(sessions):
    base = builtin_catalog()
    with sessions() as session:
        store(session, ENTRY)
        as_caller("tester")
        before = cords.catalog_for(session, base)
        changed = copy.deepcopy(ENTRY)
        changed["force_n"] = [250.0, 480.0, 760.0]
        with write_transaction(session):                         # as a later cord test rewrites the entry
            session.execute(update(UserCord).where(UserCord.id == "cache-test").values(spec=spec(changed)))
        after = cords.catalog_for(session, base)
        as_caller("someone-else")
        unseen = cords.catalog_for(session, base)                # not approved: not theirs to see
        with write_transaction(session):
            session.execute(update(UserCord).where(UserCord.id == "cache-test")
                            .values(approved_at=utc_now(), approved_by="admin"))
        approved = cords.catalog_for(session, base)
        with write_transaction(session):
            session.execute(update(UserCord).where(UserCord.id == "cache-test").values(deleted_at=utc_now()))
        deleted = cords.catalog_for(session, base)
    assert float(before.get("cache-test").loading.force_n(0.5)) == 420.0
    assert float(after.get("cache-test").loading.force_n(0.5)) == 480.0
    assert cords.provenance(after, "cache-test") == "user-own"
    assert "cache-test" not in unseen
    assert approved.origin("cache-test") == cords.APPROVED_ORIGIN
    assert "cache-test" not in deleted
