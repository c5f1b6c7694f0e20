"""IPOPT solvers and CasADi functions are built once per thread and structure, never shared."""

from __future__ import annotations

import threading

from solver.integrator import launch_function
from solver.per_thread import per_thread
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
