"""The merged catalogue is reused while the stored entries are the same, and rebuilt when one changes.

The references are the stored entries themselves: a cord's force at a strain is read back from the
entry's own table (a point of the curve), not from the catalogue code's output.
"""

from __future__ import annotations

import copy

from app.models import UserCord
from app.services import cords
from catalog.loader import builtin_catalog

ENTRY = {"id": "cache-test", "name": "Cache test cord", "manufacturer": "", "diameter_mm": 12.0,
         "elongation": [0.1, 0.5, 0.9], "force_n": [200.0, 420.0, 700.0], "mass_kg_per_m": 0.12}


def stored(entry: dict) -> UserCord:
    spec = cords.cord_spec_from_api_dict(entry).to_dict()
    return UserCord(id=entry["id"], spec=spec, created_by="tester")


def test_same_entries_reuse_the_built_cords_and_callers_get_their_own_copy():
    base = builtin_catalog()
    row = stored(ENTRY)
    first = cords._merged.get(base, [(row, cords.OWN_ORIGIN)])
    second = cords._merged.get(base, [(row, cords.OWN_ORIGIN)])
    assert first is not second                                   # each caller its own catalogue...
    assert first.get("cache-test") is second.get("cache-test")    # ...holding the same immutable cord
    assert float(first.get("cache-test").loading.force_n(0.5)) == 420.0
    assert "cache-test" not in base


def test_a_rewritten_entry_or_another_origin_is_never_served_stale():
    base = builtin_catalog()
    row = stored(ENTRY)
    before = cords._merged.get(base, [(row, cords.OWN_ORIGIN)])
    changed = copy.deepcopy(ENTRY)
    changed["force_n"] = [250.0, 480.0, 760.0]
    row.spec = stored(changed).spec                              # as a later cord test rewrites the entry
    after = cords._merged.get(base, [(row, cords.OWN_ORIGIN)])
    assert float(before.get("cache-test").loading.force_n(0.5)) == 420.0
    assert float(after.get("cache-test").loading.force_n(0.5)) == 480.0
    approved = cords._merged.get(base, [(row, cords.APPROVED_ORIGIN)])
    assert approved.origin("cache-test") == cords.APPROVED_ORIGIN
    assert cords.provenance(after, "cache-test") == "user-own"
    assert "cache-test" not in cords._merged.get(base, [])
