"""Force–strain curve of one cord, evaluated numerically and symbolically.

A curve is a piecewise cubic in strain ``ε`` [-] giving the force of one cord
[N]. Linear curves are one segment; tabulated points are joined by the
monotone piecewise-cubic Hermite interpolant (PCHIP, Fritsch–Carlson slopes
with the three-point end rule, as in SciPy's ``PchipInterpolator``), which is
C¹ and never overshoots the data: smooth enough for IPOPT, monotone wherever
the data are.

One definition, two evaluators: the break points and the polynomial
coefficients are the curve. :meth:`ForceCurve.force_n` evaluates them with
numpy and refuses strains outside the data; :func:`piecewise_cubic_symbolic`
evaluates the same coefficients in CasADi (continued linearly beyond the data
so an optimiser may probe there; the constraints keep solutions inside).
"""

from __future__ import annotations

import bisect
import hashlib
from dataclasses import dataclass

import casadi as ca
import numpy as np

from catalog.bounded_cache import BoundedCache

#: Strains within this distance of the data range count as inside it [-].
RANGE_TOLERANCE = 1e-9


class CurveRangeError(ValueError):
    """A curve was asked for a force outside the strain range of its data."""

    def __init__(self, strain: float, strain_min: float, strain_max: float):
        self.strain = float(strain)
        self.strain_min = float(strain_min)
        self.strain_max = float(strain_max)
        side = "below" if strain < strain_min else "above"
        gap = (strain_min - strain) if strain < strain_min else (strain - strain_max)
        super().__init__(
            f"strain {strain:.4f} is {side} the curve's data range "
            f"[{strain_min:.4f}, {strain_max:.4f}] by {gap:.4f}; the curve is not "
            "extrapolated: change the cord length or roller setting, or supply data there"
        )


