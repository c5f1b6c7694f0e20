"""Calibrate the launch model from test shots: friction μ, a cord force factor k and a drag area.

A crew fires the catapult with dummy masses and measures the exit speed
(chronograph, radar) and sometimes the cradle's travel or acceleration against
time. This module fits the model's unknowns to those shots by weighted least
squares::

    min  ½ Σ_i (w_i · (prediction_i(θ) − measurement_i))²
    θ = (μ [-], k [-], C_D·S [m²])

where the force on the cords is ``k ×`` the catalogue curve (times the cord's
temperature factor at the shot's temperature) and the drag is
``½ ρ v² C_D·S``. Every prediction comes from the force model of
:mod:`solver.forces` integrated by the RK4 of :mod:`solver.integrator`, on
the simulator's grid: an exit speed is the speed at the shooting variable
``t_F`` of its shot, with ``s(t_F) = L`` a constraint of the NLP (as in the
sizing NLP); a travel or acceleration sample at time ``t`` is the state of
the launch integrated from rest to ``t``. IPOPT solves it; the NLP is built
once per process, thread and data shape, with every shot's figures as
parameters.

Uncertainty comes from the Jacobian ``J`` of the weighted residuals at the
optimum, with ``t_F`` eliminated through its constraint: the covariance is
``(JᵀJ)⁻¹`` when the measurement standard deviations are known, else
``s²(JᵀJ)⁻¹`` with ``s²`` the residual variance. The shots identify the
parameters when ``J`` has full column rank with a moderate condition number
(columns scaled to unit length): one setting of mass and roller, however many
times it is fired, gives one exit speed and cannot separate μ from k; the
answer then says which extra shot would.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import casadi as ca
import numpy as np

from catalog.curves import ForceCurve, segment_slot
from solver.domain import CordSet, Launch, LaunchError, Rail, Vehicle, _finite
from solver.forces import INDEX, pack_parameters
from solver.integrator import GRID_OUTPUTS, launch_function, sampled_launch_function
from solver.per_thread import per_thread
from solver.simulate import DEFAULT_STEPS, simulate

#: The parameters a calibration can estimate, in this order inside the solver.
ESTIMABLE = ("friction_coefficient", "force_factor", "drag_area_m2")
#: Bounds of each parameter during the fit [-, -, m²]: μ as the model allows it, k as far as a cord's
#: derating may go (a factor the sizing accepts), a drag area larger than any UAV's.
BOUNDS = {"friction_coefficient": (0.0, 2.0), "force_factor": (0.05, 1.5), "drag_area_m2": (0.0, 10.0)}
#: Typical size of each parameter: the scale of the NLP's variables and of the prior that fixes a
#: direction the shots cannot see.
TYPICAL = {"friction_coefficient": 0.1, "force_factor": 1.0, "drag_area_m2": 0.1}
#: Above this condition number of the column-scaled Jacobian the shots do not identify the parameters:
#: two columns whose correlation is closer to ±1 than about 2·10⁻⁸ ((1 + ρ)/(1 − ρ) = cond²).
CONDITION_LIMIT = 1e4
#: Weight of the prior (relative to one unit-weight residual) that picks the point nearest the defaults along
#: a direction the shots cannot see; zero whenever they identify every parameter.
PRIOR_WEIGHT = 1e-6

SUCCESS_STATUSES = {"Solve_Succeeded", "Solved_To_Acceptable_Level"}
#: A launch's field names, as the shots' fields.
SHOT_FIELDS = {"launch.roller_displacement_m": "shots.{}.roller_displacement_m",
               "vehicle.uav_mass_kg": "shots.{}.uav_mass_kg", "cord_set.force_scale": "shots.{}.temperature_c"}
#: The time series a shot may carry, and the name of their measurement noise.
SERIES_KINDS = {"travel": "travel_m", "acceleration": "acceleration_m_s2"}
_TRAVEL, _SPEED, _ACCELERATION = (GRID_OUTPUTS.index(name) for name in ("travel_m", "speed_m_s", "acceleration_m_s2"))


def _invalid(field_name: str, message: str) -> LaunchError:
    return LaunchError("invalid_input", f"{field_name}: {message}", field=field_name)


@dataclass(frozen=True)
class TimeSeries:
    """Samples of one shot against time since release: travel [m] or acceleration [m/s²]."""

    time_s: tuple[float, ...]
    values: tuple[float, ...]


@dataclass(frozen=True)
class Shot:
    """One test launch with a dummy mass.

    ``force_scale`` is the cord's catalogue factor at the shot's temperature [-]
    (1 at the reference temperature); the fitted k multiplies it.
    """

    uav_mass_kg: float
    roller_displacement_m: float = 0.0
    force_scale: float = 1.0
    exit_speed_m_s: float | None = None
    travel: TimeSeries | None = None
    acceleration: TimeSeries | None = None

    @property
    def measurement_count(self) -> int:
        return ((self.exit_speed_m_s is not None) + (len(self.travel.time_s) if self.travel else 0)
                + (len(self.acceleration.time_s) if self.acceleration else 0))


@dataclass(frozen=True)
class Launcher:
    """The catapult the shots were fired on: rail, cords and cradle."""

    rail: Rail
    curve: ForceCurve          # the launch branch of one cord [N] against strain [-]
    count: int
    cord_length_m: float
    cord_mass_kg_per_m: float = 0.0
    strain_limit: float = 1.0
    cradle_mass_kg: float = 0.0
    include_cord_mass: bool = True
    air_density_kg_m3: float = 1.225


@dataclass(frozen=True)
class MeasurementNoise:
    """Standard deviation of each kind of measurement; None: unknown (estimated from the residuals)."""

    exit_speed_m_s: float | None = None
    travel_m: float | None = None
    acceleration_m_s2: float | None = None


@dataclass(frozen=True)
class CalibrationProblem:
    """Shots on one launcher and what to estimate.

    ``prior`` holds the values of the parameters that are not estimated (and
    the start of those that are): friction coefficient [-], force factor [-]
    (1 = the catalogue curve), drag area C_D·S [m²] (0 = no drag).
    """

    launcher: Launcher
    shots: tuple[Shot, ...]
    estimate: tuple[str, ...] = ("friction_coefficient", "force_factor")
    prior: dict[str, float] = field(default_factory=lambda: {"friction_coefficient": 0.1, "force_factor": 1.0,
                                                             "drag_area_m2": 0.0})
    noise: MeasurementNoise = field(default_factory=MeasurementNoise)

    def __post_init__(self) -> None:
        object.__setattr__(self, "shots", tuple(self.shots))
        object.__setattr__(self, "estimate", tuple(self.estimate))
        prior = {"friction_coefficient": 0.1, "force_factor": 1.0, "drag_area_m2": 0.0, **self.prior}
        object.__setattr__(self, "prior", prior)
        unknown = [name for name in self.estimate if name not in ESTIMABLE]
        if unknown or not self.estimate or len(set(self.estimate)) != len(self.estimate):
            raise _invalid("estimate", f"must be a non-empty list of distinct names from {', '.join(ESTIMABLE)} "
                                       f"(got {list(self.estimate)})")
        for name, value in prior.items():
            lo, hi = BOUNDS[name]
            if not (_finite(value) and lo <= value <= hi):
                raise _invalid(f"prior.{name}", f"must lie in [{lo:g}, {hi:g}] (got {value!r})")
        for kind in ("exit_speed_m_s", "travel_m", "acceleration_m_s2"):
            sd = getattr(self.noise, kind)
            if sd is not None and not (_finite(sd) and sd > 0):
                raise _invalid(f"noise.{kind}", f"must be a finite standard deviation > 0 (got {sd!r})")
        if not self.shots:
            raise _invalid("shots", "give at least one shot")
        stroke = self.launcher.rail.stroke_m
        for i, shot in enumerate(self.shots):
            where = f"shots.{i}"
            if not (_finite(shot.uav_mass_kg) and shot.uav_mass_kg > 0):
                raise _invalid(f"{where}.uav_mass_kg", f"must be finite and > 0 kg (got {shot.uav_mass_kg!r})")
            if not (_finite(shot.force_scale) and shot.force_scale > 0):
                raise _invalid(f"{where}.temperature_c", "gives a non-positive cord force factor")
            if shot.exit_speed_m_s is not None and not (_finite(shot.exit_speed_m_s) and shot.exit_speed_m_s > 0):
                raise _invalid(f"{where}.exit_speed_m_s", f"must be finite and > 0 m/s (got {shot.exit_speed_m_s!r})")
            for name, series, limit in (("travel", shot.travel, stroke), ("acceleration", shot.acceleration, None)):
                if series is not None:
                    _check_series(f"{where}.{name}", series, limit)
            if shot.measurement_count == 0:
                raise _invalid(where, "measures nothing: give exit_speed_m_s, travel or acceleration")
        measured = sum(shot.measurement_count for shot in self.shots)
        if measured < len(self.estimate):
            raise _invalid("shots", f"{measured} measured value{'s' if measured != 1 else ''} cannot determine "
                                    f"{len(self.estimate)} parameters ({', '.join(self.estimate)}): add a shot "
                                    "with another dummy mass or another roller setting")
        kinds = self.measured_kinds()
        if len(kinds) > 1:
            for kind in kinds:
                if getattr(self.noise, kind) is None:
                    raise _invalid(f"noise.{kind}", "is needed when the shots combine kinds of measurement "
                                                    f"({', '.join(kinds)}): it weighs them against each other")

    def measured_kinds(self) -> list[str]:
        kinds = []
        if any(s.exit_speed_m_s is not None for s in self.shots):
            kinds.append("exit_speed_m_s")
        if any(s.travel is not None for s in self.shots):
            kinds.append("travel_m")
        if any(s.acceleration is not None for s in self.shots):
            kinds.append("acceleration_m_s2")
        return kinds

    def launch(self, shot: Shot, values: dict[str, float]) -> Launch:
        """The model of ``shot`` at parameter ``values``."""
        return shot_launch(self.launcher, shot, values)


def shot_launch(launcher: Launcher, shot: Shot, values: dict[str, float]) -> Launch:
    """The model of ``shot`` on ``launcher`` at parameter ``values`` (names of :data:`ESTIMABLE`)."""
    lau = launcher
    # Drag is ½ ρ v² · S · C_D with S = 1 m² and C_D the drag area; dummy masses carry no lift or thrust.
    vehicle = Vehicle(uav_mass_kg=shot.uav_mass_kg, cradle_mass_kg=lau.cradle_mass_kg,
                      friction_coefficient=values["friction_coefficient"], wing_area_m2=1.0,
                      drag_coefficient=values["drag_area_m2"], air_density_kg_m3=lau.air_density_kg_m3)
    cords = CordSet(lau.curve, lau.count, lau.cord_length_m, lau.cord_mass_kg_per_m,
                    force_scale=shot.force_scale * values["force_factor"], strain_limit=lau.strain_limit)
    return Launch(vehicle, lau.rail, cords, shot.roller_displacement_m, lau.include_cord_mass)


def _check_series(where: str, series: TimeSeries, limit: float | None) -> None:
    t, y = np.asarray(series.time_s, dtype=float), np.asarray(series.values, dtype=float)
    if t.size == 0 or t.size != y.size:
        raise _invalid(where, f"needs as many values as times, at least one (got {t.size} times, {y.size} values)")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(y))):
        raise _invalid(where, "holds a value that is not a finite number")
    if t[0] < 0:
        raise _invalid(f"{where}.time_s", f"times count from release and cannot be negative (got {t[0]:g} s)")
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        j = int(bad[0]) + 1
        raise _invalid(f"{where}.time_s", f"must increase strictly: {t[j]:g} s at sample {j} is not after "
                                          f"{t[j - 1]:g} s at sample {j - 1}")
    if limit is not None and np.max(y) > limit * (1 + 1e-9):
        raise _invalid(f"{where}.travel_m", f"{np.max(y):g} m lies past the {limit:g} m stroke: samples after the "
                                            "rail end are not modelled; drop them")


@dataclass
class ParameterEstimate:
    value: float
    standard_error: float | None
    estimated: bool


@dataclass
class ShotFit:
    predicted_exit_speed_m_s: float
    residual_m_s: float | None          # measured − predicted, None where no exit speed was measured
    launch_time_s: float
    travel_residuals_m: list[float] | None = None
    acceleration_residuals_m_s2: list[float] | None = None


@dataclass
class CalibrationResult:
    success: bool
    return_status: str
    message: str
    identifiable: bool
    estimate: tuple[str, ...]
    parameters: dict[str, ParameterEstimate]
    correlation: list[list[float | None]]
    shots: list[ShotFit]
    condition_number: float
    degrees_of_freedom: int
    residual_standard_deviation: float | None   # of the weighted residuals [-]
    iterations: int
    suggestions: list[str] = field(default_factory=list)

    def value(self, name: str) -> float:
        return self.parameters[name].value


class CalibrationNLP:
    """The weighted least-squares NLP for one data shape; not thread-safe (see :func:`calibration_nlp`).

    Decision ``[θ / typical (3), t_F / guess (shots)]``; parameters: every shot's
    force-model vector, its temperature factor and guessed launch time, the
    exit speeds and their weights, each time series' times, values and weight,
    the prior and its weight. ``series`` is the data shape of the time series:
    ``(shot index, "travel" | "acceleration", samples)`` each.
    """

    def __init__(self, segment_slots: int, shots: int, series: tuple[tuple[int, str, int], ...]):
        fn = launch_function(DEFAULT_STEPS, segment_slots)
        n_par = fn.size1_in(1)
        x = ca.MX.sym("x", 3 + shots)
        typical = np.array([TYPICAL[name] for name in ESTIMABLE])
        theta = x[:3] * typical
        pieces = []

        def param(name, rows, cols=1):
            sym = ca.MX.sym(name, rows, cols)
            pieces.append(ca.vec(sym))
            return sym

        base = param("shot_parameters", n_par, shots)
        scale = param("shot_force_scale", shots)
        t_guess = param("launch_time_guess_s", shots)
        speed = param("exit_speed_m_s", shots)
        speed_w = param("exit_speed_weight", shots)
        series_p = [[param(f"series_{j}_{k}", n if k != "weight" else 1) for k in ("time", "value", "weight")]
                    for j, (_, _, n) in enumerate(series)]
        prior = param("prior", 3)
        prior_w = param("prior_weight", 1)
        p = ca.vertcat(*pieces)

        # The model vectors of the shots at θ: μ and the drag area set, k times each shot's temperature factor.
        unit = np.zeros((n_par, 3))
        unit[INDEX["friction_coefficient"], 0] = 1.0
        unit[INDEX["drag_coefficient"], 2] = 1.0
        fs = np.zeros((n_par, 1))
        fs[INDEX["force_scale"]] = 1.0
        columns = (base + ca.mtimes(ca.mtimes(unit, ca.vertcat(theta[0], 0, theta[2])), ca.DM.ones(1, shots))
                   + ca.mtimes(fs, (theta[1] * scale).T))

        t_final = x[3:] * t_guess
        out = fn.map(shots)(t_final.T, columns)
        s_end, v_end = out[_TRAVEL][-1, :].T, out[_SPEED][-1, :].T
        residuals = [speed_w * (v_end - speed)]
        for (shot, kind, n), (times, values, weight) in zip(series, series_p):
            # At least the simulator's step count over the series, however few its samples.
            sampled = sampled_launch_function(n, max(2, math.ceil(DEFAULT_STEPS / n)), segment_slots)
            predicted = sampled(times, columns[:, shot])[0 if kind == "travel" else 1]
            residuals.append(weight * (predicted - values))
        r = ca.vertcat(*residuals)
        stroke = base[INDEX["stroke_m"], 0] if shots else 1.0
        g = (s_end.T - base[INDEX["stroke_m"], :]).T / stroke
        prior_r = (theta - prior) / typical
        objective = 0.5 * ca.sumsqr(r) + 0.5 * prior_w * ca.sumsqr(prior_r)
        self.p_size = p.numel()
        jr = ca.jacobian(r, x)
        self._parts = ca.Function("calibration_parts", [x, p], [r, jr, g, ca.jacobian(g, x), v_end, t_final])
        # Gauss–Newton: the Hessian of the Lagrangian without the residuals' and constraints' curvature. Exact
        # at a zero-residual optimum, positive semi-definite everywhere, and it needs first derivatives only
        # (the exact Hessian through the RK4 costs several times more to build and to evaluate).
        lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", shots)
        prior_curvature = ca.diag(ca.vertcat(ca.DM.ones(3), ca.DM.zeros(shots)))
        hessian = ca.triu(lam_f * (ca.mtimes(jr.T, jr) + prior_w * prior_curvature))
        gauss_newton = ca.Function("calibration_gauss_newton", [x, p, lam_f, lam_g], [hessian],
                                   ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])
        # max_iter only, no max_wall_time: a wall-clock stop would make the same fit's answer depend on the load.
        options = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.tol": 1e-12,
                   "ipopt.acceptable_tol": 1e-8, "ipopt.max_iter": 200,
                   "ipopt.fixed_variable_treatment": "make_parameter", "error_on_fail": False,
                   "ipopt.mu_init": 1e-4,
                   "ipopt.honor_original_bounds": "yes", "hess_lag": gauss_newton}
        self._solver = ca.nlpsol(f"calibration_{segment_slots}_{shots}_{len(series)}",
                                 "ipopt", {"x": x, "p": p, "f": objective, "g": g}, options)

    def parts(self, x, p):
        return [np.asarray(v) for v in self._parts(x, p)]

    def solve(self, x0, lbx, ubx, p):
        sol = self._solver(x0=x0, lbx=lbx, ubx=ubx, lbg=0.0, ubg=0.0, p=p)
        stats = self._solver.stats()
        status = stats.get("return_status", "unknown")
        success = bool(stats.get("success", False)) and status in SUCCESS_STATUSES
        return np.asarray(sol["x"]).ravel(), success, status, int(stats.get("iter_count", -1))


_thread_nlp = per_thread(CalibrationNLP)


def calibration_nlp(segment_slots: int, shots: int, series: tuple[tuple[int, str, int], ...]) -> CalibrationNLP:
    """The thread's NLP for that data shape, built on first use and kept within the thread cache's bounds
    (:mod:`solver.per_thread`: each data shape builds its own; the least recently used goes first)."""
    return _thread_nlp(segment_slots, shots, series)


class _Packed:
    """The NLP's parameter vector for a problem at given launch-time guesses."""

    def __init__(self, launcher: Launcher, shots: tuple[Shot, ...], prior: dict[str, float],
                 weights: dict[str, float], launch_times: np.ndarray, prior_weight: float):
        slots = segment_slot(launcher.curve.segment_count)
        zero = {name: 0.0 for name in ESTIMABLE}
        # θ enters additively (μ, drag area) or as a factor on each shot's temperature factor (k).
        base = [pack_parameters(shot_launch(launcher, replace(s, force_scale=1.0), {**zero, "force_factor": 1.0}),
                                slots) for s in shots]
        for column in base:
            column[INDEX["force_scale"]] = 0.0
        base = np.array(base).T
        series = tuple((i, kind, len(getattr(shot, kind).time_s)) for kind in SERIES_KINDS
                       for i, shot in enumerate(shots) if getattr(shot, kind) is not None)
        self.nlp = calibration_nlp(slots, len(shots), series)
        pieces = [base.ravel(order="F"), [s.force_scale for s in shots], launch_times,
                  [s.exit_speed_m_s or 0.0 for s in shots],
                  [weights["exit_speed_m_s"] if s.exit_speed_m_s is not None else 0.0 for s in shots]]
        for i, kind, _ in series:
            data = getattr(shots[i], kind)
            pieces += [data.time_s, data.values, [weights[SERIES_KINDS[kind]]]]
        pieces += [[prior[name] for name in ESTIMABLE], [prior_weight]]
        self.vector = np.concatenate([np.asarray(piece, dtype=float).ravel() for piece in pieces])
        assert self.vector.size == self.nlp.p_size


