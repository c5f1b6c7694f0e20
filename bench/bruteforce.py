"""Independent brute-force reference for catapult sizing (used by the sizing test and the latency bench).

Nothing here imports ``solver`` or ``catalog``: the physics is restated from
the brief (sections 1, 2 and 6) with numpy and scipy only.

Force model (positive = launch direction), for ``n`` cords of un-stretched
length ``b`` with the rear roller displaced by ``d``::

    ε(s)  = (P0 + 2·d − s − b) / b
    m_eff · a = n·k·F1(ε(s)) + T(v) − m·g·sin α − μ·max(m·g·cos α − ½ρv²S·Cz, 0) − ½ρv²S·Cx
    T(v)  = T0·(1 − v/vs) (or constant T0),   m_eff = m + n·b·μc/3 with the cord mass, else m

At release the cords are at rest, so the first acceleration is the net force
over ``m`` alone; the peak acceleration is at least that.

where ``F1`` is scipy's ``PchipInterpolator`` through the tabulated points (or
a straight line) and ``k`` is the force scale (temperature × derating).

Integration: classical RK4 in the travel ``s`` (not in time) on the kinetic
energy per unit mass ``u = v²/2``, for which ``du/ds = a(s, v = √(2u))``. All
configurations of a batch share the ``s`` grid, the cord force depends on
``s`` only (so it is tabulated once per batch at the nodes and midpoints) and
the loop does only the few speed-dependent terms: a batch of a thousand
configurations costs about as much as one.

Search (brief section 6): every cord × count × length (a grid, zoomed around
the best point of each cord × count, or the fixed length) × roller setting.
For a fixed cord, count and length the exit speed rises with the roller
displacement (more preload pulls harder at every point of the stroke) and so
do the peak acceleration and the stored energy, so the gentlest (and the
least energetic) admissible roller setting is the smallest one that reaches
the required speed: it is found by a bracketed Illinois (regula falsi)
iteration, vectorised over the whole batch. The reference is deliberately a
little conservative: it asks ``(1 + TIGHTEN)`` times the required speed and
``(1 − TIGHTEN)`` times the acceleration limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import PPoly, PchipInterpolator
from scipy.optimize import brentq

#: The project's g [m/s²] (brief section 3: "say which g you use").
G_M_S2 = 9.81
#: Fraction of the cords' mass that moves with the cradle (brief section 2).
CORD_MASS_SHARE = 1.0 / 3.0
#: Relative safety the reference keeps from the speed and acceleration limits [-].
TIGHTEN = 5e-5
#: RK4 steps (in travel) of the search; verification uses VERIFY_STEPS.
SEARCH_STEPS = 160
VERIFY_STEPS = 4000

OBJECTIVES = ("min_peak_acceleration", "min_cord_count", "min_stored_energy", "min_cord_mass")


# -- inputs ------------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class CurveData:
    """Force of one cord [N] against strain [-]: PCHIP through points, or the straight line through two."""

    strain: tuple[float, ...]
    force_n: tuple[float, ...]
    linear: bool = False

    def table(self) -> tuple[np.ndarray, np.ndarray]:
        """Break points (K+1,) and ascending-power coefficients (K, 4) in ``h = ε − break point``."""
        x = np.asarray(self.strain, dtype=float)
        y = np.asarray(self.force_n, dtype=float)
        if self.linear:
            if len(x) != 2:
                raise ValueError("a linear curve is given by two points")
            slope = (y[1] - y[0]) / (x[1] - x[0])
            return x, np.array([[y[0], slope, 0.0, 0.0]])
        pp = PchipInterpolator(x, y, extrapolate=False)
        return np.asarray(pp.x, dtype=float), np.asarray(pp.c, dtype=float)[::-1].T.copy()


@dataclass(frozen=True)
class RefCord:
    """One cord type as the reference sees it. ``curve`` is the branch the launch runs on."""

    id: str
    curve: CurveData
    mass_kg_per_m: float | None = None
    min_elongation: float = 0.20
    max_elongation: float = 0.80
    strain_limit: float = 1.0
    rated_load_n: float | None = None
    force_scale: float = 1.0


@dataclass(frozen=True)
class RefRequest:
    """A sizing request in plain SI numbers."""

    mass_kg: float                      # UAV + cradle
    elevation_rad: float
    friction_coefficient: float
    stroke_m: float
    cord_path_length_m: float
    roller_travel_m: float
    required_speed_m_s: float
    max_acceleration_g: float
    cords: tuple[RefCord, ...]
    max_cords: int
    objective: str = "min_peak_acceleration"
    cord_length_m: float | None = None
    min_elongation: float = 0.20
    max_elongation: float = 0.80
    thrust_static_n: float = 0.0
    thrust_zero_speed_m_s: float | None = None
    air_density_kg_m3: float = 1.225
    wing_area_m2: float = 0.0
    drag_coefficient: float = 0.0
    lift_coefficient: float = 0.0
    include_cord_mass: bool = True


@dataclass
class CordModel:
    """A cord's curve as evaluable tables, its window and its rated-load strain."""

    cord: RefCord
    breakpoints: np.ndarray
    coefficients: np.ndarray
    window: tuple[float, float]
    start_strain_cap: float             # window top, lowered where the rated load is reached first
    antiderivative: PPoly

    def force_n(self, strain) -> np.ndarray:
        """Scaled force of one cord [N] (no range check: callers stay inside the data)."""
        eps = np.asarray(strain, dtype=float)
        k = np.clip(np.searchsorted(self.breakpoints, eps, side="right") - 1, 0, len(self.coefficients) - 1)
        h = eps - self.breakpoints[k]
        c = self.coefficients[k]
        return self.cord.force_scale * (c[..., 0] + h * (c[..., 1] + h * (c[..., 2] + h * c[..., 3])))

    def work_per_unit_length_n(self, strain_low, strain_high) -> np.ndarray:
        return self.cord.force_scale * (self.antiderivative(strain_high) - self.antiderivative(strain_low))