def pchip_slopes(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Node slopes [N per unit strain] of the monotone cubic Hermite interpolant.

    Interior: weighted harmonic mean of the neighbouring secants (zero where
    they change sign). Ends: the shape-preserving three-point formula.
    """
    h = np.diff(x)
    delta = np.diff(y) / h
    if len(x) == 2:
        return np.array([delta[0], delta[0]])
    slopes = np.zeros_like(y)
    for k in range(1, len(x) - 1):
        if delta[k - 1] * delta[k] <= 0.0:
            slopes[k] = 0.0
        else:
            w1 = 2.0 * h[k] + h[k - 1]
            w2 = h[k] + 2.0 * h[k - 1]
            slopes[k] = (w1 + w2) / (w1 / delta[k - 1] + w2 / delta[k])
    slopes[0] = _end_slope(h[0], h[1], delta[0], delta[1])
    slopes[-1] = _end_slope(h[-1], h[-2], delta[-1], delta[-2])
    return slopes


def _end_slope(h0: float, h1: float, d0: float, d1: float) -> float:
    slope = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1)
    if np.sign(slope) != np.sign(d0):
        return 0.0
    if np.sign(d0) != np.sign(d1) and abs(slope) > abs(3.0 * d0):
        return 3.0 * d0
    return slope


@dataclass(frozen=True, eq=False)
class ForceCurve:
    """Force of one cord [N] against strain [-], as a piecewise cubic.

    ``breakpoints`` has K+1 increasing strains; ``coefficients`` has shape
    (K, 4): on segment k, ``F = c0 + c1·h + c2·h² + c3·h³`` with
    ``h = ε − breakpoints[k]``.
    """

    breakpoints: np.ndarray
    coefficients: np.ndarray

    def __post_init__(self) -> None:
        bp = np.asarray(self.breakpoints, dtype=float)
        cf = np.asarray(self.coefficients, dtype=float).reshape(-1, 4)
        if bp.ndim != 1 or len(bp) != len(cf) + 1 or len(cf) < 1:
            raise ValueError("a curve needs K+1 break points for K cubic segments (K >= 1)")
        if np.any(np.diff(bp) <= 0):
            raise ValueError("curve break points must be strictly increasing")
        object.__setattr__(self, "breakpoints", bp)
        object.__setattr__(self, "coefficients", cf)
        widths = np.diff(bp)
        full = cf[:, 0] * widths + cf[:, 1] * widths**2 / 2 + cf[:, 2] * widths**3 / 3 + cf[:, 3] * widths**4 / 4
        # Derived once: ∫F dε up to each break point, and plain lists for the scalar fast path.
        object.__setattr__(self, "_cumulative", np.concatenate([[0.0], np.cumsum(full)]))
        # The antiderivative's own coefficients, column by column for Horner's rule.
        object.__setattr__(self, "_integral_columns", tuple(np.ascontiguousarray(cf[:, j] / (j + 1)) for j in range(4)))
        object.__setattr__(self, "_columns", tuple(np.ascontiguousarray(cf[:, j]) for j in range(4)))
        object.__setattr__(self, "_bp_list", bp.tolist())
        object.__setattr__(self, "_cf_list", cf.tolist())

    def __eq__(self, other) -> bool:
        return (isinstance(other, ForceCurve) and np.array_equal(self.breakpoints, other.breakpoints)
                and np.array_equal(self.coefficients, other.coefficients))

    def __reduce__(self):
        # The two tables alone, not the derived ones (a fifth of the bytes, a tenth of the time): every job a
        # solver worker receives carries its catalogue's curves, and the worker rebuilds each curve only once.
        return _curve_from_tables, (self.breakpoints.tobytes(), self.coefficients.tobytes())

    def __hash__(self) -> int:
        return hash((self.breakpoints.tobytes(), self.coefficients.tobytes()))

    # -- construction -----------------------------------------------------
    @classmethod
    def linear(cls, force_at_zero_n: float, force_per_unit_strain_n: float,
               strain_min: float = 0.0, strain_max: float = 1.0) -> "ForceCurve":
        """``F = force_at_zero_n + force_per_unit_strain_n · ε`` on [strain_min, strain_max]."""
        f_lo = force_at_zero_n + force_per_unit_strain_n * strain_min
        return cls(np.array([strain_min, strain_max]),
                   np.array([[f_lo, force_per_unit_strain_n, 0.0, 0.0]]))

    @classmethod
    def from_points(cls, strain, force_n) -> "ForceCurve":
        """Monotone cubic (PCHIP) through tabulated points (strain [-], force [N])."""
        x = np.asarray(strain, dtype=float)
        y = np.asarray(force_n, dtype=float)
        if x.ndim != 1 or x.shape != y.shape or len(x) < 2:
            raise ValueError("a tabulated curve needs at least two (strain, force) points of equal count")
        if np.any(np.diff(x) <= 0):
            raise ValueError("strain points must be strictly increasing")
        m = pchip_slopes(x, y)
        h = np.diff(x)
        delta = np.diff(y) / h
        c2 = (3.0 * delta - 2.0 * m[:-1] - m[1:]) / h
        c3 = (m[:-1] + m[1:] - 2.0 * delta) / h**2
        return cls(x, np.column_stack([y[:-1], m[:-1], c2, c3]))

    # -- properties ---------------------------------------------------------
    @property
    def segment_count(self) -> int:
        return len(self.coefficients)

    @property
    def strain_min(self) -> float:
        return float(self.breakpoints[0])

    @property
    def strain_max(self) -> float:
        return float(self.breakpoints[-1])

    def end_slopes(self) -> tuple[float, float]:
        """dF/dε [N] at the first and last break point (used to continue the curve)."""
        c_first = self.coefficients[0]
        c_last = self.coefficients[-1]
        h = self.breakpoints[-1] - self.breakpoints[-2]
        return float(c_first[1]), float(c_last[1] + 2 * c_last[2] * h + 3 * c_last[3] * h**2)

    def scaled(self, factor: float) -> "ForceCurve":
        """The same curve with every force multiplied by ``factor`` (temperature, ageing)."""
        if not factor > 0:
            raise ValueError(f"force scale factor must be positive, got {factor}")
        if factor == 1.0:      # the curve is immutable: itself, without deriving its tables again
            return self
        return ForceCurve(self.breakpoints, self.coefficients * factor)

    def contains(self, strain: float) -> bool:
        return self.strain_min - RANGE_TOLERANCE <= strain <= self.strain_max + RANGE_TOLERANCE

    def check_range(self, strain: float) -> None:
        """Raise :class:`CurveRangeError` unless ``strain`` lies within the data."""
        if not self.contains(strain):
            raise CurveRangeError(strain, self.strain_min, self.strain_max)

    # -- numeric evaluation -------------------------------------------------
    def _segments(self, eps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        k = np.clip(np.searchsorted(self.breakpoints, eps, side="right") - 1, 0, self.segment_count - 1)
        return k, eps - self.breakpoints[k]

    def _checked_segments(self, strain) -> tuple[np.ndarray, np.ndarray]:
        """Segment index and offset of each strain; raises if any lies outside the data."""
        eps = np.asarray(strain, dtype=float)
        lo, hi = float(eps.min()), float(eps.max())
        self.check_range(lo)
        self.check_range(hi)
        # Inside the data only rounding can leave the range: searchsorted's clip covers it.
        return self._segments(eps)

    def _scalar_segment(self, strain: float) -> tuple[list[float], float, int]:
        self.check_range(strain)
        bp = self._bp_list
        x = min(max(strain, bp[0]), bp[-1])
        k = min(max(bisect.bisect_right(bp, x) - 1, 0), len(bp) - 2)
        return self._cf_list[k], x - bp[k], k

    def force_n(self, strain):
        """Force of one cord [N] at ``strain`` [-]; raises outside the data."""
        if isinstance(strain, (float, int)):
            c, h, _ = self._scalar_segment(float(strain))
            return c[0] + h * (c[1] + h * (c[2] + h * c[3]))
        k, h = self._checked_segments(strain)
        c0, c1, c2, c3 = (column[k] for column in self._columns)
        f = c0 + h * (c1 + h * (c2 + h * c3))
        return float(f) if np.ndim(strain) == 0 else f

    def stiffness_n(self, strain):
        """dF/dε of one cord [N per unit strain]; raises outside the data."""
        eps = np.asarray(strain, dtype=float)
        self.check_range(float(np.min(eps)))
        self.check_range(float(np.max(eps)))
        k, h = self._segments(np.clip(eps, self.strain_min, self.strain_max))
        c = self.coefficients[k]
        d = c[..., 1] + h * (2 * c[..., 2] + 3 * h * c[..., 3])
        return float(d) if np.ndim(strain) == 0 else d

    def antiderivative_n(self, strain):
        """∫ F dε [N] from the first break point to ``strain``; raises outside the data."""
        if isinstance(strain, (float, int)):
            c, h, k = self._scalar_segment(float(strain))
            return float(self._cumulative[k]) + h * (c[0] + h * (c[1] / 2 + h * (c[2] / 3 + h * c[3] / 4)))
        k, h = self._checked_segments(strain)
        a0, a1, a2, a3 = (column[k] for column in self._integral_columns)
        out = self._cumulative[k] + h * (a0 + h * (a1 + h * (a2 + h * a3)))
        return float(out) if np.ndim(strain) == 0 else out

    def work_per_unit_length_n(self, strain_low: float, strain_high: float) -> float:
        """∫ F dε [N] between two strains; times the un-stretched length [m] gives joules."""
        return float(self.antiderivative_n(strain_high) - self.antiderivative_n(strain_low))

    def is_increasing(self, samples: int = 64) -> bool:
        """True where the force rises with strain across the whole data range."""
        eps = np.linspace(self.strain_min, self.strain_max, samples * self.segment_count + 1)
        return bool(np.all(self.stiffness_n(eps) > 0.0))

    # -- symbolic evaluation -------------------------------------------------
    def parameter_vector(self, segment_slots: int) -> np.ndarray:
        """Flat numeric vector for :func:`piecewise_cubic_symbolic` with ``segment_slots`` segments.

        Unused slots repeat the last segment's continuation beyond the data, so
        a curve with fewer segments fits an NLP built for more.
        """
        if segment_slots < self.segment_count:
            raise ValueError(f"curve has {self.segment_count} segments, slots for {segment_slots}")
        bp = list(self.breakpoints)
        cf = [list(row) for row in self.coefficients]
        slope_lo, slope_hi = self.end_slopes()
        f_hi = float(self.force_n(self.strain_max))
        while len(cf) < segment_slots:
            # A zero-width padding segment would divide nothing but must keep
            # break points ordered: place it just past the end with the linear
            # continuation, identical to what follows it.
            bp.append(bp[-1] + 1e-6)
            cf.append([f_hi + slope_hi * (bp[-2] - self.strain_max), slope_hi, 0.0, 0.0])
        return np.concatenate([np.asarray(bp), np.asarray(cf).ravel(), [slope_lo, slope_hi]])


#: Curves rebuilt from pickles in this process, by their tables' bytes (the least recently received dropped first).
UNPICKLED_CURVES_KEPT = 256
_unpickled: BoundedCache[tuple[bytes, bytes], ForceCurve] = BoundedCache(UNPICKLED_CURVES_KEPT)


def _curve_from_tables(breakpoints: bytes, coefficients: bytes) -> ForceCurve:
    """The curve of these tables (float64 bytes): the one already rebuilt from the same bytes where there is one.
    A curve is immutable, so sharing it is sharing a value."""
    key = (breakpoints, coefficients)
    curve = _unpickled.get(key)
    if curve is None:
        curve = ForceCurve(np.frombuffer(breakpoints, dtype=np.float64).copy(),
                           np.frombuffer(coefficients, dtype=np.float64).reshape(-1, 4).copy())
        _unpickled.put(key, curve)
    return curve


def curve_parameter_count(segment_slots: int) -> int:
    """Length of :meth:`ForceCurve.parameter_vector` for ``segment_slots`` segments."""
    return (segment_slots + 1) + 4 * segment_slots + 2


def _unpack(parameters, K: int):
    """Break points, per-segment coefficients and end slopes of a parameter vector."""
    bp = [parameters[i] for i in range(K + 1)]
    coef = [[parameters[K + 1 + 4 * k + j] for j in range(4)] for k in range(K)]
    return bp, coef, parameters[K + 1 + 4 * K], parameters[K + 2 + 4 * K]


def _end_value(bp, coef, K: int):
    """Value of the last segment's cubic at the last break point."""
    hK = bp[K] - bp[K - 1]
    cK = coef[K - 1]
    return cK[0] + hK * (cK[1] + hK * (cK[2] + hK * cK[3]))


def piecewise_cubic_symbolic(strain, parameters, segment_slots: int):
    """CasADi expression of the curve whose :meth:`~ForceCurve.parameter_vector` is ``parameters``.

    Inside the data it equals :meth:`ForceCurve.force_n`; beyond it the curve
    is continued linearly with its end slopes (C¹), so an optimiser's trial
    points stay finite and monotone.
    """
    K = segment_slots
    bp, coef, slope_lo, slope_hi = _unpack(parameters, K)

    def cubic(k):
        h = strain - bp[k]
        c = coef[k]
        return c[0] + h * (c[1] + h * (c[2] + h * c[3]))

    # Beyond the last break point: linear continuation from the last segment's end value.
    f_end = _end_value(bp, coef, K)
    value = f_end + slope_hi * (strain - bp[K])
    for k in range(K - 1, -1, -1):
        value = ca.if_else(strain < bp[k + 1], cubic(k), value)
    below = coef[0][0] + slope_lo * (strain - bp[0])
    return ca.if_else(strain < bp[0], below, value)


def piecewise_cubic_antiderivative_symbolic(strain, parameters, segment_slots: int):
    """CasADi expression of ∫ F dε [N] from the first break point to ``strain``.

    The exact antiderivative of :func:`piecewise_cubic_symbolic` (including its
    linear continuations), so a stored energy can be an NLP objective.
    """
    K = segment_slots
    bp, coef, slope_lo, slope_hi = _unpack(parameters, K)

    def partial(k, h):
        c = coef[k]
        return h * (c[0] + h * (c[1] / 2 + h * (c[2] / 3 + h * c[3] / 4)))

    cumulative = [0]
    for k in range(K):
        cumulative.append(cumulative[-1] + partial(k, bp[k + 1] - bp[k]))
    f_end = _end_value(bp, coef, K)
    beyond = strain - bp[K]
    value = cumulative[K] + beyond * (f_end + 0.5 * slope_hi * beyond)
    for k in range(K - 1, -1, -1):
        value = ca.if_else(strain < bp[k + 1], cumulative[k] + partial(k, strain - bp[k]), value)
    below = strain - bp[0]
    return ca.if_else(strain < bp[0], below * (coef[0][0] + 0.5 * slope_lo * below), value)


# -- segment slots ----------------------------------------------------------------------------------------
#: Segment counts the CasADi functions and NLPs are built for. A curve runs in the smallest slot that
#: holds its segments (the unused ones are padded beyond the data, see :meth:`ForceCurve.parameter_vector`),
#: so at most this many structures exist per kind of function, whatever the cords. 1: a line; 2: the
#: built-in entries (three points); 8: a tensile test's own fit (nine knots,
#: :data:`catalog.tensile.DEFAULT_KNOTS`). The solver's functions for slot 8 cost 1.6–1.8 times those for
#: slot 2 (build time and memory: the simulator's sensitivities 80 MB against 49 MB) and those for slot 16
#: 1.5–2 times those for slot 8 again (121 MB, 11 s to build the simulator's RK4 function): a larger top
#: slot costs every worker that much more for a fit error already small on a cord's smooth curve.
SEGMENT_SLOTS = (1, 2, 4, 8)
#: The most segments a curve may have; a curve with more is fitted onto this many by :func:`fit_to_slots`.
MAX_SEGMENTS = SEGMENT_SLOTS[-1]
#: Samples per original segment on which a fit's error is measured (besides the original points).
FIT_ERROR_SAMPLES_PER_SEGMENT = 16
#: Fits remembered by the curves' content: a catalogue is read on every request, its cords rebuilt.
FIT_CACHE_SIZE = 512
_fit_cache: BoundedCache[tuple, tuple[dict, tuple]] = BoundedCache(FIT_CACHE_SIZE)


def segment_slot(segment_count: int) -> int:
    """The smallest of :data:`SEGMENT_SLOTS` that holds ``segment_count`` curve segments.

    Raises ValueError above :data:`MAX_SEGMENTS`: fit the curve first (:func:`fit_to_slots`).
    """
    for slot in SEGMENT_SLOTS:
        if segment_count <= slot:
            return slot
    raise ValueError(f"a curve of {segment_count} segments is more than the {MAX_SEGMENTS} the solver is built "
                     "for: fit it onto fewer with catalog.curves.fit_to_slots (a Cord does so itself)")


@dataclass(frozen=True)
class CurveFit:
    """How a curve with many points was fitted onto at most :data:`MAX_SEGMENTS` segments.

    The fitted curve is the monotone cubic (PCHIP) through ``segments + 1`` of the
    original points, the ends included, so it passes through those points exactly,
    keeps the data range and is monotone where the data are. The error is measured
    against the original curve (the PCHIP through every point) at every original
    point and :data:`FIT_ERROR_SAMPLES_PER_SEGMENT` strains inside each original segment.
    """

    branch: str                      # ``loading`` or ``unloading``
    original_points: int
    segments: int
    max_force_error_n: float         # largest |F_fit − F_original| of one cord [N]
    strain_at_max_error: float       # where it occurs [-]
    max_relative_error: float        # max_force_error_n / the largest force of the original curve [-]

    def text(self) -> str:
        return (f"the {self.branch} curve's {self.original_points} points are fitted onto {self.segments} cubic "
                f"segments (the monotone cubic through {self.segments + 1} of them), so that the solver's "
                f"functions stay small; the fit differs from the curve through every point by at most "
                f"{self.max_force_error_n:.3g} N per cord ({100 * self.max_relative_error:.3g} % of its largest "
                f"force) at strain {self.strain_at_max_error:.4g}")


def _error_grid(curve: ForceCurve) -> np.ndarray:
    """The original points and :data:`FIT_ERROR_SAMPLES_PER_SEGMENT` strains inside each segment [-]."""
    bp = curve.breakpoints
    fractions = np.arange(1, FIT_ERROR_SAMPLES_PER_SEGMENT + 1) / (FIT_ERROR_SAMPLES_PER_SEGMENT + 1)
    inner = (bp[:-1, None] + np.diff(bp)[:, None] * fractions[None, :]).ravel()
    return np.sort(np.concatenate([bp, inner]))


def _greedy_knots(curves: list[ForceCurve], max_segments: int) -> np.ndarray:
    """Indices of the original points to keep: the ends, then each time the point worst fitted.

    ``curves`` share their break points; a point's misfit is the largest over the curves,
    relative to each curve's largest force, so two branches keep one set of strains.
    """
    x = curves[0].breakpoints
    values = [c.force_n(x) for c in curves]
    scales = [max(float(np.max(np.abs(v))), 1e-300) for v in values]
    keep = np.zeros(len(x), dtype=bool)
    keep[[0, -1]] = True
    while int(keep.sum()) - 1 < max_segments:
        misfit = np.zeros(len(x))
        for v, scale in zip(values, scales):
            fitted = ForceCurve.from_points(x[keep], v[keep]).force_n(x)
            misfit = np.maximum(misfit, np.abs(fitted - v) / scale)
        misfit[keep] = -1.0
        worst = int(np.argmax(misfit))
        if misfit[worst] <= 0.0:
            break   # every remaining point already lies on the fit
        keep[worst] = True
    return np.flatnonzero(keep)


def fit_error(original: ForceCurve, fitted: ForceCurve) -> tuple[float, float, float]:
    """``(max |ΔF| [N], strain there [-], relative to the original's largest force [-])`` of a fit."""
    grid = _error_grid(original)
    reference = original.force_n(grid)
    error = np.abs(fitted.force_n(grid) - reference)
    worst = int(np.argmax(error))
    return float(error[worst]), float(grid[worst]), float(error[worst] / max(float(np.max(np.abs(reference))), 1e-300))


def fit_to_slots(curves: dict[str, ForceCurve], max_segments: int = MAX_SEGMENTS
                 ) -> tuple[dict[str, ForceCurve], tuple[CurveFit, ...]]:
    """The curves fitted onto at most ``max_segments`` segments each, and how well each fits.

    ``curves`` maps a branch name to its curve; curves of ``max_segments`` or fewer
    segments come back unchanged (their points exactly, no :class:`CurveFit`).
    Branches with the same break points keep one set of strains.
    """
    if max_segments < 1 or max_segments > MAX_SEGMENTS:
        raise ValueError(f"max_segments must lie in 1 … {MAX_SEGMENTS}, got {max_segments}")
    if all(c is None or c.segment_count <= max_segments for c in curves.values()):
        return dict(curves), ()
    key = (max_segments, tuple((name, _digest(c)) for name, c in curves.items()))
    known = _fit_cache.get(key)
    if known is None:
        known = _fit(curves, max_segments)
        _fit_cache.put(key, known)
    return dict(known[0]), known[1]


def _digest(curve: ForceCurve | None) -> bytes | None:
    if curve is None:
        return None
    return hashlib.blake2b(curve.breakpoints.tobytes() + curve.coefficients.tobytes(), digest_size=16).digest()


def _fit(curves: dict[str, ForceCurve], max_segments: int) -> tuple[dict[str, ForceCurve], tuple[CurveFit, ...]]:
    out = dict(curves)
    fits = []
    long = {name: c for name, c in curves.items() if c is not None and c.segment_count > max_segments}
    groups: list[list[str]] = []
    for name, curve in long.items():
        for group in groups:
            if np.array_equal(long[group[0]].breakpoints, curve.breakpoints):
                group.append(name)
                break
        else:
            groups.append([name])
    for group in groups:
        members = [long[name] for name in group]
        knots = _greedy_knots(members, max_segments)
        for name, curve in zip(group, members):
            x = curve.breakpoints
            fitted = ForceCurve.from_points(x[knots], curve.force_n(x)[knots])
            error_n, at, relative = fit_error(curve, fitted)
            out[name] = fitted
            fits.append(CurveFit(name, len(x), fitted.segment_count, error_n, at, relative))
    return out, tuple(fits)
