"""The edges of a cord set's (b, d) plane on which the sizing NLP's vertices lie.

A least-energy or lightest set usually sizes to a vertex of the NLP: besides
the rail end and the peak, two more of its conditions hold with equality, the
exit speed or one of four lines of the plane of cord length ``b`` [m] and
roller setting ``d`` [m] (:mod:`solver.geometry`: ``ε0 = (P0 + 2d − b)/b``,
``εL = ε0 − L/b``):

- ``start_elongation``: ``ε0 = hi``, so ``(1 + hi)·b − 2·d = P0``;
- ``end_elongation``: ``εL = lo``, so ``(1 + lo)·b − 2·d = P0 − L``;
- ``roller_travel``: ``d = d_max``; ``roller_home``: ``d = 0``.

Along one line ``d`` is affine in ``b``; two lines meet in one point. The
search (:meth:`solver.sizing.search.SizingRun.vertex_start`) solves the rail
end there and offers the point to the NLP's first-order certificate, which
accepts it only when it is a strict local optimum of the NLP.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Relative tolerance of the plane's arithmetic (a point on a line meets it to rounding).
PLANE_RTOL = 1e-12


@dataclass(frozen=True)
class Edge:
    """The line ``length_coefficient·b + roller_coefficient·d = right_side`` [m], and the side that is inside.

    ``inside`` is +1 when the admissible settings have ``length_coefficient·b + roller_coefficient·d ≥
    right_side``, −1 when they have ``≤``.
    """

    name: str
    length_coefficient: float
    roller_coefficient: float
    right_side: float
    inside: int

    def roller_at(self, cord_length_m):
        """The roller setting [m] on this line at ``cord_length_m`` [m] (every line here has a roller term)."""
        return (self.right_side - self.length_coefficient * cord_length_m) / self.roller_coefficient

    @property
    def roller_per_length(self) -> float:
        """``dd/db`` along the line [-]."""
        return -self.length_coefficient / self.roller_coefficient

    def margin(self, cord_length_m: float, roller_m: float) -> float:
        """How far (b, d) is inside this edge [m]; negative outside."""
        return self.inside * (self.length_coefficient * cord_length_m + self.roller_coefficient * roller_m
                              - self.right_side)


def edges(window: tuple[float, float], stroke_m: float, cord_path_m: float, roller_travel_m: float) -> dict[str, Edge]:
    """The four lines of the plane for the elongation ``window`` (lo, hi) [-] and the rail [m], by name."""
    lo, hi = window
    return {
        "start_elongation": Edge("start_elongation", 1.0 + hi, -2.0, cord_path_m, +1),
        "end_elongation": Edge("end_elongation", 1.0 + lo, -2.0, cord_path_m - stroke_m, -1),
        "roller_travel": Edge("roller_travel", 0.0, 1.0, roller_travel_m, -1),
        "roller_home": Edge("roller_home", 0.0, 1.0, 0.0, +1),
    }


def lengths_along(edge: Edge, plane: dict[str, Edge], length_range_m: tuple[float, float]) -> tuple[float, float] | None:
    """The cord lengths [m] of the admissible part of ``edge`` (inside every other edge and ``length_range_m``),
    or None when it has none."""
    lo, hi = length_range_m
    scale = max(abs(lo), abs(hi), 1.0)
    d0, slope = edge.roller_at(0.0), edge.roller_per_length
    for other in plane.values():
        if other.name == edge.name:
            continue
        # The other edge's margin along this one: alpha + beta·b >= 0.
        beta = other.inside * (other.length_coefficient + other.roller_coefficient * slope)
        alpha = other.inside * (other.roller_coefficient * d0 - other.right_side)
        if abs(beta) <= PLANE_RTOL:
            if alpha < -PLANE_RTOL * scale:
                return None
        elif beta > 0:
            lo = max(lo, -alpha / beta)
        else:
            hi = min(hi, -alpha / beta)
    return (lo, hi) if lo <= hi else None


def meeting_point(first: Edge, second: Edge, plane: dict[str, Edge],
                  length_range_m: tuple[float, float]) -> tuple[float, float] | None:
    """(b, d) [m] where two edges meet, if that point is admissible; None otherwise (or when they are parallel).

    A roller edge fixes ``d`` exactly (its bound, not a rounded one), and the other edge then gives ``b``.
    """
    if first.length_coefficient == 0.0 and second.length_coefficient == 0.0:
        return None
    if first.length_coefficient == 0.0 or second.length_coefficient == 0.0:
        roller_edge, other = (first, second) if first.length_coefficient == 0.0 else (second, first)
        d = roller_edge.right_side / roller_edge.roller_coefficient
        b = (other.right_side - other.roller_coefficient * d) / other.length_coefficient
    else:
        matrix = np.array([[first.length_coefficient, first.roller_coefficient],
                           [second.length_coefficient, second.roller_coefficient]])
        if abs(np.linalg.det(matrix)) <= PLANE_RTOL * np.max(np.abs(matrix)) ** 2:
            return None
        b, d = (float(v) for v in np.linalg.solve(matrix, [first.right_side, second.right_side]))
    lo, hi = length_range_m
    scale = max(abs(b), 1.0)
    if not lo - PLANE_RTOL * scale <= b <= hi + PLANE_RTOL * scale:
        return None
    if any(edge.margin(b, d) < -PLANE_RTOL * scale for edge in plane.values()):
        return None
    return min(max(b, lo), hi), d