def _weights(problem: CalibrationProblem) -> tuple[dict[str, float], bool]:
    """1/σ for each kind measured, and whether every σ is known (else the residuals give the scale)."""
    weights, known = {}, True
    for kind in problem.measured_kinds():
        sd = getattr(problem.noise, kind)
        known &= sd is not None
        weights[kind] = 1.0 / sd if sd is not None else 1.0
    weights.setdefault("exit_speed_m_s", 1.0)
    return weights, known


def _simulate_all(problem: CalibrationProblem, values: dict[str, float], what: str) -> list:
    results = []
    for i, shot in enumerate(problem.shots):
        try:
            results.append(simulate(problem.launch(shot, values), compare_without_cord_mass=False))
        except LaunchError as exc:
            if exc.reason == "invalid_input":
                # The launch names its own fields: those of a shot go under the shot's index.
                field_name = str(exc.details.get("field", ""))
                field_name = SHOT_FIELDS.get(field_name, field_name).format(i)
                raise LaunchError("invalid_input", f"shots.{i}: {exc.message}", field=field_name) from None
            raise LaunchError(
                "invalid_input",
                f"shots.{i}: the model cannot launch this shot {what} ({_describe(values)}): {exc.message}",
                field=f"shots.{i}", reason_code=exc.reason) from None
    return results


