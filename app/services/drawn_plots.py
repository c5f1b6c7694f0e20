"""Plots drawn from stored documents, kept in memory for their next read.

Drawing one of the plots below takes matplotlib 0.1–0.4 s, in a thread of the
server that holds the interpreter's lock for most of it, so every read slowed
the event loop and the other requests. What each one shows is fixed by what
its key names, so a second read of the same key can be answered with the
same bytes:

- a calibration, a cord test, a trade study: stored once, never changed (no
  route edits or deletes them), so their id is enough;
- a case's cord curve: the case (its read refuses a deleted one) and the
  cord's entry as the catalogue has it now, by content (:func:`content_key`):
  an added cord's id is never given to another, but the key need not rely
  on that;
- a sweep's map: its table as read now (a deleted case leaves it) and the
  axes asked.

The cache is bounded in bytes (``Settings.drawn_plot_cache_bytes``): the plot
read least recently goes first. Two first reads of one key at once both draw;
the second stored replaces the first, the same bytes.
"""

from __future__ import annotations

import hashlib
import pickle
from collections.abc import Callable, Hashable
from typing import Any

from catalog.bounded_cache import BoundedCache


def content_key(value: Any) -> str:
    """A digest of ``value``'s pickle: a key that changes whenever anything in the value does."""
    return hashlib.sha256(pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)).hexdigest()


class DrawnPlots:
    """SVG documents by key, at most ``max_bytes`` of them in all, the least recently read dropped first (0 keeps
    none). Safe to use from several threads (the routes that draw run in threads)."""

    def __init__(self, max_bytes: int):
        if max_bytes < 0:
            raise ValueError(f"max_bytes must be ≥ 0 (0 keeps nothing), not {max_bytes}")
        self._kept: BoundedCache[Hashable, bytes] | None = BoundedCache(max_bytes, weight=len) if max_bytes else None

    def __len__(self) -> int:
        return len(self._kept) if self._kept is not None else 0

    @property
    def stored_bytes(self) -> int:
        return self._kept.total if self._kept is not None else 0

    def kept(self, key: Hashable) -> bytes | None:
        """The plot kept under ``key``, or None: a look that never draws (a route on the event loop asks this
        first, and draws in a thread only when nothing is kept)."""
        return self._kept.get(key) if self._kept is not None else None

    def get_or_draw(self, key: Hashable, draw: Callable[[], bytes]) -> bytes:
        """The plot kept under ``key``, else ``draw()`` kept under it. What ``draw`` raises (a 404 for a document
        that is not there) goes to the caller, and nothing is kept."""
        svg = self.kept(key)
        if svg is None:
            svg = draw()
            if self._kept is not None:
                self._kept.put(key, svg)
        return svg
