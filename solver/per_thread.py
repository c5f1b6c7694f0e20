"""One bounded cache per thread for CasADi functions and IPOPT solvers.

CasADi functions hold evaluation buffers and IPOPT solver objects are not
thread-safe, so each thread builds its own, once per structure (the
arguments of the builder), and reuses it for later calls.

Every builder wrapped by :func:`per_thread` shares one least-recently-used
cache per thread, bounded by the number of objects (:data:`MAX_ENTRIES`) and by
their approximate size (:data:`MAX_BYTES`): when a new object passes either
bound, the objects used longest ago are dropped (a caller still holding one
keeps it alive until it is done). The size of an object is estimated from the
CasADi functions it holds, including solvers it builds after it is cached
(:func:`approximate_bytes`), and re-estimated whenever an object is added.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools
import threading
from collections import OrderedDict
from typing import Any, Callable, TypeVar

import casadi as ca

T = TypeVar("T")

#: Most objects one thread keeps, over all builders.
MAX_ENTRIES = 32
#: Most bytes (approximate, :func:`approximate_bytes`) one thread keeps, over all builders: room for what
#: the curve slots of 2, 4 and 8 segments need together (sizing NLPs with their solvers, the simulator's
#: functions and its sensitivities, 50–80 MB a slot, the largest part), so that cords of every slot can
#: alternate without rebuilding.
MAX_BYTES = 256 * 2**20
#: Heap bytes per instruction of a CasADi SX function, graph and buffers included: 61–77 B measured by
#: malloc's in-use count around building the sizing NLPs, their IPOPT solvers and the simulator's
#: function for 2, 8 and 16 curve segments (glibc 2.36, CasADi 3.6).
BYTES_PER_INSTRUCTION = 72
#: Bytes per element of a function's work vector.
BYTES_PER_WORK_ELEMENT = 8

_limits = {"max_entries": MAX_ENTRIES, "max_bytes": MAX_BYTES}
_local = threading.local()


def set_limits(max_entries: int | None = None, max_bytes: int | None = None) -> dict[str, int]:
    """Change the per-thread bounds for every thread (None leaves one as it is); returns the old ones."""
    old = dict(_limits)
    if max_entries is not None:
        if max_entries < 1:
            raise ValueError(f"max_entries must be >= 1, got {max_entries}")
        _limits["max_entries"] = int(max_entries)
    if max_bytes is not None:
        if max_bytes < 0:
            raise ValueError(f"max_bytes must be >= 0, got {max_bytes}")
        _limits["max_bytes"] = int(max_bytes)
    return old


def _function_bytes(function: ca.Function, seen: set[int]) -> int:
    if id(function) in seen:
        return 0
    seen.add(id(function))
    size = BYTES_PER_WORK_ELEMENT * int(function.sz_w())
    if function.is_a("SXFunction"):
        size += BYTES_PER_INSTRUCTION * int(function.n_instructions())
    try:
        dependents = function.get_function()   # what a solver or a derivative built for itself
    except RuntimeError:
        dependents = []
    for name in dependents:
        size += _function_bytes(function.get_function(name), seen)
    return size


def approximate_bytes(obj: Any, _seen: set[int] | None = None, _depth: int = 0) -> int:
    """Estimated heap bytes of the CasADi functions ``obj`` holds [B].

    ``obj`` may be a function, or a container or plain object holding functions
    (an NLP wrapper and the solvers it built); other values count nothing.
    """
    seen = set() if _seen is None else _seen
    if _depth > 4 or id(obj) in seen:
        return 0
    if isinstance(obj, ca.Function):
        return _function_bytes(obj, seen)
    seen.add(id(obj))
    if isinstance(obj, dict):
        items = obj.values()
    elif isinstance(obj, (list, tuple)):
        items = obj
    elif hasattr(obj, "__dict__") and not isinstance(obj, type):
        items = vars(obj).values()
    else:
        return 0
    return sum(approximate_bytes(item, seen, _depth + 1) for item in items)


def _release_freed_memory() -> None:
    """Give freed heap pages back to the system, so that the RSS follows the cache (glibc only)."""
    trim = getattr(_libc(), "malloc_trim", None)
    if trim is not None:
        trim(0)


@functools.lru_cache(maxsize=1)
def _libc():
    name = ctypes.util.find_library("c")
    try:
        return ctypes.CDLL(name) if name else None
    except OSError:
        return None


class _ThreadCache:
    """One thread's objects, least recently used first, with their estimated sizes."""

    def __init__(self) -> None:
        self.entries: OrderedDict[tuple, Any] = OrderedDict()
        self.sizes: dict[tuple, int] = {}
        self.builds = 0
        self.evictions = 0

    def get(self, key: tuple, build: Callable[[], Any]) -> Any:
        if key in self.entries:
            self.entries.move_to_end(key)
            return self.entries[key]
        obj = build()
        self.builds += 1
        self.entries[key] = obj
        self._evict(keep=key)
        return obj

    def _evict(self, keep: tuple) -> None:
        # Sizes are re-estimated now: an object may have built solvers since it was cached.
        self.sizes = {k: approximate_bytes(v) for k, v in self.entries.items()}
        evicted = False
        while len(self.entries) > 1 and (len(self.entries) > _limits["max_entries"]
                                         or sum(self.sizes.values()) > _limits["max_bytes"]):
            oldest = next(iter(self.entries))
            if oldest == keep:   # the object just built is never the one dropped
                self.entries.move_to_end(oldest)
                continue
            del self.entries[oldest]
            del self.sizes[oldest]
            self.evictions += 1
            evicted = True
        if evicted:
            _release_freed_memory()

    def info(self) -> dict[str, int]:
        return {"entries": len(self.entries), "bytes": sum(self.sizes.values()), "builds": self.builds,
                "evictions": self.evictions, **_limits}


def _thread_cache() -> _ThreadCache:
    cache = getattr(_local, "cache", None)
    if cache is None:
        cache = _local.cache = _ThreadCache()
    return cache


def cache_info() -> dict[str, int]:
    """This thread's cache: ``entries``, ``bytes`` (estimated when last added to), ``builds``, ``evictions``
    and the bounds ``max_entries``, ``max_bytes``."""
    return _thread_cache().info()


def cache_clear() -> None:
    """Drop every object this thread cached, and start its counts afresh."""
    cache = _thread_cache()
    cache.entries.clear()
    cache.sizes.clear()
    cache.builds = cache.evictions = 0
    _release_freed_memory()


def per_thread(build: Callable[..., T]) -> Callable[..., T]:
    """``build(*key)`` called once per thread and positional ``key`` while cached; later calls return that object.

    The object stays cached until the thread's bounds (:data:`MAX_ENTRIES`, :data:`MAX_BYTES`,
    :func:`set_limits`) drop it as the least recently used; it is then built again on its next use.
    """
    @functools.wraps(build)
    def get(*key) -> T:
        return _thread_cache().get((get, *key), lambda: build(*key))

    return get