def _describe(values: dict[str, float]) -> str:
    return f"μ = {values['friction_coefficient']:.4g}, k = {values['force_factor']:.4g}, " \
           f"C_D·S = {values['drag_area_m2']:.4g} m²"


def _reduced_jacobian(nlp: CalibrationNLP, x: np.ndarray, p: np.ndarray, columns: list[int]):
    """Jacobian of the weighted residuals in the physical parameters ``columns``, t_F eliminated by s(t_F) = L."""
    r, jr, g, jg, v_end, t_final = nlp.parts(x, p)
    shots = len(t_final.ravel())
    jr, jg = jr.reshape(len(r.ravel()), -1), jg.reshape(shots, -1)
    # d t_F / d θ from the constraints: jg_t is diagonal (each shot's own t_F).
    dt = -np.linalg.solve(jg[:, 3:], jg[:, :3])
    full = jr[:, :3] + jr[:, 3:] @ dt
    typical = np.array([TYPICAL[name] for name in ESTIMABLE])
    return r.ravel(), (full / typical)[:, columns], v_end.ravel(), t_final.ravel()


def _condition(jacobian: np.ndarray) -> float:
    """Condition number of the Jacobian with its columns scaled to unit length (inf when rank-deficient)."""
    if jacobian.shape[0] < jacobian.shape[1]:
        return math.inf
    norms = np.linalg.norm(jacobian, axis=0)
    if np.any(norms == 0):
        return math.inf
    sv = np.linalg.svd(jacobian / norms, compute_uv=False)
    return float(sv[0] / sv[-1]) if sv[-1] > 1e-14 * sv[0] else math.inf


