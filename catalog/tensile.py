"""Catalogue entries from tensile tests: cycles, branches, monotone fits, hysteresis, temperature coefficient.

A tensile test of one cord specimen is a table of force [N] against strain
[-] (or extension [m] over a gauge length [m]), usually several load/unload
cycles. :func:`read_samples` checks the table and infers what it leaves out
(each sample's direction from the sign of the extension rate, the cycle
count from the unload → load turns); :func:`fit_test` drops the first
(Mullins) cycle, pools the rest and fits the loading and the unloading branch
each as a monotone cubic through a few knots (the catalogue's own curve
form, so the entry evaluates exactly what was fitted), and reports the fit
residuals, the cycle-to-cycle scatter and the hysteresis loss.
:func:`temperature_coefficient` fits the relative change of force per kelvin
from fits of one cord at two or more temperatures; :func:`cord_entry` writes
the catalogue entry (status ``measured``).

Bad data raise :class:`TensileDataError` naming the row (1-based, as a
spreadsheet counts data rows) and the column.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import least_squares, lsq_linear

from catalog.curves import ForceCurve
from catalog.schema import CordSpec

__all__ = [
    "COLUMNS",
    "MIN_POINTS_PER_BRANCH",
    "TensileDataError",
    "TensileSamples",
    "BranchFit",
    "TestFit",
    "TemperatureFit",
    "read_samples",
    "read_csv",
    "fit_test",
    "temperature_coefficient",
    "cord_entry",
]

#: Columns a test file may have (a header names them): one of strain / extension_mm, then force_n.
COLUMNS = ("strain", "extension_mm", "force_n", "cycle", "direction")
DIRECTIONS = ("load", "unload")
#: Fewest samples of one branch (over the cycles used) inside the common strain range.
MIN_POINTS_PER_BRANCH = 12
#: Knots of the fitted curves (break points of the monotone cubic) [-].
DEFAULT_KNOTS = 9
#: Plausible largest strain of a shock-cord test [-]: outside it the units or the gauge length are wrong.
PLAUSIBLE_MAX_STRAIN = (0.05, 3.0)
#: The working window an entry gets, clipped to the tested range (the paper's 20-80 %).
WINDOW = (0.20, 0.80)


class TensileDataError(ValueError):
    """A test table that cannot be fitted.

    Attributes
    ----------
    column : str or None
        The column (or request field) at fault.
    row : int or None
        1-based data row (the header not counted), None when the whole column is at fault.
    """

    def __init__(self, message: str, *, column: str | None = None, row: int | None = None):
        self.column = column
        self.row = row
        where = f"row {row}, " if row is not None else ""
        super().__init__(f"{where}column {column}: {message}" if column else message)
        self.reason = message


@dataclass(frozen=True)
class TensileSamples:
    """A checked test: one entry per sample, in test order.

    ``cycle`` counts from 1; ``loading`` is True on the loading branch.
    ``inferred`` names what was inferred rather than read (``cycle``, ``direction``).
    """

    strain: np.ndarray
    force_n: np.ndarray
    cycle: np.ndarray
    loading: np.ndarray
    inferred: tuple[str, ...] = ()

    @property
    def cycles(self) -> list[int]:
        return sorted({int(c) for c in self.cycle})


def _finite(value: Any, column: str, row: int) -> float:
    if isinstance(value, bool):
        raise TensileDataError(f"{value!r} is not a number", column=column, row=row)
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise TensileDataError(f"{value!r} is not a number", column=column, row=row) from None
    if not math.isfinite(x):
        raise TensileDataError(f"{value!r} is not a finite number (NaN or infinite): remove the row or fix "
                               "the reading", column=column, row=row)
    return x


def read_samples(rows: Sequence[Mapping[str, Any]], *, gauge_length_m: float,
                 extension_key: str = "extension_m", extension_to_m: float = 1.0) -> TensileSamples:
    """Check a test's rows and infer what they leave out.

    Parameters
    ----------
    rows : sequence of mapping
        Each with ``strain`` [-] or ``extension_key`` [extension unit], ``force_n`` [N], and
        optionally ``cycle`` (integer >= 1) and ``direction`` (``load`` / ``unload``). Every row
        must name the same keys.
    gauge_length_m : float
        Un-stretched length of the specimen between the grips [m].
    extension_key, extension_to_m : str, float
        The extension column's name and its unit in metres (``extension_mm``: 0.001).

    Raises
    ------
    TensileDataError
        Unknown or missing column, a value that is not a finite number, a negative force,
        extension going back within one direction, too few points, a strain range that
        disagrees with the gauge length.
    """
    if not (isinstance(gauge_length_m, (int, float)) and math.isfinite(gauge_length_m) and gauge_length_m > 0):
        raise TensileDataError(f"{gauge_length_m!r} is not a positive length in m", column="gauge_length_m")
    allowed = ("strain", extension_key, "force_n", "cycle", "direction")
    if not rows:
        raise TensileDataError(f"the test has no samples: give at least {2 * MIN_POINTS_PER_BRANCH}",
                               column="force_n")
    keys = set(rows[0])
    for key in sorted(keys):
        if key not in allowed:
            raise TensileDataError(f"unknown column {key!r}: the columns are {', '.join(allowed)}", column=key)
    if "force_n" not in keys:
        raise TensileDataError("is missing: give the force of the specimen in N", column="force_n")
    if ("strain" in keys) == (extension_key in keys):
        raise TensileDataError(f"give exactly one of strain [-] or {extension_key} (with the gauge length)",
                               column="strain" if "strain" in keys else extension_key)
    x_key = "strain" if "strain" in keys else extension_key
    n = len(rows)
    x = np.empty(n)
    force = np.empty(n)
    cycles = np.zeros(n, dtype=int)
    directions: list[str | None] = [None] * n
    for i, row in enumerate(rows):
        number = i + 1
        if set(row) != keys:
            odd = sorted(set(row) ^ keys)
            raise TensileDataError(f"this row's fields differ from the first row's ({', '.join(odd)})",
                                   column=odd[0], row=number)
        x[i] = _finite(row[x_key], x_key, number)
        force[i] = _finite(row["force_n"], "force_n", number)
        if force[i] < 0:
            raise TensileDataError(f"{force[i]:g} N is negative: a cord only pulls; check the sign of the load "
                                   "cell and its zero", column="force_n", row=number)
        if x[i] < 0:
            raise TensileDataError(f"{x[i]:g} is negative: strain and extension start at 0 at the gauge length",
                                   column=x_key, row=number)
        if "cycle" in keys:
            c = row["cycle"]
            if isinstance(c, bool) or not isinstance(c, (int, float, str)):
                raise TensileDataError(f"{c!r} is not a cycle number (1, 2, ...)", column="cycle", row=number)
            try:
                value = float(c)
            except ValueError:
                raise TensileDataError(f"{c!r} is not a cycle number (1, 2, ...)", column="cycle",
                                       row=number) from None
            if not (math.isfinite(value) and value >= 1 and value == int(value)):
                raise TensileDataError(f"{c!r} is not a cycle number (1, 2, ...)", column="cycle", row=number)
            cycles[i] = int(value)
        if "direction" in keys:
            d = row["direction"]
            if d not in DIRECTIONS:
                raise TensileDataError(f"{d!r} is not a direction: use load or unload", column="direction",
                                       row=number)
            directions[i] = d
    if not force.max() > 0:
        raise TensileDataError("every force is zero: check that the load cell's column is force_n in N",
                               column="force_n")
    strain = x if x_key == "strain" else x * extension_to_m / gauge_length_m
    top = float(strain.max())
    lo_ok, hi_ok = PLAUSIBLE_MAX_STRAIN
    if not lo_ok <= top <= hi_ok:
        if x_key == "strain":
            hint = "give strain as a fraction (0.8 for 80 %), not in percent" if top > hi_ok else \
                "strain is elongation / gauge length (0.8 for 80 %)"
            raise TensileDataError(f"largest strain {top:g} is outside the plausible {lo_ok:g} … {hi_ok:g}: {hint}",
                                   column="strain")
        unit = "mm" if extension_key == "extension_mm" else "m"
        raise TensileDataError(
            f"largest extension {x.max():g} {unit} over the gauge length {gauge_length_m:g} m is a strain of "
            f"{top:.4g}, outside the plausible {lo_ok:g} … {hi_ok:g}: the units ({unit}) or the gauge length "
            "are wrong", column=extension_key)

    inferred = []
    if "direction" in keys:
        loading = np.array([d == "load" for d in directions])
    else:
        loading = _infer_directions(strain)
        inferred.append("direction")
    if "cycle" in keys:
        cycle = cycles
    else:
        cycle = _infer_cycles(loading)
        inferred.append("cycle")
    _check_monotone(strain, cycle, loading, x_key)
    return TensileSamples(strain, force, cycle, loading, tuple(inferred))


def _infer_directions(strain: np.ndarray) -> np.ndarray:
    """Loading where the extension rises, unloading where it falls; a pause keeps the previous direction."""
    step = np.sign(np.diff(strain))
    nonzero = step[step != 0]
    current = nonzero[0] if len(nonzero) else 1.0
    loading = np.empty(len(strain), dtype=bool)
    loading[0] = current > 0
    for i, s in enumerate(step, start=1):
        if s != 0:
            current = s
        loading[i] = current > 0
    return loading


def _infer_cycles(loading: np.ndarray) -> np.ndarray:
    """A new cycle starts at each turn from unloading to loading."""
    turns = np.concatenate([[0], (loading[1:] & ~loading[:-1]).astype(int)])
    return 1 + np.cumsum(turns)


def _check_monotone(strain: np.ndarray, cycle: np.ndarray, loading: np.ndarray, column: str) -> None:
    for c in np.unique(cycle):
        for is_loading in (True, False):
            idx = np.flatnonzero((cycle == c) & (loading == is_loading))
            if len(idx) < 2:
                continue
            step = np.diff(strain[idx])
            bad = np.flatnonzero(step < 0) if is_loading else np.flatnonzero(step > 0)
            if len(bad):
                k = idx[bad[0] + 1]
                word = "falls" if is_loading else "rises"
                raise TensileDataError(
                    f"the extension {word} from {strain[idx[bad[0]]]:.6g} to {strain[k]:.6g} (strain) within "
                    f"{'loading' if is_loading else 'unloading'} of cycle {int(c)}: within one direction the "
                    "extension must not turn back; check the cycle and direction columns (or leave them out to "
                    "infer them)", column=column, row=int(k) + 1)


def read_csv(text: str, *, gauge_length_m: float) -> TensileSamples:
    """Read a test rig's CSV: a header naming the columns (:data:`COLUMNS`), one sample a row.

    Numbers use a decimal point; ``extension_mm`` is in millimetres over ``gauge_length_m`` [m].
    """
    try:
        table = list(csv.reader(io.StringIO(text.lstrip("\ufeff"))))
    except csv.Error as exc:
        raise TensileDataError(f"is not a CSV table: {exc}", column="file") from None
    if not table:
        raise TensileDataError("the file is empty: the first line names the columns "
                               f"({', '.join(COLUMNS)})", column="file")
    header = [h.strip() for h in table[0]]
    reader = iter(table[1:])
    for name in header:
        if name not in COLUMNS:
            raise TensileDataError(f"unknown column {name!r} in the header: the columns are "
                                   f"{', '.join(COLUMNS)}", column=name or "(empty)")
    if len(set(header)) != len(header):
        raise TensileDataError("a column is named twice in the header", column=header[0])
    rows: list[dict[str, Any]] = []
    for number, values in enumerate(reader, start=1):
        if not any(v.strip() for v in values):
            continue
        if len(values) != len(header):
            raise TensileDataError(f"has {len(values)} values for {len(header)} columns", column=header[0],
                                   row=number)
        row: dict[str, Any] = {}
        for name, value in zip(header, values):
            value = value.strip()
            row[name] = value if name == "direction" else _csv_number(value, name, number)
        rows.append(row)
    return read_samples(rows, gauge_length_m=gauge_length_m, extension_key="extension_mm", extension_to_m=1e-3)


def _csv_number(text: str, column: str, row: int) -> float:
    try:
        return float(text)
    except ValueError:
        raise TensileDataError(f"{text!r} is not a number", column=column, row=row) from None


# --------------------------------------------------------------------------
# Fitting
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class BranchFit:
    """One fitted branch: the monotone cubic through ``knot_strain``/``knot_force_n`` and its residual."""

    curve: ForceCurve
    knot_strain: tuple[float, ...]
    knot_force_n: tuple[float, ...]
    rms_n: float
    points: int


@dataclass(frozen=True)
class TestFit:
    """What a test gives: both branches over the common strain range, scatter and hysteresis.

    ``cycle_scatter_n`` is the RMS over the knots of the cycle-to-cycle standard deviation of
    each cycle's own fit, the larger of the two branches [N]; None with one cycle.
    ``hysteresis_loss`` is (loading work − unloading work) / loading work over the range [-].
    """

    __test__ = False  # not a pytest class

    loading: BranchFit
    unloading: BranchFit
    cycles_used: tuple[int, ...]
    cycles_in_test: int
    strain_range: tuple[float, float]
    hysteresis_loss: float
    cycle_scatter_n: float | None
    inferred: tuple[str, ...] = ()
    notes: tuple[str, ...] = field(default=())

    def summary(self) -> dict[str, Any]:
        """The figures the API answers as ``fit``."""
        return {"cycles_used": list(self.cycles_used), "loading_rms_n": self.loading.rms_n,
                "unloading_rms_n": self.unloading.rms_n, "hysteresis_loss": self.hysteresis_loss,
                "cycle_scatter_n": self.cycle_scatter_n, "cycles_in_test": self.cycles_in_test,
                "strain_range": list(self.strain_range), "inferred": list(self.inferred),
                "notes": list(self.notes)}


def _hat_matrix(eps: np.ndarray, knots: np.ndarray) -> np.ndarray:
    """Values at ``eps`` of a piecewise-linear curve, as a linear map of (f0, increments)."""
    n = len(knots)
    hats = np.empty((len(eps), n))
    for k in range(n):
        e = np.zeros(n)
        e[k] = 1.0
        hats[:, k] = np.interp(eps, knots, e)
    # f_k = f0 + Σ_{j<k} Δ_j  →  column of Δ_j is the sum of the hats right of j.
    cumulative = np.cumsum(hats[:, ::-1], axis=1)[:, ::-1]
    return np.column_stack([cumulative[:, 0], cumulative[:, 1:]])


def _fit_branch(eps: np.ndarray, force: np.ndarray, knots: np.ndarray) -> np.ndarray:
    """Knot forces of the least-squares monotone cubic through ``knots`` [N], strictly rising."""
    scale = max(float(np.max(force)), 1.0)
    min_step = 1e-6 * scale
    A = _hat_matrix(eps, knots)
    lower = np.concatenate([[0.0], np.full(len(knots) - 1, min_step)])
    first = lsq_linear(A, force, bounds=(lower, np.inf), method="bvls")

    def residual(params: np.ndarray) -> np.ndarray:
        values = np.cumsum(params)
        return ForceCurve.from_points(knots, values).force_n(eps) - force

    x0 = np.maximum(first.x, lower + 1e-12 * scale)
    refined = least_squares(residual, x0, bounds=(lower, np.inf), x_scale=np.full(len(x0), scale / len(x0)),
                            xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=200)
    best = refined.x if refined.cost <= 0.5 * float(np.sum((A @ first.x - force) ** 2)) else x0
    return np.cumsum(best)


def _branch(eps: np.ndarray, force: np.ndarray, knots: np.ndarray) -> BranchFit:
    values = _fit_branch(eps, force, knots)
    curve = ForceCurve.from_points(knots, values)
    rms = float(np.sqrt(np.mean((curve.force_n(eps) - force) ** 2)))
    return BranchFit(curve, tuple(float(k) for k in knots), tuple(float(v) for v in values), rms, len(eps))


def fit_test(samples: TensileSamples, *, discard_first_cycle: bool = True, knots: int = DEFAULT_KNOTS) -> TestFit:
    """Fit both branches of a test (see the module docstring).

    Parameters
    ----------
    samples : TensileSamples
    discard_first_cycle : bool
        Leave out cycle 1 (the Mullins cycle: a new specimen's first stretch is stiffer than every later one).
    knots : int
        Break points of each fitted curve, evenly spread over the strain range every used cycle covers.

    Raises
    ------
    TensileDataError
        Nothing left to fit: one cycle only with the first discarded, a branch missing, too few
        points, or no strain range common to the cycles.
    """
    cycles = samples.cycles
    used = [c for c in cycles if not (discard_first_cycle and c == cycles[0])]
    if not used:
        raise TensileDataError("the test has one cycle only and the first (Mullins) cycle is discarded: test "
                               "at least two cycles, or set discard_first_cycle to false", column="cycle")
    notes = []
    last = used[-1]
    if len(used) > 1 and min(len(_branch_indices(samples, last, b)) for b in (True, False)) < 2:
        used = used[:-1]                    # the test stopped inside its last cycle
        notes.append(f"cycle {last} was not completed (no loading and unloading branch both): left out")
    ranges = []
    for c in used:
        for is_loading in (True, False):
            idx = _branch_indices(samples, c, is_loading)
            if len(idx) < 2:
                word = "loading" if is_loading else "unloading"
                raise TensileDataError(f"cycle {c} has no {word} branch (fewer than two samples): every cycle "
                                       "used needs both", column="direction")
            ranges.append((samples.strain[idx].min(), samples.strain[idx].max()))
    lo = float(max(r[0] for r in ranges))
    hi = float(min(r[1] for r in ranges))
    if not hi > lo + 1e-6:
        raise TensileDataError(f"the cycles used share no strain range (common range [{lo:.4g}, {hi:.4g}]): "
                               "stretch every cycle over the same span", column="strain")
    grid = np.linspace(lo, hi, knots)

    def pooled(is_loading: bool, only: list[int]) -> tuple[np.ndarray, np.ndarray]:
        idx = np.concatenate([_branch_indices(samples, c, is_loading) for c in only])
        eps = samples.strain[idx]
        keep = (eps >= lo) & (eps <= hi)
        return eps[keep], samples.force_n[idx][keep]

    fits = {}
    for is_loading in (True, False):
        eps, force = pooled(is_loading, used)
        if len(eps) < max(MIN_POINTS_PER_BRANCH, knots + 2):
            word = "loading" if is_loading else "unloading"
            raise TensileDataError(f"the {word} branch has {len(eps)} points in the common strain range "
                                   f"[{lo:.4g}, {hi:.4g}] of the cycles used: give at least "
                                   f"{max(MIN_POINTS_PER_BRANCH, knots + 2)}", column="force_n")
        fits[is_loading] = _branch(eps, force, grid)
    loading, unloading = fits[True], fits[False]
    unloading, lowered = _below_loading(loading, unloading, grid)
    if lowered > 0:
        notes.append(f"the fitted unloading branch touched the loading branch near the turning point; it was "
                     f"lowered by up to {lowered:.3g} N there to stay below it")

    scatter = None
    if len(used) >= 2:
        spreads = []
        for is_loading in (True, False):
            per_cycle = []
            for c in used:
                eps, force = pooled(is_loading, [c])
                if len(eps) < knots + 2:
                    per_cycle = []
                    break
                per_cycle.append(_fit_branch(eps, force, grid))
            if per_cycle:
                spreads.append(float(np.sqrt(np.mean(np.std(np.array(per_cycle), axis=0, ddof=1) ** 2))))
        scatter = max(spreads) if spreads else None

    work_load = loading.curve.work_per_unit_length_n(lo, hi)
    work_unload = unloading.curve.work_per_unit_length_n(lo, hi)
    return TestFit(loading, unloading, tuple(used), len(cycles), (lo, hi), (work_load - work_unload) / work_load,
                   scatter, samples.inferred, tuple(notes))


def _branch_indices(samples: TensileSamples, cycle: int, is_loading: bool) -> np.ndarray:
    """The samples of one branch of one cycle, with the turning point that starts it (which the rate's
    sign gives to the branch before)."""
    idx = np.flatnonzero((samples.cycle == cycle) & (samples.loading == is_loading))
    if len(idx) and idx[0] > 0 and samples.loading[idx[0] - 1] != is_loading:
        idx = np.concatenate([[idx[0] - 1], idx])
    return idx


def _below_loading(loading: BranchFit, unloading: BranchFit, grid: np.ndarray) -> tuple[BranchFit, float]:
    """Lower the unloading branch where noise lifted it over the loading one (the catalogue refuses that).

    Both branches meet at the turning point, so noise alone can put the fitted unloading curve a
    little above. First each knot is capped at the loading knot's force; if the cubics still cross
    between knots, the branch is scaled down by the least factor that clears the crossing.
    Returns the branch and the largest lowering of a knot [N].
    """
    original = np.array(unloading.knot_force_n)
    cap = np.array(loading.knot_force_n)
    values = np.minimum(original, cap)
    fine = np.linspace(grid[0], grid[-1], 2001)
    f_load = loading.curve.force_n(fine)
    for _ in range(5):
        excess = ForceCurve.from_points(grid, values).force_n(fine) - f_load
        if np.max(excess - 1e-10 * np.maximum(1.0, f_load)) <= 0:
            break
        worst = int(np.argmax(excess))
        f_unload = f_load[worst] + excess[worst]
        values = np.minimum(values * (f_load[worst] / f_unload) * (1 - 1e-9), cap)
    else:
        raise TensileDataError("the fitted unloading branch lies above the loading branch: check that the "
                               "direction column is not swapped", column="direction")
    lowered = float(np.max(original - values))
    if lowered <= 0:
        return unloading, 0.0
    curve = ForceCurve.from_points(grid, values)
    rms = unloading.rms_n  # the residual of the unconstrained fit; the change is reported with it
    return BranchFit(curve, unloading.knot_strain, tuple(float(v) for v in values), rms, unloading.points), lowered


# --------------------------------------------------------------------------
# Temperature
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class TemperatureFit:
    """``F(T) = F(T_ref) · (1 + coefficient · (T − T_ref))`` fitted to tests at several temperatures.

    ``force_ratios`` are each test's loading work over the reference test's (same strain range);
    ``standard_error_per_k`` and ``rms_residual`` are None with two temperatures (an exact fit).
    """

    coefficient_per_k: float
    reference_temperature_c: float
    temperatures_c: tuple[float, ...]
    force_ratios: tuple[float, ...]
    standard_error_per_k: float | None
    rms_residual: float | None

    def note(self) -> str:
        pairs = ", ".join(f"{t:g} °C: {r:.4f}" for t, r in zip(self.temperatures_c, self.force_ratios))
        extra = "" if self.standard_error_per_k is None else \
            f"; standard error {self.standard_error_per_k:.2g} per K, rms residual {self.rms_residual:.2g}"
        return (f"least-squares line through the loading-work ratios to the {self.reference_temperature_c:g} °C "
                f"test ({pairs}){extra}")


def temperature_coefficient(tests: Sequence[tuple[float, ForceCurve]]) -> TemperatureFit:
    """Relative force change per kelvin [1/K] from (temperature [°C], loading curve) pairs.

    The first pair is the reference: each curve's loading work over the strain range all share,
    divided by the reference's, is fitted by ``a + b·(T − T_ref)``; the coefficient is ``b / a``.

    Raises
    ------
    TensileDataError
        Fewer than two distinct temperatures, or no common strain range.
    """
    temperatures = [float(t) for t, _ in tests]
    if len({round(t, 6) for t in temperatures}) < 2:
        raise TensileDataError("a temperature coefficient needs tests at two or more temperatures",
                               column="temperature_c")
    lo = max(c.strain_min for _, c in tests)
    hi = min(c.strain_max for _, c in tests)
    if not hi > lo:
        raise TensileDataError("the tests share no strain range", column="strain")
    t_ref, reference = tests[0]
    base = reference.work_per_unit_length_n(lo, hi)
    ratios = np.array([c.work_per_unit_length_n(lo, hi) / base for _, c in tests])
    dt = np.array(temperatures) - t_ref
    design = np.column_stack([np.ones_like(dt), dt])
    (a, b), *_ = np.linalg.lstsq(design, ratios, rcond=None)
    residual = ratios - design @ np.array([a, b])
    error = rms = None
    if len(tests) > 2:
        dof = len(tests) - 2
        sigma2 = float(residual @ residual) / dof
        cov = sigma2 * np.linalg.inv(design.T @ design)
        # Error of b/a by first-order propagation.
        grad = np.array([-b / a**2, 1.0 / a])
        error = float(np.sqrt(grad @ cov @ grad))
        rms = float(np.sqrt(np.mean(residual**2)))
    return TemperatureFit(float(b / a), float(t_ref), tuple(temperatures), tuple(float(r) for r in ratios),
                          error, rms)


# --------------------------------------------------------------------------
# The catalogue entry
# --------------------------------------------------------------------------
def cord_entry(*, cord_id: str, name: str, diameter_mm: float, fit: TestFit, temperature_c: float,
               source: str, manufacturer: str = "", mass_kg: float | None = None, length_m: float | None = None,
               temperature: TemperatureFit | None = None, temperature_source: str = "") -> CordSpec:
    """The catalogue entry of a tested cord: both fitted branches, status ``measured``.

    Parameters
    ----------
    source : str
        Names the test (the service gives its id and date); every measured figure cites it.
    mass_kg, length_m : float, optional
        The specimen's mass [kg] and length [m]: together they give the mass per metre.
    temperature : TemperatureFit, optional
        With tests at two or more temperatures: the coefficient (the curves stay those of
        ``fit``, at ``temperature_c``, which must be the fit's reference temperature).

    Raises
    ------
    TensileDataError
        The tested range misses the working window; a mass without a length (or the reverse).
    catalog.schema.CordSpecError
        The entry breaks a catalogue rule (an id that is not a slug, say).
    """
    lo, hi = fit.strain_range
    window_lo, window_hi = max(WINDOW[0], lo), min(WINDOW[1], hi)
    if not window_hi > window_lo + 1e-9:
        raise TensileDataError(f"the cycles used cover strain {lo:.3g} … {hi:.3g}, which misses the working "
                               f"window {WINDOW[0]:g} … {WINDOW[1]:g}: stretch the specimen over it", column="strain")
    if (mass_kg is None) != (length_m is None):
        raise TensileDataError("give the specimen's mass and its length together (they give the mass per "
                               "metre), or neither", column="mass_kg" if mass_kg is None else "length_m")
    fitted = (f"monotone cubic through {len(fit.loading.knot_strain)} knots, least-squares fit to cycles "
              f"{', '.join(map(str, fit.cycles_used))} of {fit.cycles_in_test}")
    measured = {"status": "measured", "source": source}
    sources: dict[str, dict[str, str]] = {
        "diameter_mm": {"status": "user-supplied", "source": f"stated with {source}"},
        "loading": {**measured, "note": f"{fitted}; rms residual {fit.loading.rms_n:.3g} N"},
        "unloading": {**measured, "note": f"{fitted}; rms residual {fit.unloading.rms_n:.3g} N"},
        "reference_temperature_c": {**measured, "note": "temperature of the test the curves were fitted to"},
    }
    data: dict[str, Any] = {
        "id": cord_id, "name": name, "manufacturer": manufacturer, "diameter_mm": diameter_mm,
        "loading": {"kind": "points", "strain": list(fit.loading.knot_strain),
                    "force_n": list(fit.loading.knot_force_n)},
        "unloading": {"kind": "points", "strain": list(fit.unloading.knot_strain),
                      "force_n": list(fit.unloading.knot_force_n)},
        "reference_temperature_c": temperature_c,
    }
    for key, value, default in (("min_elongation", window_lo, WINDOW[0]), ("max_elongation", window_hi, WINDOW[1])):
        if value != default:
            data[key] = value
            sources[key] = {"status": "derived", "source": "the paper's 20-80 % working window",
                            "note": f"clipped to the tested strain range {lo:.4g} … {hi:.4g}"}
    if mass_kg is not None and length_m is not None:
        data["mass_kg_per_m"] = mass_kg / length_m
        sources["mass_kg_per_m"] = {"status": "measured", "source": f"specimen weighed with {source}",
                                    "note": f"{mass_kg:g} kg / {length_m:g} m"}
    if temperature is not None:
        data["temperature_coefficient_per_k"] = temperature.coefficient_per_k
        sources["temperature_coefficient_per_k"] = {"status": "measured",
                                                    "source": temperature_source or source,
                                                    "note": temperature.note()}
    data["sources"] = sources
    notes = [f"Fitted to a tensile test ({source}): hysteresis loss {100 * fit.hysteresis_loss:.1f} %, "
             f"cycle-to-cycle scatter "
             + (f"{fit.cycle_scatter_n:.3g} N" if fit.cycle_scatter_n is not None else "not known (one cycle)")
             + f", over strain {lo:.4g} … {hi:.4g}."]
    notes.extend(fit.notes)
    data["notes"] = notes
    return CordSpec.from_dict(data, origin=source)
