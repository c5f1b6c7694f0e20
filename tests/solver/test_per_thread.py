"""IPOPT solvers and CasADi functions are built once per thread and structure, never shared, and the
thread's cache is bounded by count and by bytes (least recently used first)."""

from __future__ import annotations

import ctypes
import ctypes.util
import gc
import threading

import casadi as ca
import pytest

from solver.integrator import launch_function
from solver.per_thread import (BYTES_PER_INSTRUCTION, approximate_bytes, cache_clear, cache_info, per_thread,
                               set_limits)
from solver.sizing.nlp import sizing_nlp


def test_one_object_per_thread_and_key():
    built = []

    @per_thread
    def build(a, b):
        built.append((a, b))
        return object()

    first = build(1, 2)
    assert build(1, 2) is first and build(1, 3) is not first
    other = []
    thread = threading.Thread(target=lambda: other.append(build(1, 2)))
    thread.start()
    thread.join()
    assert other[0] is not first
    assert built == [(1, 2), (1, 3), (1, 2)]


def test_the_sizing_nlp_and_launch_functions_are_not_shared_between_threads():
    here = (sizing_nlp(2), launch_function(16, 2))
    assert sizing_nlp(2) is here[0] and launch_function(16, 2) is here[1]
    there = []
    thread = threading.Thread(target=lambda: there.append((sizing_nlp(2), launch_function(16, 2))))
    thread.start()
    thread.join()
    assert there[0][0] is not here[0] and there[0][1] is not here[1]


@pytest.fixture
def limits():
    """Restore the cache's bounds and drop what a test cached."""
    old = set_limits()
    yield set_limits
    set_limits(**old)
    cache_clear()


def _function(terms: int) -> ca.Function:
    """An SX function of about ``terms`` instructions."""
    x = ca.SX.sym("x")
    return ca.Function(f"f{terms}", [x], [sum(ca.sin(k * x) for k in range(1, terms + 1))])


def test_the_cache_drops_the_least_recently_used_object_past_its_count(limits):
    cache_clear()
    limits(max_entries=3)
    built = []

    @per_thread
    def build(key):
        built.append(key)
        return _function(5)

    first = build(1)
    build(2), build(3)
    assert build(1) is first          # used again: now the most recent
    build(4)                          # four objects: 2 is the oldest and goes
    assert cache_info()["entries"] == 3 and cache_info()["evictions"] == 1
    assert build(1) is first and build(3) is not None and built == [1, 2, 3, 4]
    build(2)
    assert built == [1, 2, 3, 4, 2]   # it was dropped, so it is built again


def test_the_cache_drops_objects_past_its_bytes_and_counts_solvers_built_later(limits):
    cache_clear()
    one = approximate_bytes(_function(400))
    # Independent count: 400 sines and 399 additions, each a few instructions, at BYTES_PER_INSTRUCTION.
    assert 800 * BYTES_PER_INSTRUCTION <= one <= 2000 * BYTES_PER_INSTRUCTION
    limits(max_entries=100, max_bytes=int(2.5 * one))

    class Holder:   # an object that builds a function after it was cached, as an NLP builds IPOPT
        def __init__(self):
            self.functions = {}

    @per_thread
    def build(key):
        holder = Holder()
        holder.functions["now"] = _function(400)
        return holder

    a, b = build("a"), build("b")
    assert cache_info()["evictions"] == 0
    a.functions["later"] = _function(400)     # a grows to two functions: a + b = 3 > 2.5
    build("a")                                # a used last: b is the older one
    build("c")
    assert cache_info()["evictions"] == 2     # b, then a too (a + c = 3 functions)
    assert cache_info()["entries"] == 1 and build("c") is not None
    assert build("a") is not a and build("b") is not b


def test_one_object_larger_than_the_bound_is_kept_alone(limits):
    cache_clear()
    limits(max_bytes=1)

    @per_thread
    def build(key):
        return _function(10)

    first = build(1)
    assert build(1) is first and cache_info()["entries"] == 1
    build(2)
    assert cache_info()["entries"] == 1 and build(1) is not first


def test_the_estimate_is_near_what_malloc_counts_for_a_launch_function():
    mallinfo2 = getattr(ctypes.CDLL(ctypes.util.find_library("c")), "mallinfo2", None)
    if mallinfo2 is None:
        pytest.skip("glibc's mallinfo2 is needed to count heap bytes")

    class Info(ctypes.Structure):
        _fields_ = [(name, ctypes.c_size_t) for name in
                    ("arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks", "fsmblks", "uordblks", "fordblks",
                     "keepcost")]

    mallinfo2.restype = Info

    def in_use() -> int:
        info = mallinfo2()
        return info.uordblks + info.hblkhd

    # No collection in between: freeing earlier tests' garbage during the build made the difference negative once.
    gc.collect()
    gc.disable()
    try:
        before = in_use()
        function = launch_function.__wrapped__(60, 8)   # built here, not taken from the cache
        measured = in_use() - before
    finally:
        gc.enable()
    assert 0.6 * measured <= approximate_bytes(function) <= 1.6 * measured