def calibrate(problem: CalibrationProblem) -> CalibrationResult:
    """Fit the parameters of ``problem.estimate`` to its shots (see the module's docstring).

    Raises :class:`~solver.domain.LaunchError` (``invalid_input``, naming the
    field) for a shot the model cannot launch at the starting values.
    """
    weights, sigma_known = _weights(problem)
    prior = dict(problem.prior)
    start = _simulate_all(problem, prior, "at the starting values")
    times = np.array([r.launch_time_s for r in start])
    estimate = list(problem.estimate)
    notes: list[str] = []

    # Which parameters can the shots see? Decided at the start; a drag area they cannot tell apart is held.
    packed = _Packed(problem.launcher, problem.shots, prior, weights, times, 0.0)
    x0 = np.concatenate([[prior[n] / TYPICAL[n] for n in ESTIMABLE], np.ones(len(problem.shots))])
    _, jac0, _, _ = _reduced_jacobian(packed.nlp, x0, packed.vector, [ESTIMABLE.index(n) for n in estimate])
    if "drag_area_m2" in estimate and len(estimate) > 1 and _condition(jac0) > CONDITION_LIMIT:
        kept = [n for n in estimate if n != "drag_area_m2"]
        if _condition(jac0[:, [estimate.index(n) for n in kept]]) <= CONDITION_LIMIT:
            notes.append(f"drag area not estimated: the shots cannot tell it apart from "
                         f"{' and '.join(kept)}; held at {prior['drag_area_m2']:g} m²")
            estimate = kept
    columns = [ESTIMABLE.index(n) for n in estimate]
    seen = _condition(jac0[:, [problem.estimate.index(n) for n in estimate]]) <= CONDITION_LIMIT

    packed = _Packed(problem.launcher, problem.shots, prior, weights, times, 0.0 if seen else PRIOR_WEIGHT)
    lbx = np.concatenate([[BOUNDS[n][0] / TYPICAL[n] if n in estimate else prior[n] / TYPICAL[n] for n in ESTIMABLE],
                          np.full(len(problem.shots), 0.05)])
    ubx = np.concatenate([[BOUNDS[n][1] / TYPICAL[n] if n in estimate else prior[n] / TYPICAL[n] for n in ESTIMABLE],
                          np.full(len(problem.shots), 20.0)])
    x, success, status, iterations = packed.nlp.solve(x0, lbx, ubx, packed.vector)
    if not np.all(np.isfinite(x)):
        raise _invalid("shots", f"the fit broke down (IPOPT: {status}): the model cannot follow these shots "
                                "from the starting values; check the shots' figures and units")
    typical = np.array([TYPICAL[n] for n in ESTIMABLE])
    fitted = {n: float(v) for n, v in zip(ESTIMABLE, x[:3] * typical)}
    for n in ESTIMABLE:
        lo, hi = BOUNDS[n]
        fitted[n] = min(max(fitted[n], lo), hi) if n in estimate else prior[n]
        if n in estimate and not lo < fitted[n] < hi:
            notes.append(f"{n} rests on its bound {fitted[n]:g}: the shots ask for a value beyond it, and its "
                         "standard error holds only inside the bounds")

    r, jac, v_end, t_final = _reduced_jacobian(packed.nlp, x, packed.vector, columns)
    condition = _condition(jac)
    identifiable = condition <= CONDITION_LIMIT
    # Shots without an exit speed hold a zero-weight row in the residuals: count what was measured.
    m, k = sum(shot.measurement_count for shot in problem.shots), len(estimate)
    dof = m - k
    rss = float(r @ r)
    residual_sd = math.sqrt(rss / dof) if dof > 0 else None
    covariance = None
    if condition <= CONDITION_LIMIT:
        information_inverse = np.linalg.inv(jac.T @ jac)
        if sigma_known:
            covariance = information_inverse
        elif residual_sd is not None:
            covariance = residual_sd**2 * information_inverse
    se = np.sqrt(np.diag(covariance)) if covariance is not None else None
    correlation = [[None] * len(problem.estimate) for _ in problem.estimate]
    if covariance is not None:
        d = np.sqrt(np.diag(covariance))
        corr = covariance / np.outer(d, d)
        for a, na in enumerate(estimate):
            for b, nb in enumerate(estimate):
                correlation[problem.estimate.index(na)][problem.estimate.index(nb)] = float(corr[a, b])
    parameters = {n: ParameterEstimate(fitted[n], float(se[estimate.index(n)]) if se is not None else None,
                                       n in estimate) for n in problem.estimate}

    # Predictions from the simulator at the fitted values: the same model, its own launch-time search.
    final = _simulate_all(problem, fitted, "at the fitted values")
    shots, offset = [], len(problem.shots)
    for i, (shot, result) in enumerate(zip(problem.shots, final)):
        fit = ShotFit(predicted_exit_speed_m_s=result.exit_speed_m_s,
                      residual_m_s=(shot.exit_speed_m_s - result.exit_speed_m_s
                                    if shot.exit_speed_m_s is not None else None),
                      launch_time_s=result.launch_time_s)
        shots.append(fit)
    for kind, attr, weight_key in (("travel", "travel_residuals_m", "travel_m"),
                                   ("acceleration", "acceleration_residuals_m_s2", "acceleration_m_s2")):
        for i, shot in enumerate(problem.shots):
            series = getattr(shot, kind)
            if series is None:
                continue
            count = len(series.time_s)
            # The NLP's residuals are weighted prediction − measurement: back to measured − predicted.
            setattr(shots[i], attr, [float(-v / weights[weight_key]) for v in r[offset:offset + count]])
            offset += count
            late = [t for t in series.time_s if t > final[i].launch_time_s * (1 + 1e-9)]
            if late:
                notes.append(f"shots.{i}.{kind}: {len(late)} sample(s) after the predicted launch time "
                             f"{final[i].launch_time_s:.4f} s are compared with the model continued past the rail end")

    suggestions = [] if identifiable else _suggestions(problem, fitted, weights, estimate, jac, times)
    if not success:
        message = f"the fit did not converge (IPOPT: {status}); the figures are IPOPT's last iterate"
    elif not identifiable:
        message = (f"the shots do not identify {', '.join(estimate)} (condition number "
                   f"{condition:.3g} > {CONDITION_LIMIT:g}): the values shown are the nearest the starting values "
                   "that fit the shots, without standard errors. " + " ".join(suggestions))
    else:
        fitted_text = ", ".join(f"{n} = {parameters[n].value:.5g} ± {parameters[n].standard_error:.2g}"
                                if parameters[n].standard_error is not None else f"{n} = {parameters[n].value:.5g}"
                                for n in estimate)
        message = f"fitted {fitted_text} to {m} measured values of {len(problem.shots)} shots"
        if covariance is None:
            message += ("; no standard errors: as many measured values as parameters and no measurement "
                        "standard deviation given")
    if notes:
        message += "; " + "; ".join(notes)
    return CalibrationResult(
        success=success, return_status=status, message=message, identifiable=identifiable,
        estimate=tuple(problem.estimate), parameters=parameters, correlation=correlation, shots=shots,
        condition_number=condition, degrees_of_freedom=dof, residual_standard_deviation=residual_sd,
        iterations=iterations, suggestions=suggestions)


