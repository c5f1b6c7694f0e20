"""The rail's geometry: cord strains, the roller settings a window allows, the admissible cord lengths.

With the rear roller set ``d`` back from home (physics brief, section 1), a
cord of un-stretched length ``b`` on a path ``P0`` (locked start, roller at
home) over a stroke ``L`` has the elongations

    ε0 = (P0 + 2d − b)/b  at release,      εL = ε0 − L/b  at the rail end,

so an elongation window ``[lo, hi]`` and a roller travel ``d_max`` allow

    max(0, ((1 + lo)·b + L − P0)/2)  ≤  d  ≤  min(d_max, ((1 + hi)·b − P0)/2)

and the length must satisfy ``b ≥ L/(hi − lo)`` and
``P0/(1 + hi) ≤ b ≤ (P0 + 2·d_max − L)/(1 + lo)``.

Every function takes floats or numpy arrays (broadcast) [m] and [-]. The
force model's own symbolic strain is :func:`solver.forces.strain_at`, the
same formula at any travel.
"""

from __future__ import annotations

import numpy as np


def start_strain(cord_length_m, roller_m, cord_path_m):
    """``ε0 = (P0 + 2d − b)/b`` [-]: the strain at release."""
    return (cord_path_m + 2 * roller_m - cord_length_m) / cord_length_m


def end_strain(cord_length_m, roller_m, cord_path_m, stroke_m):
    """``εL = ε0 − L/b`` [-]: the strain at the rail end."""
    return start_strain(cord_length_m, roller_m, cord_path_m) - stroke_m / cord_length_m


def roller_floor_m(cord_length_m, window_lo, stroke_m, cord_path_m):
    """The roller setting at which the end strain is the window's floor ``lo`` [m] (may be < 0)."""
    return ((1 + window_lo) * cord_length_m + stroke_m - cord_path_m) / 2


def roller_ceiling_m(cord_length_m, window_hi, cord_path_m):
    """The roller setting at which the start strain is the window's top ``hi`` [m] (may be < 0)."""
    return ((1 + window_hi) * cord_length_m - cord_path_m) / 2


def length_at_start_strain_m(strain, roller_m, cord_path_m):
    """The cord length whose start strain is ``strain`` at roller setting ``d`` [m]."""
    return (cord_path_m + 2 * roller_m) / (1 + strain)


def length_at_end_strain_m(strain, roller_m, cord_path_m, stroke_m):
    """The cord length whose end strain is ``strain`` at roller setting ``d`` [m]."""
    return (cord_path_m + 2 * roller_m - stroke_m) / (1 + strain)


def window_length_m(window: tuple[float, float], stroke_m: float) -> float:
    """``L/(hi − lo)`` [m]: the shortest cord whose stroke fits inside the window."""
    lo, hi = window
    return stroke_m / (hi - lo)


def shortest_length_m(window: tuple[float, float], stroke_m: float, cord_path_m: float) -> float:
    """The shortest admissible cord: it fits the window's width and starts at most at ``hi`` [m]."""
    return max(window_length_m(window, stroke_m), length_at_start_strain_m(window[1], 0.0, cord_path_m))


def longest_length_m(window: tuple[float, float], stroke_m: float, cord_path_m: float,
                     roller_travel_m: float) -> float:
    """``(P0 + 2·d_max − L)/(1 + lo)`` [m]: the longest cord that still ends the stroke at ``lo``."""
    return length_at_end_strain_m(window[0], roller_travel_m, cord_path_m, stroke_m)


def start_strain_ceiling(cord_lengths_m, window_hi, cord_path_m, roller_travel_m):
    """The highest start strain each length can have: the window's top or the roller's travel [-]."""
    return np.minimum(window_hi, start_strain(cord_lengths_m, roller_travel_m, cord_path_m))


def strongest_setting(window: tuple[float, float], length_range_m: tuple[float, float],
                      cord_path_length_m: float, roller_travel_m: float) -> tuple[float, float]:
    """(cord length [m], roller displacement [m]) that stretches the cords most at every point of the stroke.

    For a given length the strain rises with the roller setting, so the
    roller goes back until it reaches its travel or the start strain reaches
    the window's ceiling ``hi``; along that edge the strain falls with the
    length where the travel binds and rises with it where the ceiling binds,
    so the best length is where the two meet, ``(P0 + 2·d_max)/(1 + hi)``,
    kept inside the length range.
    """
    hi = window[1]
    b_lo, b_hi = length_range_m
    P0, dmax = cord_path_length_m, roller_travel_m
    meet = length_at_start_strain_m(hi, dmax, P0)
    b = min(max(meet, b_lo), b_hi)
    # From the meeting point on, the travel binds: the roller is at it exactly. Computed from the ceiling there,
    # rounding left it a hair short, and the sizing's edge start (which needs the roller at its travel) gave up.
    d = dmax if b >= meet else min(dmax, max(roller_ceiling_m(b, hi, P0), 0.0))
    return b, d