def cord_model(cord: RefCord, request: RefRequest) -> CordModel:
    bp, coef = cord.curve.table()
    # Window: the tighter of the request's and the cord's own, inside the curve's data and the absolute limit.
    lo = max(request.min_elongation, cord.min_elongation, float(bp[0]))
    hi = min(request.max_elongation, cord.max_elongation, float(bp[-1]), cord.strain_limit)
    ppoly = PPoly(coef[:, ::-1].T.copy(), bp, extrapolate=True).antiderivative()
    model = CordModel(cord, bp, coef, (lo, hi), hi, ppoly)
    if cord.rated_load_n is not None and hi > lo:
        # The force is largest at the start of the stroke (monotone curves): cap the start strain.
        f = lambda e: float(model.force_n(e)) - cord.rated_load_n  # noqa: E731
        if f(hi) > 0:
            model.start_strain_cap = brentq(f, float(bp[0]), hi, xtol=1e-14) if f(float(bp[0])) < 0 else -np.inf
    return model


# -- batched launch ----------------------------------------------------------------------------------------------
@dataclass
class Batch:
    """Configurations (cord, count, length) to be launched with per-row roller settings."""

    cord_index: np.ndarray
    count: np.ndarray
    length_m: np.ndarray
    # padded curve tables, per row
    inner_breaks: np.ndarray = field(repr=False, default=None)
    first_break: np.ndarray = field(repr=False, default=None)
    coefficients: np.ndarray = field(repr=False, default=None)
    segments: int = 1
    scale: np.ndarray = field(repr=False, default=None)
    cord_mass_kg_per_m: np.ndarray = field(repr=False, default=None)

    def __len__(self) -> int:
        return len(self.count)

    def take(self, idx) -> "Batch":
        return make_batch(self._models, self.cord_index[idx], self.count[idx], self.length_m[idx])


def make_batch(models: list[CordModel], cord_index, count, length_m) -> Batch:
    cord_index = np.asarray(cord_index, dtype=int)
    count = np.asarray(count, dtype=float)
    length_m = np.asarray(length_m, dtype=float)
    K = max(len(m.coefficients) for m in models)
    inner = np.full((len(models), max(K - 1, 1)), np.inf)
    first = np.zeros(len(models))
    coef = np.zeros((len(models), K, 4))
    for i, m in enumerate(models):
        k = len(m.coefficients)
        inner[i, : k - 1] = m.breakpoints[1:-1]
        first[i] = m.breakpoints[0]
        coef[i, :k] = m.coefficients
        coef[i, k:] = m.coefficients[-1]  # never selected: the padded break points are +inf
    batch = Batch(cord_index, count, length_m)
    batch._models = models
    batch.inner_breaks = inner[cord_index]
    batch.first_break = first[cord_index]
    batch.segments = K
    batch.coefficients = coef[cord_index]
    batch.scale = np.array([m.cord.force_scale for m in models])[cord_index]
    batch.cord_mass_kg_per_m = np.array([m.cord.mass_kg_per_m or 0.0 for m in models])[cord_index]
    return batch


