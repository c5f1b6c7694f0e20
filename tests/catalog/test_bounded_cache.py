"""The bounded cache keeps its most recently used entries and drops the least recent first."""

from __future__ import annotations

import pytest

from catalog.bounded_cache import BoundedCache


def test_a_lookup_keeps_an_entry_and_the_least_recently_used_goes_first():
    cache: BoundedCache[str, int] = BoundedCache(2)
    cache.put("a", 1)
    cache.put("b", 2)
    assert cache.get("a") == 1              # "a" is now the most recent...
    cache.put("c", 3)                        # ...so "b" goes
    assert cache.get("b") is None and cache.get("a") == 1 and cache.get("c") == 3 and len(cache) == 2


def test_putting_a_kept_key_again_replaces_it_and_makes_it_the_most_recent():
    cache: BoundedCache[str, int] = BoundedCache(2)
    cache.put("a", 1)
    cache.put("b", 2)
    cache.put("a", 10)
    cache.put("c", 3)
    assert cache.get("a") == 10 and cache.get("b") is None and len(cache) == 2


def test_a_cache_keeps_at_least_one_entry():
    with pytest.raises(ValueError, match="at least one"):
        BoundedCache(0)