def _suggestions(problem: CalibrationProblem, values: dict[str, float], weights: dict[str, float],
                 estimate: list[str], jac: np.ndarray, times: np.ndarray) -> list[str]:
    """Extra exit-speed shots that would identify the parameters, each checked on the model's Jacobian."""
    lau = problem.launcher
    reference = problem.shots[0]
    masses = sorted({s.uav_mass_kg for s in problem.shots})
    rollers = sorted({s.roller_displacement_m for s in problem.shots})
    candidates = [("another dummy mass", replace(reference, uav_mass_kg=factor * masses[-1 if factor > 1 else 0],
                                                 exit_speed_m_s=1.0, travel=None, acceleration=None))
                  for factor in (1.5, 0.6)]
    # Roller settings that keep the cords inside their curve's data over the whole stroke.
    rail, b, curve = lau.rail, lau.cord_length_m, lau.curve
    lowest = max(0.0, (b * (1 + curve.strain_min) + rail.stroke_m - rail.cord_path_length_m) / 2)
    highest = min(rail.roller_travel_m, (b * (1 + curve.strain_max) - rail.cord_path_length_m) / 2)
    span = highest - lowest
    for setting in (highest, lowest, 0.5 * (lowest + highest)):
        if span > 0 and all(abs(setting - r) > 0.1 * span for r in rollers):
            candidates.append(("another roller setting", replace(reference, roller_displacement_m=setting,
                                                                 exit_speed_m_s=1.0, travel=None, acceleration=None)))
    found, kinds = [], set()
    for kind, shot in candidates:
        if kind in kinds:
            continue
        try:
            result = simulate(shot_launch(lau, shot, values), compare_without_cord_mass=False)
        except LaunchError:
            continue
        packed = _Packed(lau, (shot,), values, {"exit_speed_m_s": weights.get("exit_speed_m_s", 1.0)},
                         np.array([result.launch_time_s]), 0.0)
        x = np.concatenate([[values[n] / TYPICAL[n] for n in ESTIMABLE], [1.0]])
        _, row, _, _ = _reduced_jacobian(packed.nlp, x, packed.vector, [ESTIMABLE.index(n) for n in estimate])
        condition = _condition(np.vstack([jac, row]))
        if condition <= CONDITION_LIMIT:
            kinds.add(kind)
            what = (f"a {shot.uav_mass_kg:.4g} kg dummy" if kind == "another dummy mass"
                    else f"the roller at {shot.roller_displacement_m:.4g} m")
            found.append(f"An exit-speed shot with {kind} ({what}, predicted {result.exit_speed_m_s:.2f} m/s) "
                         f"would separate them (condition number {condition:.3g}).")
    if not found:
        found.append("No single extra exit-speed shot at another mass or roller setting separates them on this "
                     "launcher; add travel or acceleration against time.")
    return found