def _breaks_of(batch: Batch, k: np.ndarray) -> np.ndarray:
    """Left break point of segment ``k`` for each row (k has shape (N, M))."""
    allb = np.concatenate([batch.first_break[:, None], batch.inner_breaks], axis=1)
    return np.take_along_axis(allb, k, axis=1)


def cord_force_per_cord_n(batch: Batch, strain: np.ndarray) -> np.ndarray:
    """Scaled force of one cord [N] at ``strain`` (shape (N, M)) for each row's cord."""
    k = np.sum(strain[:, :, None] >= batch.inner_breaks[:, None, :], axis=2)
    k = np.minimum(k, batch.segments - 1)
    h = strain - _breaks_of(batch, k)
    c = np.take_along_axis(batch.coefficients, k[:, :, None].repeat(4, axis=2), axis=1)
    f = c[..., 0] + h * (c[..., 1] + h * (c[..., 2] + h * c[..., 3]))
    return batch.scale[:, None] * f


@dataclass
class BatchLaunch:
    exit_speed_m_s: np.ndarray
    peak_acceleration_g: np.ndarray
    start_acceleration_g: np.ndarray
    started: np.ndarray          # net force at release > 0
    moving: np.ndarray           # started and v > 0 all along the stroke
    max_cord_force_n: np.ndarray  # per cord
    start_strain: np.ndarray
    end_strain: np.ndarray


def launch_batch(request: RefRequest, batch: Batch, roller_m: np.ndarray, n_steps: int = SEARCH_STEPS) -> BatchLaunch:
    """RK4 in travel on u = v²/2 for every row of ``batch`` with its roller displacement."""
    r = request
    d = np.asarray(roller_m, dtype=float)
    n, b = batch.count, batch.length_m
    L, P0 = r.stroke_m, r.cord_path_length_m
    h = L / n_steps
    s = np.linspace(0.0, L, 2 * n_steps + 1)                       # nodes and midpoints
    strain = (P0 + 2.0 * d[:, None] - s[None, :] - b[:, None]) / b[:, None]
    per_cord = cord_force_per_cord_n(batch, strain)
    m = r.mass_kg
    m_eff = m + (CORD_MASS_SHARE * n * b * batch.cord_mass_kg_per_m if r.include_cord_mass else 0.0 * n)
    weight = m * G_M_S2
    rho_s = r.air_density_kg_m3 * r.wing_area_m2                   # ½ρv²S = ρS·u
    slope = 0.0 if r.thrust_zero_speed_m_s is None else r.thrust_static_n / r.thrust_zero_speed_m_s
    A = (n[:, None] * per_cord + r.thrust_static_n - weight * math.sin(r.elevation_rad)) / m_eff[:, None]
    B = slope * math.sqrt(2.0) / m_eff                               # thrust loss: slope·√(2u)
    Nc = r.friction_coefficient * weight * math.cos(r.elevation_rad) / m_eff
    Lz = r.friction_coefficient * rho_s * r.lift_coefficient / m_eff
    Dx = rho_s * r.drag_coefficient / m_eff

    def accel(j: int, u: np.ndarray) -> np.ndarray:
        up = np.maximum(u, 0.0)
        return A[:, j] - B * np.sqrt(up) - np.maximum(Nc - Lz * up, 0.0) - Dx * up

    u = np.zeros(len(n))
    k1 = accel(0, u)
    a0 = k1.copy()
    peak = np.maximum(k1, a0 * m_eff / m)          # the release, over UAV + cradle alone
    u_min = np.full(len(n), np.inf)
    for i in range(n_steps):
        j = 2 * i
        k2 = accel(j + 1, u + 0.5 * h * k1)
        k3 = accel(j + 1, u + 0.5 * h * k2)
        k4 = accel(j + 2, u + h * k3)
        u = u + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        np.minimum(u_min, u, out=u_min)
        k1 = accel(j + 2, u)
        np.maximum(peak, k1, out=peak)
    started = a0 > 0.0
    moving = started & (u_min > 0.0)
    return BatchLaunch(
        exit_speed_m_s=np.sqrt(np.maximum(2.0 * u, 0.0)),
        peak_acceleration_g=peak / G_M_S2,
        start_acceleration_g=a0 / G_M_S2,
        started=started,
        moving=moving,
        max_cord_force_n=per_cord.max(axis=1),
        start_strain=strain[:, 0],
        end_strain=strain[:, -1],
    )


