"""One cache per thread for CasADi functions and IPOPT solvers.

CasADi functions hold evaluation buffers and IPOPT solver objects are not
thread-safe, so each thread builds its own, once per structure (the
arguments of the builder), and reuses it for every later call.
"""

from __future__ import annotations

import functools
import threading
from typing import Callable, TypeVar

T = TypeVar("T")


def per_thread(build: Callable[..., T]) -> Callable[..., T]:
    """``build(*key)`` called once per thread and positional ``key``; later calls return that object."""
    local = threading.local()

    @functools.wraps(build)
    def get(*key) -> T:
        cache = getattr(local, "cache", None)
        if cache is None:
            cache = local.cache = {}
        if key not in cache:
            cache[key] = build(*key)
        return cache[key]

    return get
