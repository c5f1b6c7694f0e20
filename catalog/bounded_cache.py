"""A map shared by threads that keeps only its most recently used entries."""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Generic, TypeVar

K = TypeVar("K", bound=Hashable)
V = TypeVar("V")


def _one(value: object) -> int:
    return 1


class BoundedCache(Generic[K, V]):
    """Entries weighing at most ``size`` in all; a lookup makes an entry the most recent, and the least recent goes
    first. Each entry weighs 1 (``size`` counts entries) unless ``weight`` says otherwise, e.g. ``len`` for a
    budget in bytes; an entry weighing more than ``size`` on its own is not kept.

    The caller builds a missing value outside the lock (two threads may build the same one; the last kept wins),
    so a slow build holds no other reader up.
    """

    def __init__(self, size: int, weight: Callable[[V], int] = _one) -> None:
        if size < 1:
            raise ValueError(f"a bounded cache keeps at least one entry (size {size})")
        self.size = size
        self._weight = weight
        self._entries: OrderedDict[K, tuple[V, int]] = OrderedDict()
        self._total = 0
        self._lock = threading.Lock()

    def get(self, key: K) -> V | None:
        """The value kept for ``key``, or None."""
        with self._lock:
            entry = self._entries.get(key)
            if entry is None:
                return None
            self._entries.move_to_end(key)
            return entry[0]

    def put(self, key: K, value: V) -> None:
        """Keep ``value`` for ``key``, dropping the least recently used entries past the size."""
        weight = self._weight(value)
        with self._lock:
            replaced = self._entries.pop(key, None)
            if replaced is not None:
                self._total -= replaced[1]
            if weight > self.size:
                return
            self._entries[key] = (value, weight)
            self._total += weight
            while self._total > self.size:
                _, (_, dropped) = self._entries.popitem(last=False)
                self._total -= dropped

    @property
    def total(self) -> int:
        """The weight of the entries kept (their number, unless ``weight`` was given)."""
        return self._total

    def __len__(self) -> int:
        return len(self._entries)
