"""Setting chart: the rear-roller setting for each UAV mass and temperature of a built catapult.

A crew launches many payloads, in winter and summer, with one set of cords:
they move the rear roller. For each (UAV mass, temperature) the chart gives
the gentlest setting that still reaches the required exit speed, with the
exit speed, peak acceleration and elongations it gives, or, where no setting
works, the limit that forbids it (window, acceleration, roller travel, speed)
and by how much.

Method
------
With the cords fixed, more roller setting ``d`` raises the cord force at
every point of the stroke (``ε(s) = (P0 + 2d − s − b)/b`` and the curve is
monotone), so by the comparison theorem for ``d(v²/2)/ds = a(s, v)`` the
speed at every point rises with ``d``, and so does the pull at release. The
gentlest setting meeting the speed is therefore the root of
``v_F(d) = v_req`` on ``[floor, ceiling]`` (:class:`~solver.field.design.RollerRange`),
or the floor itself where the floor already exceeds the speed.

The root is found by a bracketed Illinois regula falsi on ``d`` in which
every evaluation is a full :func:`solver.simulate.simulate` on its fine grid,
rather than by the sizing NLP with the length fixed: the setting is then
exact for the very model that reports and verifies it (no coarse NLP grid,
no back-off to absorb the difference), a bracketed one-dimensional search
cannot fail to converge, and settings at which the cords cannot start the
cradle simply count as "too weak". It costs about ten simulations (~1 ms
each) per cell.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Iterable, Sequence

import numpy as np

import solver.simulate as simulate_module
from catalog.curves import segment_slot
from solver.domain import G, Launch, LaunchError, Thrust
from solver.field.design import FieldDesign, RollerRange, invalid
from solver.integrator import end_state_function
from solver.forces import INDEX, pack_parameters
from solver.limits import MAX_CHART_CELLS
from solver.numeric_function import NumericFunction
from solver.geometry import length_at_start_strain_m, start_strain, window_length_m
from solver.simulate import LaunchResult, simulate

#: Absolute tolerance on a roller setting [m] (0.1 µm: far below anything a crew can set).
ROLLER_XTOL_M = 1e-7
#: The root-find stops once the exit speed exceeds the required speed by less than this (relative) [-].
SPEED_RTOL = 1e-10
#: Newton steps from a guess before the bracketed search takes over.
NEWTON_TRIALS = 4
#: Relative slack on the acceleration and rated-load limits when a setting is checked [-].
LIMIT_RTOL = 1e-9
#: Most cells one chart may have.
MAX_CELLS = MAX_CHART_CELLS

#: Short marks for the printed chart (app.services.setting_chart_export prints it).
LIMIT_MARKS = {"exit_speed": "v", "peak_acceleration": "g", "roller_travel": "d", "start_elongation": "ε0",
               "end_elongation": "εL", "elongation_window": "ε", "rated_load": "F", "cannot_start": "v"}


@dataclass(frozen=True)
class LimitViolation:
    """A limit that makes a case impossible, and by how much.

    Attributes
    ----------
    name : str
        ``exit_speed``, ``peak_acceleration``, ``roller_travel``, ``start_elongation``,
        ``end_elongation``, ``elongation_window`` or ``rated_load``.
    value : float
        What the case would need or reach [unit].
    limit : float
        The limit [unit].
    unit : str
        ``m/s``, ``g``, ``m``, ``-`` (elongation) or ``N``.
    excess : float
        How far beyond the limit, always > 0 [unit].
    message : str
        A sentence a crew or designer can act on.
    """

    name: str
    value: float
    limit: float
    unit: str
    excess: float
    message: str


@dataclass(frozen=True)
class RollerSetting:
    """The rear-roller setting for one UAV mass and temperature (one cell of the chart).

    Attributes
    ----------
    uav_mass_kg : float
        UAV mass [kg] (the cradle's is added from the design).
    temperature_c : float or None
        Cord temperature [°C]; None: the catalogue force (only the design's derating).
    force_scale : float
        Factor on the catalogue cord force at that temperature [-].
    required_speed_m_s : float
        ``(1 + margin)·v_stall`` at this mass [m/s].
    thrust_lost : bool
        The case was computed with zero thrust.
    feasible : bool
        A setting meets every limit.
    roller_displacement_m : float or None
        The setting to use [m]; None where the case is impossible.
    set_by : str or None
        ``exit_speed`` (least preload reaching the required speed), ``end_elongation``
        (the window's floor, which already exceeds the speed) or ``roller_home`` (d = 0 exceeds it).
    evaluated_roller_displacement_m : float or None
        The setting the figures below belong to [m]: ``roller_displacement_m`` where
        feasible; where impossible, the setting that was tried (the gentlest reaching the
        speed, or the strongest allowed).
    exit_speed_m_s, peak_acceleration_g, launch_time_s : float or None
        From a simulation at the evaluated setting [m/s, g (9.81 m/s²), s]; None if it cannot launch.
    start_elongation, end_elongation : float or None
        Cord strain at release and at the rail end [-].
    max_cord_force_n, preload_force_n : float or None
        Peak force of one cord [N]; force of the whole set at the rail end [N].
    needed_roller_displacement_m : float or None
        Where the speed needs more than the allowed settings: the setting that would reach
        it (within the cord's data), else None [m].
    violations : tuple of LimitViolation
        Why the case is impossible, the limit to change first (empty where feasible).
    warnings : tuple of str
    """

    uav_mass_kg: float
    temperature_c: float | None
    force_scale: float
    required_speed_m_s: float
    thrust_lost: bool
    feasible: bool
    roller_displacement_m: float | None
    set_by: str | None
    evaluated_roller_displacement_m: float | None
    exit_speed_m_s: float | None
    peak_acceleration_g: float | None
    launch_time_s: float | None
    start_elongation: float | None
    end_elongation: float | None
    max_cord_force_n: float | None
    preload_force_n: float | None
    needed_roller_displacement_m: float | None
    violations: tuple[LimitViolation, ...] = ()
    warnings: tuple[str, ...] = ()

    @property
    def limit(self) -> str | None:
        """Name of the first limit violated (None where feasible)."""
        return self.violations[0].name if self.violations else None

    @property
    def message(self) -> str:
        if self.feasible:
            return (f"roller {self.roller_displacement_m:.4f} m: {self.exit_speed_m_s:.2f} m/s at "
                    f"{self.peak_acceleration_g:.2f} g peak")
        return "; ".join(v.message for v in self.violations)


#: Newton steps on ``s(t_F) = L`` of a trial setting's exit speed before a full simulation takes over.
END_NEWTON_STEPS = 8
#: Tolerance of that Newton iteration, relative to the stroke (the simulator's own) [-].
END_TRAVEL_RTOL = 1e-13


class _Evaluator:
    """Simulations of one case at trial roller settings (remembering each, and every launch time found)."""

    def __init__(self, design: FieldDesign, uav_mass_kg: float, temperature_c: float | None, thrust: Thrust | None):
        self.design = design
        self.uav_mass_kg = uav_mass_kg
        self.temperature_c = temperature_c
        self.thrust = thrust
        self.results: dict[float, LaunchResult | LaunchError] = {}
        self.end_speeds: dict[float, float] = {}
        self.launch_times: dict[float, float] = {}    # t_F [s] on the simulator's grid, by setting [m]
        self._end_model: tuple[NumericFunction, np.ndarray] | None = None

    def launch(self, d: float) -> Launch:
        rail = self.design.rail
        if d > rail.roller_travel_m:   # beyond the travel: only to say how much more would be needed
            rail = dataclasses.replace(rail, roller_travel_m=d)
        return self.design.launch(self.uav_mass_kg, self.temperature_c, d, self.thrust, rail)

    def remember(self, known: dict[float, LaunchResult | LaunchError]) -> None:
        """Simulations of this case made elsewhere, by setting [m]."""
        self.results.update(known)
        self.launch_times.update((k, r.launch_time_s) for k, r in known.items() if isinstance(r, LaunchResult))

    def launch_time_guess(self, d: float) -> float | None:
        """``t_F`` at ``d`` [s], interpolated (or extrapolated) through the two nearest launches that ran."""
        near = sorted(self.launch_times.items(), key=lambda item: abs(item[0] - d))[:2]
        if not near:
            return None
        (d0, t0), *rest = near
        if not rest:
            return t0
        (d1, t1), = rest
        guess = t0 + (t1 - t0) * (d - d0) / (d1 - d0)
        return guess if guess > 0 else t0

    def __call__(self, d: float) -> LaunchResult | LaunchError:
        if d not in self.results:
            try:
                result = simulate(self.launch(d), compare_without_cord_mass=False,
                                  launch_time_guess_s=self.launch_time_guess(d))
                self.launch_times[d] = result.launch_time_s
            except LaunchError as err:
                result = err
            self.results[d] = result
        return self.results[d]

    def speed(self, d: float) -> float:
        """Exit speed [m/s] at ``d`` [m]; 0 where the cradle does not reach the rail end."""
        r = self(d)
        return r.exit_speed_m_s if isinstance(r, LaunchResult) else 0.0

    def exit_speed(self, d: float) -> float:
        """:meth:`speed` of a trial setting, from the end of the fine-grid launch alone where that is sure.

        Above a setting that launched and within the cord's data, the launch at
        ``d`` launches too (more preload pulls harder at every point: see the
        module docstring), so only ``s(t_F) = L`` needs solving: Newton on
        ``t_F`` as the simulator does, to its tolerance, from the launch time
        interpolated through the nearest settings tried. Anywhere else, or
        where that iteration does not settle, a full simulation answers.
        """
        if d in self.results:
            return self.speed(d)
        if d in self.end_speeds:
            return self.end_speeds[d]
        launched = any(isinstance(r, LaunchResult) and k <= d for k, r in self.results.items())
        speed = None
        if launched and d <= self.design.roller_range().data_ceiling_m:
            speed = self._end_speed(d)
        if speed is None:
            return self.speed(d)
        self.end_speeds[d] = speed
        return speed

    def _end_speed(self, d: float) -> float | None:
        if self._end_model is None:
            launch = self.launch(d)
            slots = segment_slot(launch.cords.curve.segment_count)
            self._end_model = (end_state_function(simulate_module.DEFAULT_STEPS, slots),
                               pack_parameters(launch, slots))
        fn, p = self._end_model
        p[INDEX["roller_displacement_m"]] = d      # the only parameter a setting moves
        stroke = self.design.rail.stroke_m
        t_final = self.launch_time_guess(d)
        for _ in range(END_NEWTON_STEPS):
            travel, speed = (float(x) for x in fn(t_final, p))
            if not speed > 0:
                return None
            residual = travel - stroke
            if abs(residual) <= END_TRAVEL_RTOL * stroke:
                self.launch_times[d] = t_final
                return speed
            t_final -= residual / speed
            if not t_final > 0:
                return None
        return None


def least_setting(speed, lo: float, hi: float, speed_lo: float, speed_hi: float, required: float,
                  xtol: float = ROLLER_XTOL_M, rtol: float = SPEED_RTOL,
                  guess: tuple[float, float] | None = None) -> float:
    """Smallest ``d`` in ``(lo, hi]`` with ``speed(d) ≥ required``, for a non-decreasing ``speed``.

    Illinois regula falsi on a bracket with ``speed_lo < required ≤ speed_hi``;
    returns the bracket's upper end, so the answer always meets the speed.
    ``guess``: ``(d, slope)``, a setting near the root and the speed's slope
    there [m, m/s per m] (a Newton iteration on a coarser grid gives both):
    Newton steps from it (then secant steps through the last two trials), aimed
    just above the required speed, come first and usually end the search in
    three evaluations; each only narrows the bracket.
    """
    f_lo, f_hi = speed_lo - required, speed_hi - required
    if not (f_lo < 0 <= f_hi):
        raise ValueError("least_setting needs speed(lo) < required <= speed(hi)")
    g_lo, g_hi = f_lo, f_hi     # Illinois-weighted copies
    side = 0
    newton = guess if guess is not None and guess[1] > 0 and math.isfinite(guess[0]) else None
    previous: tuple[float, float] | None = None
    for step in range(200):
        if hi - lo <= xtol or f_hi <= rtol * required:
            break
        if newton is not None and lo < newton[0] <= hi and step < NEWTON_TRIALS:
            c = newton[0]
        else:
            newton = None
            c = (lo * g_hi - hi * g_lo) / (g_hi - g_lo)
            if not lo < c < hi or not math.isfinite(c):
                c = 0.5 * (lo + hi)
        f_c = speed(c) - required
        if newton is not None:
            # The secant of the last two trials once there are two (exact values, not the guess's slope);
            # aim at half the tolerance above the required speed: the step then lands inside it.
            slope = newton[1]
            if previous is not None and c != previous[0]:
                secant = (f_c - previous[1]) / (c - previous[0])
                slope = secant if secant > 0 and math.isfinite(secant) else slope
            previous = (c, f_c)
            newton = (c - (f_c - 0.5 * rtol * required) / slope, slope)
            side = 0
        if f_c >= 0:
            hi, f_hi, g_hi = c, f_c, f_c
            if side == 1:
                g_lo *= 0.5
            side = 1 if newton is None else 0
        else:
            lo, f_lo, g_lo = c, f_c, f_c
            if side == -1:
                g_hi *= 0.5
            side = -1 if newton is None else 0
    return hi


def _geometry_violation(design: FieldDesign, rng: RollerRange) -> LimitViolation:
    lo, hi = rng.window
    b, L, P0, dmax = design.cord_length_m, design.rail.stroke_m, design.rail.cord_path_length_m, \
        design.rail.roller_travel_m
    if L / b > hi - lo:
        return LimitViolation("elongation_window", L / b, hi - lo, "-", L / b - (hi - lo),
                              f"a {b:.3f} m cord stretches {L / b:.1%} over the {L:g} m stroke, more than the "
                              f"{hi - lo:.0%} the window [{lo:.0%}, {hi:.0%}] allows: use cords of at least "
                              f"{window_length_m((lo, hi), L):.3f} m")
    eps_home = start_strain(b, 0.0, P0)
    if eps_home > hi:
        return LimitViolation("start_elongation", eps_home, hi, "-", eps_home - hi,
                              f"with the roller at home the {b:.3f} m cords already start at {eps_home:.1%}, "
                              f"{eps_home - hi:.1%} above the {hi:.0%} window top: use cords of at least "
                              f"{length_at_start_strain_m(hi, 0.0, P0):.3f} m")
    need = rng.floor_m
    return LimitViolation("roller_travel", need, dmax, "m", need - dmax,
                          f"the cords reach the {lo:.0%} end elongation only with the roller {need:.3f} m back; "
                          f"the rail's travel is {dmax:.3f} m ({need - dmax:.3f} m short)")


def roller_setting(design: FieldDesign, uav_mass_kg: float | None = None, temperature_c: float | None = None,
                   *, thrust: Thrust | None = None, guess: tuple[float, float] | None = None,
                   guess_launch_time_s: float | None = None,
                   known: dict[float, LaunchResult | LaunchError] | None = None) -> RollerSetting:
    """The gentlest rear-roller setting for one UAV mass and temperature, or why there is none.

    Parameters
    ----------
    design : FieldDesign
        The built catapult (cords fixed).
    uav_mass_kg : float, optional
        UAV mass [kg]; default the design's.
    temperature_c : float, optional
        Cord temperature [°C]; default the design's.
    thrust : Thrust, optional
        Thrust to launch with; default the design's (``Thrust()`` for engine out).
    guess : (float, float), optional
        A setting near the one reaching the required speed and the exit speed's slope there
        [m, m/s per m] (see :func:`least_setting`); it saves simulations, never changes the answer.
    guess_launch_time_s : float, optional
        ``t_F`` at the guess's setting on the simulator's grid [s]: where the trial there starts Newton.
    known : dict, optional
        Simulations of this very case already made, by setting [m] (results or LaunchErrors).

    Returns
    -------
    RollerSetting
        The setting with its simulated performance, or the limits that forbid every setting.
    """
    m = design.uav_mass_kg if uav_mass_kg is None else float(uav_mass_kg)
    t = design.temperature_c if temperature_c is None else float(temperature_c)
    vehicle = design.vehicle_at(m, thrust)
    scale = design.force_scale(t)
    v_req = design.required_speed_m_s(m)
    a_max = design.requirements.max_acceleration_g
    rng = design.roller_range()
    lo = rng.window[0]
    thrust_lost = vehicle.thrust.static_n == 0.0 and design.vehicle.thrust.static_n > 0.0
    base = dict(uav_mass_kg=m, temperature_c=t, force_scale=scale, required_speed_m_s=v_req, thrust_lost=thrust_lost)

    if rng.empty:
        return _cell(base, False, None, None, None, None, None, (_geometry_violation(design, rng),))

    ev = _Evaluator(design, m, t, thrust)
    ev.remember(known or {})
    if guess is not None and guess_launch_time_s is not None:
        ev.launch_times.setdefault(guess[0], guess_launch_time_s)
    floor, ceiling = rng.floor_m, rng.ceiling_m
    # A known setting in the range that falls short says the floor does too (the speed rises with d).
    short = [k for k in ev.results if floor <= k <= ceiling and ev.speed(k) < v_req]
    lo = max(short, default=floor)
    v_lo = ev.speed(lo)
    if v_lo >= v_req:
        d, set_by = floor, ("end_elongation" if floor > 0 else "roller_home")
    else:
        v_ceiling = ev.speed(ceiling) if ceiling > lo else v_lo
        if v_ceiling >= v_req:
            d = least_setting(ev.exit_speed, lo, ceiling, v_lo, v_ceiling, v_req, guess=guess)
            set_by = "exit_speed"
        else:
            return _short_of_speed(design, ev, base, rng, v_ceiling, v_req, guess)

    result = ev(d)
    violations = []
    if result.peak_acceleration_g > a_max * (1 + LIMIT_RTOL):
        excess = result.peak_acceleration_g - a_max
        where = (f"the gentlest setting reaching {v_req:.2f} m/s ({d:.4f} m)" if set_by == "exit_speed" else
                 f"the least setting the {lo:.0%} window floor allows ({d:.4f} m)" if set_by == "end_elongation"
                 else "the roller at home")
        violations.append(LimitViolation(
            "peak_acceleration", result.peak_acceleration_g, a_max, "g", excess,
            f"{where} peaks at {result.peak_acceleration_g:.2f} g, {excess:.2f} g over the {a_max:g} g limit: "
            "these cords are too strong for this payload (fewer or longer cords, or a higher limit)"))
    rated = design.cord.rated_load_n
    # At lock, on the loading branch: the highest force the cords carry.
    if rated is not None and result.lock_tension_per_cord_n > rated * (1 + LIMIT_RTOL):
        excess = result.lock_tension_per_cord_n - rated
        violations.append(LimitViolation(
            "rated_load", result.lock_tension_per_cord_n, rated, "N", excess,
            f"each cord holds {result.lock_tension_per_cord_n:.0f} N at lock, {excess:.0f} N over its rated "
            f"{rated:.0f} N: more or stronger cords"))
    return _cell(base, not violations, d, set_by, result, ev.launch(d), None, tuple(violations))


def _short_of_speed(design: FieldDesign, ev: _Evaluator, base: dict, rng: RollerRange,
                    v_ceiling: float, v_req: float, guess: tuple[float, float] | None = None) -> RollerSetting:
    """The speed needs more preload than the window and travel allow: say which limit, and by how much."""
    lo, hi = rng.window
    ceiling, dmax = rng.ceiling_m, design.rail.roller_travel_m
    b, P0 = design.cord_length_m, design.rail.cord_path_length_m
    needed = None
    top = rng.data_ceiling_m
    if top > ceiling + ROLLER_XTOL_M:
        # The guess, where it reaches the speed, closes the bracket as well as the data's top would.
        upper = top
        if guess is not None and ceiling < guess[0] < top and ev.exit_speed(guess[0]) >= v_req:
            upper = guess[0]
        v_upper = ev.exit_speed(upper)
        if v_upper >= v_req:
            needed = least_setting(ev.exit_speed, ceiling, upper, v_ceiling, v_upper, v_req, guess=guess)
    violations = []
    if needed is not None:
        if needed > dmax:
            violations.append(LimitViolation(
                "roller_travel", needed, dmax, "m", needed - dmax,
                f"{v_req:.2f} m/s needs the rear roller {needed:.3f} m back; the rail's travel is {dmax:.3f} m "
                f"({needed - dmax:.3f} m short)"))
        eps0 = start_strain(b, needed, P0)
        if eps0 > hi:
            violations.append(LimitViolation(
                "start_elongation", eps0, hi, "-", eps0 - hi,
                f"the setting that reaches {v_req:.2f} m/s ({needed:.3f} m) starts the cords at {eps0:.1%}, "
                f"{eps0 - hi:.1%} above the {hi:.0%} window top"))
        if rng.ceiling_limit == "start_elongation":   # the window binds first: name it first
            violations.sort(key=lambda v: v.name != "start_elongation")
    capped_by = "the roller travel" if rng.ceiling_limit == "roller_travel" else f"the {hi:.0%} window top"
    outcome = ev(ceiling)
    reached = (f"the exit speed is {v_ceiling:.2f} m/s, {v_req - v_ceiling:.2f} m/s short of the required "
               f"{v_req:.2f} m/s" if isinstance(outcome, LaunchResult) else
               f"the cradle does not reach the rail end ({outcome.message})")
    violations.append(LimitViolation(
        "exit_speed", v_ceiling, v_req, "m/s", v_req - v_ceiling,
        f"at the strongest allowed setting ({ceiling:.3f} m, limited by {capped_by}) {reached}"
        + ("" if needed is not None else ": no setting within the cord's data reaches it; more or stronger cords")))
    result = outcome if isinstance(outcome, LaunchResult) else None
    return _cell(base, False, ceiling, None, result, ev.launch(ceiling) if result else None, needed,
                 tuple(violations))


def _cell(base: dict, feasible: bool, d: float | None, set_by: str | None, result: LaunchResult | None,
          launch: Launch | None, needed: float | None, violations: tuple[LimitViolation, ...]) -> RollerSetting:
    warnings: list[str] = []
    preload = None
    if result is not None:
        # simulate's "decelerating ... more preload would add speed" is no advice here: the speed is met
        warnings.extend(w for w in result.warnings if "decelerating" not in w)
        c = launch.cords
        preload = c.count * c.force_scale * float(c.curve.force_n(launch.end_strain))
    return RollerSetting(
        **base, feasible=feasible,
        roller_displacement_m=d if feasible else None,
        set_by=set_by if feasible else None,
        evaluated_roller_displacement_m=d,
        exit_speed_m_s=None if result is None else result.exit_speed_m_s,
        peak_acceleration_g=None if result is None else result.peak_acceleration_g,
        launch_time_s=None if result is None else result.launch_time_s,
        start_elongation=None if result is None else result.start_elongation,
        end_elongation=None if result is None else result.end_elongation,
        max_cord_force_n=None if result is None else result.max_cord_force_n,
        preload_force_n=preload,
        needed_roller_displacement_m=needed,
        violations=violations,
        warnings=tuple(warnings),
    )


@dataclass(frozen=True)
class SettingChart:
    """Rear-roller settings of one design over UAV masses × temperatures.

    Attributes
    ----------
    design : FieldDesign
        The design charted.
    uav_masses_kg : tuple of float
        Masses [kg], increasing.
    temperatures_c : tuple of float or None
        Temperatures [°C], increasing (``(None,)`` for a chart at the catalogue force).
    cells : tuple of tuple of RollerSetting
        ``cells[i][j]`` is temperature ``i``, mass ``j``.
    roller_range : RollerRange
        The settings the window and the travel allow [m].
    thrust_lost : bool
        The chart was computed with zero thrust.
    notes : tuple of str
        Assumptions (missing temperature coefficient, hysteresis neglected, ...).
    """

    design: FieldDesign
    uav_masses_kg: tuple[float, ...]
    temperatures_c: tuple[float | None, ...]
    cells: tuple[tuple[RollerSetting, ...], ...]
    roller_range: RollerRange
    thrust_lost: bool = False
    notes: tuple[str, ...] = ()

    def cell(self, uav_mass_kg: float, temperature_c: float | None) -> RollerSetting:
        """The cell at exactly this mass [kg] and temperature [°C] (values of the chart's grid)."""
        for row, t in zip(self.cells, self.temperatures_c):
            if t == temperature_c or (t is not None and temperature_c is not None and
                                      math.isclose(t, temperature_c, rel_tol=0, abs_tol=1e-9)):
                for c, m in zip(row, self.uav_masses_kg):
                    if math.isclose(m, uav_mass_kg, rel_tol=1e-12, abs_tol=1e-12):
                        return c
        raise KeyError(f"no cell at {uav_mass_kg} kg, {temperature_c} °C: the chart has masses "
                       f"{list(self.uav_masses_kg)} kg and temperatures {list(self.temperatures_c)} °C")

    def rows(self) -> list[RollerSetting]:
        """Every cell, temperature by temperature, mass increasing."""
        return [c for row in self.cells for c in row]

    @property
    def impossible(self) -> list[RollerSetting]:
        return [c for c in self.rows() if not c.feasible]

    @property
    def all_feasible(self) -> bool:
        return not self.impossible

    # -- the chart's header, as a crew reads it ---------------------------------------------------------
    @property
    def cord_id(self) -> str:
        return self.design.cord.id

    @property
    def count(self) -> int:
        return self.design.count

    @property
    def cord_length_m(self) -> float:
        """Un-stretched cord length [m]."""
        return self.design.cord_length_m

    @property
    def max_acceleration_g(self) -> float:
        """The design's acceleration limit [g]."""
        return self.design.requirements.max_acceleration_g

    @property
    def gravity_m_s2(self) -> float:
        """g of every acceleration in g [m/s²]."""
        return G

    @property
    def elongation_window(self) -> tuple[float, float]:
        """``(lo, hi)`` strain window [-]."""
        return self.roller_range.window

    @property
    def roller_range_m(self) -> RailRollerRange:
        """The settings the window and the travel allow, with the rail's travel [m]."""
        r = self.roller_range
        return RailRollerRange(r.floor_m, r.ceiling_m, r.ceiling_limit, self.design.rail.roller_travel_m)


@dataclass(frozen=True)
class RailRollerRange:
    """The roller settings a chart allows [m] (:class:`~solver.field.design.RollerRange`), and the rail's travel [m]."""

    floor_m: float
    ceiling_m: float
    ceiling_limit: str
    roller_travel_m: float


def value_grid(values: Iterable, name: str, unit: str, positive: bool, allow_none: bool = False) -> tuple:
    """Sorted distinct finite values of a list input, or a LaunchError naming the field."""
    try:
        items = list(values)
    except TypeError:
        raise invalid(name, f"must be a list of values in {unit}") from None
    if not items:
        raise invalid(name, f"needs at least one value in {unit}")
    if allow_none and items == [None]:
        return (None,)
    out = []
    for x in items:
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x) or (positive and x <= 0):
            raise invalid(name, f"every value must be a finite number{' > 0' if positive else ''} in {unit} "
                                f"(got {x!r})")
        out.append(float(x))
    return tuple(sorted(set(out)))


def setting_chart(design: FieldDesign, uav_masses_kg: Sequence[float],
                  temperatures_c: Sequence[float] | None = None, *, thrust: Thrust | None = None) -> SettingChart:
    """The rear-roller setting chart of a design over UAV masses × temperatures.

    Parameters
    ----------
    design : FieldDesign
        The built catapult; its cord, count and cord length stay fixed.
    uav_masses_kg : sequence of float
        UAV masses [kg] (sorted, duplicates dropped).
    temperatures_c : sequence of float, optional
        Cord temperatures [°C]; default the design's own (None: catalogue force).
    thrust : Thrust, optional
        Thrust for every cell (``Thrust()``: the engine-out chart); default the design's.

    Returns
    -------
    SettingChart
        (The web layer prints it as CSV and SVG.)
    """
    masses = value_grid(uav_masses_kg, "setting_chart.uav_masses_kg", "kg", positive=True)
    temps = (design.temperature_c,) if temperatures_c is None else value_grid(
        temperatures_c, "setting_chart.temperatures_c", "°C", positive=False, allow_none=True)
    if len(masses) * len(temps) > MAX_CELLS:
        raise invalid("setting_chart.uav_masses_kg", f"{len(masses)} masses × {len(temps)} temperatures is more than "
                                             f"{MAX_CELLS} cells: use coarser steps")
    for t in temps:
        design.force_scale(t)          # a temperature that makes the force non-positive fails here, by name
    cells = tuple(tuple(roller_setting(design, m, t, thrust=thrust) for m in masses) for t in temps)
    notes: list[str] = []
    for t in temps:
        notes.extend(design.cord.assumption_notes(t))
    lost = thrust is not None and thrust.static_n == 0 and design.vehicle.thrust.static_n > 0
    return SettingChart(design, masses, temps, cells, design.roller_range(), lost, tuple(dict.fromkeys(notes)))