# -- one design, finely ------------------------------------------------------------------------------------------
@dataclass
class RefPerformance:
    cord_id: str
    count: int
    cord_length_m: float
    roller_displacement_m: float
    exit_speed_m_s: float
    peak_acceleration_g: float
    start_acceleration_g: float
    started: bool
    moving: bool
    start_elongation: float
    end_elongation: float
    max_cord_force_n: float
    stored_energy_j: float
    cord_mass_kg: float
    window: tuple[float, float]

    def objective(self, name: str) -> float:
        return {"min_peak_acceleration": self.peak_acceleration_g, "min_cord_count": float(self.count),
                "min_stored_energy": self.stored_energy_j, "min_cord_mass": self.cord_mass_kg}[name]

    def violations(self, request: RefRequest, rtol: float = 1e-4, strain_tol: float = 1e-6) -> list[str]:
        """Requirements this design breaks (brief section 6), with numbers."""
        r, out = request, []
        lo, hi = self.window
        cord = next(c for c in r.cords if c.id == self.cord_id)
        if not self.started:
            out.append(f"does not start (a(0+) = {self.start_acceleration_g:.4g} g)")
        elif not self.moving:
            out.append("stops on the rail")
        if self.exit_speed_m_s < r.required_speed_m_s * (1 - rtol):
            out.append(f"exit speed {self.exit_speed_m_s:.6g} < {r.required_speed_m_s:.6g} m/s")
        if self.peak_acceleration_g > r.max_acceleration_g * (1 + rtol):
            out.append(f"peak {self.peak_acceleration_g:.6g} > {r.max_acceleration_g:.6g} g")
        if self.end_elongation < lo - strain_tol:
            out.append(f"end elongation {self.end_elongation:.7f} < {lo:.7f}")
        if self.start_elongation > hi + strain_tol:
            out.append(f"start elongation {self.start_elongation:.7f} > {hi:.7f}")
        if not -1e-12 <= self.roller_displacement_m <= r.roller_travel_m + 1e-12:
            out.append(f"roller {self.roller_displacement_m:.6g} outside [0, {r.roller_travel_m:g}] m")
        if cord.rated_load_n is not None and self.max_cord_force_n > cord.rated_load_n * (1 + rtol):
            out.append(f"cord force {self.max_cord_force_n:.6g} > rated {cord.rated_load_n:.6g} N")
        if not 1 <= self.count <= r.max_cords:
            out.append(f"count {self.count} outside 1..{r.max_cords}")
        if r.cord_length_m is not None and abs(self.cord_length_m - r.cord_length_m) > 1e-9 * r.cord_length_m:
            out.append(f"cord length {self.cord_length_m} differs from the fixed {r.cord_length_m} m")
        return out


def evaluate(request: RefRequest, cord_id: str, count: int, cord_length_m: float, roller_m: float,
             n_steps: int = VERIFY_STEPS) -> RefPerformance:
    models = [cord_model(c, request) for c in request.cords]
    i = next(k for k, c in enumerate(request.cords) if c.id == cord_id)
    batch = make_batch(models, [i], [count], [cord_length_m])
    res = launch_batch(request, batch, np.array([roller_m]), n_steps)
    model = models[i]
    e0, eL = float(res.start_strain[0]), float(res.end_strain[0])
    stored = count * cord_length_m * float(model.work_per_unit_length_n(eL, e0))
    return RefPerformance(
        cord_id=cord_id, count=int(count), cord_length_m=float(cord_length_m), roller_displacement_m=float(roller_m),
        exit_speed_m_s=float(res.exit_speed_m_s[0]), peak_acceleration_g=float(res.peak_acceleration_g[0]),
        start_acceleration_g=float(res.start_acceleration_g[0]), started=bool(res.started[0]),
        moving=bool(res.moving[0]), start_elongation=e0, end_elongation=eL,
        max_cord_force_n=float(res.max_cord_force_n[0]), stored_energy_j=stored,
        cord_mass_kg=count * cord_length_m * (model.cord.mass_kg_per_m or 0.0), window=model.window,
    )


