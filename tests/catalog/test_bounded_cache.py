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


def test_a_weighed_cache_keeps_its_budget_and_not_an_entry_heavier_than_all_of_it():
    cache: BoundedCache[str, bytes] = BoundedCache(10, weight=len)
    cache.put("a", b"aaaa")
    cache.put("b", b"bbbb")
    assert cache.get("a") == b"aaaa"
    cache.put("c", b"cccc")                  # 12 > 10: "b", the least recent, goes
    assert cache.get("b") is None and cache.total == 8 and len(cache) == 2
    cache.put("a", b"aaaaaa")                # replaced: its old weight counts no more
    assert cache.total == 10
    cache.put("big", b"x" * 11)
    assert cache.get("big") is None and cache.total == 10 and cache.get("a") == b"aaaaaa"
