"""Which catalogue cords a design may search, and what the answer then rests on.

Estimated cords (derived from another cord's curve) are left out of a search
unless the request sets ``search.allow_estimated_cords``; a cord without an
unloading branch is sized on the conservative stand-in of
:func:`catalog.assumptions.with_assumed_hysteresis`, and the worker re-checks
the loading branch and an estimate's force band (:mod:`solver.cord_checks`).
"""

from __future__ import annotations

from catalog.assumptions import needs_assumed_hysteresis, with_assumed_hysteresis
from catalog.cord import Cord
from catalog.loader import Catalog

from app.core.errors import Problem
from app.schemas.designs import Search


def searchable_cord_ids(catalog: Catalog, search: Search, location: list[str | int]) -> list[str]:
    """The request's cord ids, or the catalogue's; an estimated cord only with ``allow_estimated_cords``."""
    allowed = search.allow_estimated_cords
    if not search.cord_ids:
        return [cord_id for cord_id in catalog.ids if allowed or catalog.get(cord_id).data_quality != "estimated"]
    if not allowed:
        estimated = [(i, cord_id) for i, cord_id in enumerate(search.cord_ids)
                     if cord_id in catalog and catalog.get(cord_id).data_quality == "estimated"]
        if estimated:
            errors = [{"location": ["body", *location, i], "field": ".".join(map(str, [*location, i])),
                       "reason": f"cord {cord_id!r} is estimated (derived from another cord's curve, not measured): "
                                 "set search.allow_estimated_cords to true to search it (the design is then "
                                 "re-checked across its force band), or test the cord (POST /api/v1/cord-tests)",
                       "type": "estimated_cord", "input": cord_id} for i, cord_id in estimated]
            raise Problem(422, errors[0]["reason"], slug="estimated-cord", title="Estimated cord not allowed",
                          errors=errors)
    return list(search.cord_ids)


def launch_cords(cords: tuple[Cord, ...]) -> tuple[tuple[Cord, ...], frozenset[str]]:
    """The cords as the sizing sees them (the conservative launch branch where none is known), and the ids
    of those that got it."""
    reduced = frozenset(c.id for c in cords if needs_assumed_hysteresis(c))
    return tuple(with_assumed_hysteresis(c) for c in cords), reduced
