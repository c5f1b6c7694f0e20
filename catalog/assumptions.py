"""What an answer with a cord rests on: its data quality, a missing branch, an estimated mass, temperature.

:func:`assumptions` lists them as ``{cord_id, field, text}`` for the API's
``assumptions``; :func:`with_assumed_hysteresis` is the conservative
stand-in for a missing unloading branch (the speed side of a design check).
"""

from __future__ import annotations

import dataclasses
from typing import Any

from catalog.bounded_cache import BoundedCache
from catalog.cord import Cord
from catalog.quality import (
    ESTIMATE_FORCE_BAND_SOURCE,
    HYSTERESIS_NEGLIGIBLE_MAX_DIAMETER_MM,
    TYPICAL_HYSTERESIS_LOSS,
    TYPICAL_HYSTERESIS_SOURCE,
    hysteresis_assumed,
)

_ESTIMATED_STATUSES = ("derived", "second-hand")


def needs_assumed_hysteresis(cord: Cord) -> bool:
    """No unloading branch, and not a diameter for which the paper neglects hysteresis."""
    return hysteresis_assumed(cord.diameter_mm, cord.unloading is not None)


#: Stand-ins already made, by the cord object they stand in for: a catalogue's cords are the same objects request
#: after request, and deriving a curve's tables and checking the cord again cost a design request a share of its
#: time on the event loop. Each entry holds its cord, so that cord's id cannot be reused while it is kept.
_STAND_INS: BoundedCache[int, tuple[Cord, Cord]] = BoundedCache(256)


def with_assumed_hysteresis(cord: Cord) -> Cord:
    """The cord with the typical hysteresis loss taken off its loading curve as its launch branch.

    Loading work × (1 − h) is what the launch gets back when the branch is the loading curve × (1 − h).
    Returns the cord itself when it has an unloading branch or hysteresis is negligible for it.
    """
    if not needs_assumed_hysteresis(cord):
        return cord
    kept = _STAND_INS.get(id(cord))
    if kept is not None and kept[0] is cord:
        return kept[1]
    stand_in = dataclasses.replace(cord, unloading=cord.loading.scaled(1.0 - TYPICAL_HYSTERESIS_LOSS))
    _STAND_INS.put(id(cord), (cord, stand_in))
    return stand_in


def _entry(cord: Cord, field: str, text: str) -> dict[str, str]:
    return {"cord_id": cord.id, "field": field, "text": text}


def assumptions(cord: Cord, *, temperature_c: float | None = None, include_cord_mass: bool = True,
                hysteresis_reduced: bool = False, design_check: bool = False) -> list[dict[str, str]]:
    """What a result with ``cord`` assumed, one ``{cord_id, field, text}`` per item.

    Parameters
    ----------
    hysteresis_reduced : bool
        The launch branch is the loading curve × (1 − h) (:func:`with_assumed_hysteresis`).
    design_check : bool
        The answer is a design (whose checks re-run estimated cords across their band).
    """
    out = []
    quality = cord.data_quality
    loading_source = cord.sources.get("loading", {})
    if quality is None:
        out.append(_entry(cord, "data_quality", "the cord was given in the request: its curve is the requester's, "
                                                "with no stated source"))
    elif quality == "estimated":
        band = cord.force_band
        checked = " A design is re-checked at both ends of the band." if design_check else ""
        out.append(_entry(cord, "data_quality",
                          f"estimated curve, not measured on this cord ({loading_source.get('source', '')}): the "
                          f"real force may lie between × {band[0]:g} and × {band[1]:g} of it "
                          f"({ESTIMATE_FORCE_BAND_SOURCE}).{checked}"))
    else:
        out.append(_entry(cord, "data_quality", f"{quality} curve: {loading_source.get('source', '')}"))

    if hysteresis_reduced:
        out.append(_entry(cord, "unloading",
                          f"no unloading branch: exit speed is checked on the loading curve × (1 − "
                          f"{TYPICAL_HYSTERESIS_LOSS:g}), a typical hysteresis loss of natural-rubber cord "
                          f"({TYPICAL_HYSTERESIS_SOURCE}); peak acceleration and rated load are checked on the "
                          "loading branch"))
    elif cord.unloading is None:
        if cord.diameter_mm is not None and cord.diameter_mm <= HYSTERESIS_NEGLIGIBLE_MAX_DIAMETER_MM:
            why = (f"hysteresis is neglected for Ø ≤ {HYSTERESIS_NEGLIGIBLE_MAX_DIAMETER_MM:g} mm (Novaković & "
                   "Medar 2013, Assumption 13)")
        else:
            why = (f"hysteresis neglected, which overstates the energy returned (typically "
                   f"{100 * TYPICAL_HYSTERESIS_LOSS:.0f} % is lost: {TYPICAL_HYSTERESIS_SOURCE})")
        out.append(_entry(cord, "unloading", f"no unloading branch: the loading curve is used; {why}"))

    for fit in cord.curve_fit:
        out.append(_entry(cord, "curve_fit", fit.text()))

    mass_source = cord.sources.get("mass_kg_per_m", {})
    if cord.mass_kg_per_m is None or cord.mass_kg_per_m == 0:
        if include_cord_mass:
            out.append(_entry(cord, "mass_kg_per_m", "mass per metre not known: the cords' own mass is neglected"))
    elif mass_source.get("status") in _ESTIMATED_STATUSES:
        out.append(_entry(cord, "mass_kg_per_m", f"estimated mass per metre {cord.mass_kg_per_m:g} kg/m: "
                                                 f"{mass_source.get('note') or mass_source.get('source', '')}"))
    note = cord.temperature_note(temperature_c)
    if note:
        out.append(_entry(cord, "temperature_coefficient_per_k", note.removeprefix(f"cord {cord.id}: ")))
    return out


def assumptions_for(cords: list[Cord], reduced_ids: frozenset[str] | set[str] = frozenset(),
                    **options: Any) -> list[dict[str, str]]:
    """:func:`assumptions` of several cords, each once, in order (``reduced_ids``: those whose launch
    branch is the loading curve × (1 − h))."""
    seen, out = set(), []
    for cord in cords:
        if cord.id not in seen:
            seen.add(cord.id)
            out.extend(assumptions(cord, hysteresis_reduced=cord.id in reduced_ids, **options))
    return out
