"""How far a cord's figures can be trusted: its data quality, the estimates' force band, typical hysteresis.

Every catalogue entry is one of

- ``published``: its loading curve is printed by its maker, a standard or a paper;
- ``measured``: its curves were fitted to a tensile test of the cord (:mod:`catalog.tensile`),
  or given by a user as their own data;
- ``estimated``: its curve was computed here from another cord's (area scaling) or quoted
  second-hand: nobody measured this cord.

The quality follows from the status of the loading curve's source, so it
cannot disagree with the sources an entry shows. ``docs/catalog.md``
derives the figures below in words.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

DATA_QUALITIES = ("published", "measured", "estimated")

#: Loading-curve source status → data quality.
_QUALITY_OF_STATUS = {
    "published": "published",
    "measured": "measured",
    "user-supplied": "measured",
    "derived": "estimated",
    "second-hand": "estimated",
}
_WHY = {
    "published": "the loading curve is published",
    "measured": "the curves were fitted to a tensile test of this cord",
    "user-supplied": "the loading curve was given by a user as their own data, without a stated source",
    "derived": "the loading curve is derived from another cord's, not measured on this one",
    "second-hand": "the loading curve is quoted second-hand, not checked against its original",
}

#: 1 lbf [N].
NEWTON_PER_LBF = 4.4482216152605
#: The published Ø18 mm line at 80 % strain [N] (the paper's eq. 25), which the estimates scale by area.
SANDOW_18_FORCE_AT_80_PERCENT_N = 1114.0
SANDOW_18_DIAMETER_MM = 18.0
#: Second-hand MIL-C-5651D ring test loads [lbf] by nominal diameter [in] (the built-in entries' test_load_n).
RING_TEST_LOADS_LBF = {5 / 8: 750.0, 3 / 4: 950.0, 13 / 16: 1160.0}


def ring_load_ratios() -> dict[float, float]:
    """Ring test load per strand over the area-scaled estimate at 80 % strain, by diameter [in] → [-].

    A ring is a closed loop: the test load pulls two strands, so one strand
    carries half of it. The estimate is ``(d / 18 mm)² × 1114 N``.
    """
    out = {}
    for inch, lbf in RING_TEST_LOADS_LBF.items():
        estimate_n = SANDOW_18_FORCE_AT_80_PERCENT_N * (inch * 25.4 / SANDOW_18_DIAMETER_MM) ** 2
        out[inch] = lbf * NEWTON_PER_LBF / 2.0 / estimate_n
    return out


def _estimate_force_band() -> tuple[float, float]:
    # The largest disagreement, rounded outwards to 0.01, taken in both directions: the ring loads
    # put the real cords above the estimates, but the stretch of the ring test is not stated and the
    # area-scaled Sandow sizes have no check at all, so nothing rules out an estimate that is too high.
    worst = math.ceil(max(ring_load_ratios().values()) * 100.0) / 100.0
    return (math.floor(100.0 / worst) / 100.0, worst)


#: Factors on an estimated cord's force that bracket the real cord's [-] (low, high).
ESTIMATE_FORCE_BAND = _estimate_force_band()
ESTIMATE_FORCE_BAND_SOURCE = (
    "comparison of the second-hand MIL-C-5651D ring test loads (5/8, 3/4, 13/16 in: 750, 950, 1160 lbf, "
    "half per strand) with the area-scaled estimates at 80 % strain: ratios "
    + ", ".join(f"{r:.2f}" for r in ring_load_ratios().values())
    + "; the band is the largest ratio, both ways (see docs/catalog.md)")

#: Typical hysteresis loss of natural-rubber shock cord [-]: (loading work − unloading work) / loading work.
TYPICAL_HYSTERESIS_LOSS = 0.26
TYPICAL_HYSTERESIS_SOURCE = (
    "Kayacı & Kaya 2025, 'Experimental and Constitutive Modelling of Viscoelastic Responses in Carbon "
    "Black-Filled Natural Rubber Under Cyclic and Relaxation Loading', Polymers 17(23) 3091: 7-26 % of the "
    "work dissipated per cycle; the upper end is taken, which is the conservative side for exit speed")
#: Largest diameter [mm] for which the paper neglects hysteresis (Assumption 13); its catalogue curves
#: carry none, so the loading curve stands for the launch there.
HYSTERESIS_NEGLIGIBLE_MAX_DIAMETER_MM = 18.0


def data_quality(sources: Mapping[str, Any]) -> tuple[str, str]:
    """``(quality, why)`` of an entry from its sources (``sources["loading"]["status"]``)."""
    loading = sources.get("loading") if isinstance(sources, Mapping) else None
    status = loading.get("status") if isinstance(loading, Mapping) else getattr(loading, "status", None)
    if status not in _QUALITY_OF_STATUS:
        raise ValueError(f"the loading curve's source status {status!r} is unknown: use one of "
                         f"{', '.join(_QUALITY_OF_STATUS)}")
    source = loading.get("source") if isinstance(loading, Mapping) else getattr(loading, "source", "")
    return _QUALITY_OF_STATUS[status], f"{_WHY[status]} ({source})" if source else _WHY[status]


def force_band(quality: str | None) -> tuple[float, float] | None:
    """Factors (low, high) bracketing the real force [-] for an estimated cord, else None."""
    return ESTIMATE_FORCE_BAND if quality == "estimated" else None


def hysteresis_assumed(diameter_mm: float | None, has_unloading: bool) -> bool:
    """True when a launch check must assume the typical hysteresis loss: no unloading branch, and not a
    diameter the paper lets neglect it (unknown diameters are assumed to need it)."""
    if has_unloading:
        return False
    return diameter_mm is None or diameter_mm > HYSTERESIS_NEGLIGIBLE_MAX_DIAMETER_MM