# -- the search ----------------------------------------------------------------------------------------------------
@dataclass
class RefDesign:
    cord_id: str
    count: int
    cord_length_m: float
    roller_displacement_m: float
    exit_speed_m_s: float
    peak_acceleration_g: float
    stored_energy_j: float
    cord_mass_kg: float
    objective_value: float


@dataclass
class RefOutcome:
    best: RefDesign | None
    configurations: int = 0      # (cord, count, length) rows whose roller setting was solved
    launches: int = 0            # single launches integrated (rows × iterations)


def _roller_bounds(model: CordModel, request: RefRequest, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Roller settings [m] that keep εL ≥ lo and ε0 ≤ hi (and the rated load) for lengths ``b``."""
    lo, _ = model.window
    L, P0 = request.stroke_m, request.cord_path_length_m
    d_lo = np.maximum(0.0, ((1.0 + lo) * b + L - P0) / 2.0)
    d_hi = np.minimum(request.roller_travel_m, ((1.0 + model.start_strain_cap) * b - P0) / 2.0)
    return d_lo, d_hi


def length_range(model: CordModel, request: RefRequest) -> tuple[float, float] | None:
    """Lengths [m] for which some roller setting keeps the stroke inside the window."""
    lo, hi = model.window[0], model.start_strain_cap
    if not hi > lo:
        return None
    L, P0, dmax = request.stroke_m, request.cord_path_length_m, request.roller_travel_m
    # From d_lo(b) <= d_hi(b): b >= L/(hi − lo), b >= P0/(1 + hi), b <= (P0 + 2·dmax − L)/(1 + lo).
    b_min = max(L / (hi - lo), P0 / (1.0 + hi))
    b_max = (P0 + 2.0 * dmax - L) / (1.0 + lo)
    return (b_min, b_max) if b_max >= b_min else None


def solve_rollers(request: RefRequest, batch: Batch, d_lo: np.ndarray, d_hi: np.ndarray, target_speed_m_s: float,
                  n_steps: int = SEARCH_STEPS, tol_m: float = 1e-7, max_iter: int = 60):
    """The smallest roller setting in [d_lo, d_hi] reaching the target speed, per row.

    Returns (roller, reached, launches at that roller, number of single launches integrated).
    """
    u_target = 0.5 * target_speed_m_s**2
    N = len(batch)
    count = 2 * N

    def g(res: BatchLaunch) -> np.ndarray:
        # Not moving counts as "far too slow" (the exit speed is then meaningless).
        return np.where(res.moving, 0.5 * res.exit_speed_m_s**2 - u_target, -u_target)

    res_hi = launch_batch(request, batch, d_hi, n_steps)
    res_lo = launch_batch(request, batch, d_lo, n_steps)
    g_hi, g_lo = g(res_hi), g(res_lo)
    reached = g_hi >= 0.0
    at_floor = g_lo >= 0.0
    a, fa = d_lo.copy(), g_lo.copy()                 # infeasible side
    c, fc = d_hi.copy(), g_hi.copy()                 # feasible side
    best = {k: getattr(res_hi, k).copy() for k in BatchLaunch.__dataclass_fields__}
    for k in best:
        best[k][at_floor] = getattr(res_lo, k)[at_floor]
    c[at_floor] = d_lo[at_floor]
    active = reached & ~at_floor
    side = np.zeros(N, dtype=int)                    # Illinois: which end was kept last
    real_a = res_lo.moving.copy()                    # fa is a true value (not the "not moving" stand-in)
    for _ in range(max_iter):
        idx = np.flatnonzero(active & ((c - a) > tol_m) & (fc > 1e-9 * u_target))
        if idx.size == 0:
            break
        fa_i, fc_i, a_i, c_i = fa[idx], fc[idx], a[idx], c[idx]
        x = np.where(real_a[idx], c_i - fc_i * (c_i - a_i) / (fc_i - fa_i), 0.5 * (a_i + c_i))
        # keep inside the bracket, away from its ends
        x = np.clip(x, a_i + 1e-3 * (c_i - a_i), c_i - 1e-3 * (c_i - a_i))
        sub = batch.take(idx)
        res = launch_batch(request, sub, x, n_steps)
        count += idx.size
        gx = g(res)
        ok = gx >= 0.0
        # feasible: replace the feasible end; Illinois halves the stale end's value
        fi, ii = idx[ok], idx[~ok]
        c[fi], fc[fi] = x[ok], gx[ok]
        for k in best:
            best[k][fi] = getattr(res, k)[ok]
        stale = fi[(side[fi] == 1) & real_a[fi]]
        fa[stale] *= 0.5
        side[fi] = 1
        a[ii], fa[ii] = x[~ok], gx[~ok]
        real_a[ii] = res.moving[~ok]
        stale = ii[side[ii] == -1]
        fc[stale] *= 0.5
        side[ii] = -1
    return c, reached, BatchLaunch(**best), count


def _score(objective: str, count, peak, energy, mass):
    if objective == "min_peak_acceleration":
        return peak
    if objective == "min_cord_count":
        return count * 1e6 + peak          # count first, then the peak
    if objective == "min_stored_energy":
        return energy
    if objective == "min_cord_mass":
        return mass
    raise ValueError(f"unknown objective {objective!r}")


def reference_optimum(request: RefRequest, n_lengths: int = 25, zoom_levels: int = 3, zoom_points: int = 9,
                      n_steps: int = SEARCH_STEPS) -> RefOutcome:
    """Best design for ``request.objective`` over every cord × count × length × roller setting."""
    r = request
    objective = r.objective
    models = [cord_model(c, r) for c in r.cords]
    outcome = RefOutcome(None)
    v_target = r.required_speed_m_s * (1.0 + TIGHTEN)
    a_limit = r.max_acceleration_g * (1.0 - TIGHTEN)
    usable = [i for i, m in enumerate(models)
              if not (objective == "min_cord_mass" and not m.cord.mass_kg_per_m)]
    ranges = {i: length_range(models[i], r) for i in usable}
    if r.cord_length_m is not None:
        ranges = {i: (r.cord_length_m, r.cord_length_m) for i, rg in ranges.items()
                  if rg is not None and rg[0] - 1e-12 <= r.cord_length_m <= rg[1] + 1e-12}
    ranges = {i: rg for i, rg in ranges.items() if rg is not None}
    counts = np.arange(1, r.max_cords + 1)

    # rows of the first level: every usable cord × count × length of its grid
    groups: dict[tuple[int, int], np.ndarray] = {}
    for i, (b0, b1) in ranges.items():
        lengths = np.array([b0]) if b1 - b0 <= 1e-12 else np.linspace(b0, b1, n_lengths)
        for n in counts:
            groups[(i, int(n))] = lengths
    best: RefDesign | None = None
    best_score = np.inf
    fixed = r.cord_length_m is not None
    for level in range(1 + (0 if fixed else zoom_levels)):
        if not groups:
            break
        keys = list(groups)
        ci = np.concatenate([np.full(len(groups[k]), k[0]) for k in keys])
        cn = np.concatenate([np.full(len(groups[k]), k[1]) for k in keys])
        cb = np.concatenate([groups[k] for k in keys])
        d_lo = np.empty_like(cb)
        d_hi = np.empty_like(cb)
        for i in set(ci.tolist()):
            sel = ci == i
            d_lo[sel], d_hi[sel] = _roller_bounds(models[i], r, cb[sel])
        d_hi = np.maximum(d_hi, d_lo)     # lengths at the range ends: rounding only
        batch = make_batch(models, ci, cn, cb)
        roller, reached, res, launches = solve_rollers(r, batch, d_lo, d_hi, v_target, n_steps)
        outcome.configurations += len(cb)
        outcome.launches += launches
        energy = np.empty_like(cb)
        for i in set(ci.tolist()):
            sel = ci == i
            energy[sel] = cn[sel] * cb[sel] * models[i].work_per_unit_length_n(res.end_strain[sel],
                                                                                res.start_strain[sel])
        mass = cn * cb * batch.cord_mass_kg_per_m
        feasible = reached & res.moving & (res.peak_acceleration_g <= a_limit)
        score = np.where(feasible, _score(objective, cn, res.peak_acceleration_g, energy, mass), np.inf)
        k = int(np.argmin(score))
        if score[k] < best_score:
            best_score = score[k]
            best = RefDesign(r.cords[ci[k]].id, int(cn[k]), float(cb[k]), float(roller[k]),
                             float(res.exit_speed_m_s[k]), float(res.peak_acceleration_g[k]), float(energy[k]),
                             float(mass[k]), float(_score(objective, 1, res.peak_acceleration_g[k], energy[k],
                                                          mass[k]) if objective != "min_cord_count" else cn[k]))
        # next level: zoom around each cord × count's best length
        new_groups = {}
        start = 0
        for key in keys:
            lengths = groups[key]
            sc = score[start: start + len(lengths)]
            start += len(lengths)
            if len(lengths) < 2 or not np.isfinite(sc).any():
                continue
            j = int(np.argmin(sc))
            b_left = lengths[max(j - 1, 0)]
            b_right = lengths[min(j + 1, len(lengths) - 1)]
            new_groups[key] = np.linspace(b_left, b_right, zoom_points)
        groups = new_groups
    outcome.best = best
    return outcome


def grid_optimum(request: RefRequest, n_lengths: int = 17, n_rollers: int = 17, n_steps: int = SEARCH_STEPS,
                 chunk_rows: int = 8192) -> RefOutcome:
    """Plain grid brute force: every cord × count × length (grid) × roller setting (grid), no root finding.

    The roller grid of each length spans the settings that keep the stroke in the window.
    """
    r = request
    objective = r.objective
    models = [cord_model(c, r) for c in r.cords]
    outcome = RefOutcome(None)
    v_target = r.required_speed_m_s * (1.0 + TIGHTEN)
    a_limit = r.max_acceleration_g * (1.0 - TIGHTEN)
    rows_c, rows_n, rows_b, rows_d = [], [], [], []
    for i, m in enumerate(models):
        if objective == "min_cord_mass" and not m.cord.mass_kg_per_m:
            continue
        rg = length_range(m, r)
        if rg is None:
            continue
        if r.cord_length_m is not None:
            if not rg[0] - 1e-12 <= r.cord_length_m <= rg[1] + 1e-12:
                continue
            lengths = np.array([r.cord_length_m])
        else:
            lengths = np.linspace(rg[0], rg[1], n_lengths)
        d_lo, d_hi = _roller_bounds(m, r, lengths)
        d_hi = np.maximum(d_hi, d_lo)
        frac = np.linspace(0.0, 1.0, n_rollers)
        B = np.repeat(lengths, n_rollers)
        D = (d_lo[:, None] + (d_hi - d_lo)[:, None] * frac[None, :]).ravel()
        for n in range(1, r.max_cords + 1):
            rows_c.append(np.full(B.size, i))
            rows_n.append(np.full(B.size, n))
            rows_b.append(B)
            rows_d.append(D)
    if not rows_c:
        return outcome
    ci, cn, cb, cd = (np.concatenate(x) for x in (rows_c, rows_n, rows_b, rows_d))
    best_score, best = np.inf, None
    for start in range(0, ci.size, chunk_rows):
        sl = slice(start, start + chunk_rows)
        batch = make_batch(models, ci[sl], cn[sl], cb[sl])
        res = launch_batch(r, batch, cd[sl], n_steps)
        outcome.launches += len(batch)
        energy = np.empty(len(batch))
        for i in set(ci[sl].tolist()):
            sel = ci[sl] == i
            energy[sel] = (cn[sl][sel] * cb[sl][sel]
                           * models[i].work_per_unit_length_n(res.end_strain[sel], res.start_strain[sel]))
        mass = cn[sl] * cb[sl] * batch.cord_mass_kg_per_m
        feasible = res.moving & (res.exit_speed_m_s >= v_target) & (res.peak_acceleration_g <= a_limit)
        score = np.where(feasible, _score(objective, cn[sl], res.peak_acceleration_g, energy, mass), np.inf)
        k = int(np.argmin(score))
        if score[k] < best_score:
            best_score = score[k]
            j = start + k
            value = cn[j] if objective == "min_cord_count" else _score(objective, 1, res.peak_acceleration_g[k],
                                                                        energy[k], mass[k])
            best = RefDesign(r.cords[ci[j]].id, int(cn[j]), float(cb[j]), float(cd[j]),
                             float(res.exit_speed_m_s[k]), float(res.peak_acceleration_g[k]), float(energy[k]),
                             float(mass[k]), float(value))
    outcome.configurations = ci.size
    outcome.best = best
    return outcome
