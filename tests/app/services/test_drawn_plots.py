"""The plots kept for their next read: a byte budget, the least recently read dropped first, keys by content."""

from __future__ import annotations

import dataclasses
import threading

import pytest

from app.core.errors import Problem
from app.services.drawn_plots import DrawnPlots, content_key
from catalog.loader import builtin_catalog


def test_the_budget_drops_the_plot_read_least_recently():
    plots = DrawnPlots(max_bytes=10)
    drawn: list[str] = []

    def read(key: str) -> bytes:
        def draw() -> bytes:
            drawn.append(key)
            return key.encode() * 4

        return plots.get_or_draw(key, draw)

    for key in ("a", "b", "a", "c", "a", "b"):       # "c" makes 12 bytes: "b", read least recently, goes
        assert read(key) == key.encode() * 4
    assert drawn == ["a", "b", "c", "b"]
    assert plots.stored_bytes == 8 and len(plots) == 2


def test_kept_looks_without_drawing_and_counts_as_a_read():
    plots = DrawnPlots(max_bytes=10)
    assert plots.kept("a") is None and len(plots) == 0          # nothing drawn, nothing kept
    plots.get_or_draw("a", lambda: b"aaaa")
    plots.get_or_draw("b", lambda: b"bbbb")
    assert plots.kept("a") == b"aaaa"                             # "a" is now the one read last ...
    plots.get_or_draw("c", lambda: b"cccc")
    assert plots.kept("b") is None and plots.kept("a") == b"aaaa"  # ... so "b" went to make room


def test_a_budget_of_zero_keeps_none_and_a_negative_one_is_refused():
    plots = DrawnPlots(max_bytes=0)
    assert plots.get_or_draw("a", lambda: b"drawn") == b"drawn" and len(plots) == 0 and plots.kept("a") is None
    with pytest.raises(ValueError, match="max_bytes"):
        DrawnPlots(max_bytes=-1)


def test_get_or_draw_draws_once_and_keeps_nothing_when_the_drawing_raises():
    plots = DrawnPlots(max_bytes=1000)
    drawn = []

    def draw() -> bytes:
        drawn.append(1)
        return b"<svg/>"

    assert plots.get_or_draw("k", draw) == plots.get_or_draw("k", draw) == b"<svg/>"
    assert len(drawn) == 1

    def missing() -> bytes:
        raise Problem(404, "not there", slug="not-found")

    with pytest.raises(Problem):
        plots.get_or_draw("gone", missing)
    assert len(plots) == 1 and plots.get_or_draw("gone", lambda: b"there now") == b"there now"


def test_many_threads_keep_the_budget():
    plots = DrawnPlots(max_bytes=5_000)

    def fill(offset: int) -> None:
        for i in range(300):
            plots.get_or_draw((offset, i % 40), lambda: b"x" * 97)

    threads = [threading.Thread(target=fill, args=(n,)) for n in range(6)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert plots.stored_bytes == 97 * len(plots) <= 5_000


def test_the_content_key_of_a_cord_changes_with_any_of_its_figures():
    first, second = builtin_catalog(), builtin_catalog()
    cord_id = first.ids[0]
    assert content_key(first.get(cord_id)) == content_key(second.get(cord_id))     # the same entry, read again
    assert content_key(first.get(cord_id)) != content_key(first.get(first.ids[1]))
    for change in ({"name": "renamed"}, {"mass_kg_per_m": 0.0123}, {"max_elongation": 0.79}):
        assert content_key(dataclasses.replace(first.get(cord_id), **change)) != content_key(first.get(cord_id))
