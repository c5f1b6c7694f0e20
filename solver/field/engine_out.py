"""Engine-out check: the exit speed of a design when the propeller gives no thrust at launch.

A UAV launched with a dead or failing engine leaves the rail on the cords'
energy alone. This check re-simulates the design at its own roller setting
with ``Thrust()`` (zero), compares the exit speed with the stall speed and
the required speed, and gives the gentlest roller setting that would still
reach the required speed without thrust (where one exists).

That setting is started from the sizing's own rail-end Newton iteration
(:meth:`solver.sizing.nlp.SizingNLP.rail_end`, here in ``(t_F, d)`` with the
cords fixed): on the NLP's grid it gives the setting where the engine-out
launch reaches the required speed, and the exit speed's slope there. The
same iteration on the simulator's fine grid then settles the setting just
above the required speed in two or three steps, and the bracketed search
(:func:`solver.field.setting_chart.least_setting`) confirms it with one
evaluation of the fine-grid launch, so the answer stays exact for the model
that reports it.

The setting search costs about as much as the rest of the check, and the
safety flags do not depend on it: ``with_setting=False`` leaves it out.

The nominal launch (with the design's thrust) is the sizing's own
verification of the design where the caller passes it (``nominal_performance``):
it is the same launch, so it is not simulated again.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

import solver.simulate as simulate_module
from catalog.curves import segment_slot
from solver.domain import G, Launch, LaunchError, Thrust
from solver.field.design import FieldDesign
from solver.field.fine_grid import rail_end_function
from solver.integrator import end_state_function
from solver.field.setting_chart import SPEED_RTOL, RollerSetting, roller_setting
from solver.forces import CORD_MASS_FRACTION, INDEX, pack_parameters
from solver.simulate import LaunchResult, simulate

#: Newton steps of the setting estimate, and the residuals (relative, on travel and speed) after which one
#: last step ends it: on the NLP's grid (only a start for the fine grid's: the two grids differ by ~1e-6),
#: then on the simulator's (whose last step lands within ~1e-12, inside the roller search's tolerance).
ESTIMATE_NEWTON_STEPS = 12
ESTIMATE_RTOL = 1e-3
FINE_RTOL = 1e-7
#: Relative agreement of a launch already simulated with the one asked for (:func:`same_launch`) [-].
SAME_LAUNCH_RTOL = 1e-12


@dataclass(frozen=True)
class EngineOutCheck:
    """Exit speed with zero thrust, against stall.

    Attributes
    ----------
    uav_mass_kg : float
    temperature_c : float or None
    roller_displacement_m : float
        The design's setting, used for both launches [m].
    exit_speed_m_s : float
        Exit speed with zero thrust [m/s]; 0 where the cradle does not reach the rail end.
    nominal_exit_speed_m_s : float or None
        Exit speed with the design's thrust [m/s] (None where that launch fails too).
    speed_loss_m_s : float or None
        ``nominal − engine-out`` [m/s].
    stall_speed_m_s, required_speed_m_s : float
        At this UAV mass [m/s].
    below_stall : bool
        Engine-out exit speed < stall speed: the UAV cannot fly off the rail.
    below_required : bool
        Engine-out exit speed < ``(1 + margin)·stall``.
    peak_acceleration_g : float or None
        Peak of the engine-out launch [g = 9.81 m/s²].
    launch_error : str or None
        ``cannot_start`` or ``stops_on_rail`` where the cords alone do not launch.
    message : str
    setting_for_required_speed : RollerSetting or None
        The gentlest roller setting reaching the required speed with zero thrust, or why none does; None where
        the check was asked without it (``with_setting=False``).
    performance : LaunchResult or None
        The engine-out launch.
    nominal_performance : LaunchResult or None
        The launch with the design's thrust (the sensitivities differentiate it).
    """

    uav_mass_kg: float
    temperature_c: float | None
    roller_displacement_m: float
    exit_speed_m_s: float
    nominal_exit_speed_m_s: float | None
    speed_loss_m_s: float | None
    stall_speed_m_s: float
    required_speed_m_s: float
    below_stall: bool
    below_required: bool
    peak_acceleration_g: float | None
    launch_error: str | None
    message: str
    setting_for_required_speed: RollerSetting | None
    performance: LaunchResult | None = None
    nominal_performance: LaunchResult | None = None


def engine_out(design: FieldDesign, uav_mass_kg: float | None = None,
               temperature_c: float | None = None, nominal_performance: LaunchResult | None = None,
               with_setting: bool = True) -> EngineOutCheck:
    """Exit speed of ``design`` at its roller setting with zero thrust, flagged against stall.

    Parameters
    ----------
    design : FieldDesign
        The design (its ``roller_displacement_m`` is used).
    uav_mass_kg : float, optional
        UAV mass [kg]; default the design's.
    temperature_c : float, optional
        Cord temperature [°C]; default the design's.
    nominal_performance : LaunchResult, optional
        The launch with the design's thrust at this mass, temperature and setting, already simulated on
        the simulator's grid (the sizing's verification of the design): reused rather than simulated
        again where it is that launch (:func:`same_launch`).
    with_setting : bool, default True
        Whether to search the gentlest setting reaching the required speed without thrust. The search costs
        about as much as the rest of the check (several fine-grid launches); the flags and the exit speed do
        not depend on it, so a caller that only needs the safety verdict leaves it out.

    Returns
    -------
    EngineOutCheck
    """
    m = design.uav_mass_kg if uav_mass_kg is None else float(uav_mass_kg)
    t = design.temperature_c if temperature_c is None else float(temperature_c)
    stall, required = design.stall_speed_at(m), design.required_speed_m_s(m)
    d = design.roller_displacement_m
    nominal_launch = design.launch(m, t)
    nominal_result = nominal_performance if same_launch(nominal_performance, nominal_launch) else None
    if nominal_result is None:
        try:
            nominal_result = simulate(nominal_launch, compare_without_cord_mass=False)
        except LaunchError:
            pass
    nominal = None if nominal_result is None else nominal_result.exit_speed_m_s
    error = None
    result = None
    launch = design.launch(m, t, thrust=Thrust())
    try:
        result = simulate(launch, compare_without_cord_mass=False,
                          launch_time_guess_s=_launch_time_without_thrust(nominal_result))
        speed = result.exit_speed_m_s
        known: LaunchResult | LaunchError = result
    except LaunchError as err:
        error, speed, known = err.reason, 0.0, err
    below_stall, below_required = speed < stall, speed < required
    setting = _setting_without_thrust(design, m, t, launch, result, known, required) if with_setting else None
    if design.vehicle.thrust.static_n == 0:
        message = "the design has no thrust: the engine-out launch is the nominal one"
    elif error is not None:
        message = f"with no thrust the cords alone do not launch the UAV ({error}): it cannot fly"
    elif below_stall:
        message = (f"with no thrust the UAV leaves the rail at {speed:.2f} m/s, {stall - speed:.2f} m/s below its "
                   f"{stall:.2f} m/s stall speed: it cannot fly")
    elif below_required:
        message = (f"with no thrust the UAV leaves the rail at {speed:.2f} m/s: above its {stall:.2f} m/s stall "
                   f"speed but {required - speed:.2f} m/s short of the required {required:.2f} m/s")
    else:
        message = (f"with no thrust the UAV still leaves the rail at {speed:.2f} m/s, above the required "
                   f"{required:.2f} m/s")
    if below_required and setting is not None:
        message += (f"; roller {setting.roller_displacement_m:.3f} m would reach it without thrust"
                    if setting.feasible else f"; no roller setting reaches it without thrust ({setting.message})")
    return EngineOutCheck(
        uav_mass_kg=m, temperature_c=t, roller_displacement_m=d, exit_speed_m_s=speed,
        nominal_exit_speed_m_s=nominal, speed_loss_m_s=None if nominal is None else nominal - speed,
        stall_speed_m_s=stall, required_speed_m_s=required, below_stall=below_stall, below_required=below_required,
        peak_acceleration_g=None if result is None else result.peak_acceleration_g, launch_error=error,
        message=message, setting_for_required_speed=setting, performance=result,
        nominal_performance=nominal_result)


def _setting_without_thrust(design: FieldDesign, uav_mass_kg: float, temperature_c: float | None, launch: Launch,
                            result: LaunchResult | None, known: LaunchResult | LaunchError,
                            required_speed_m_s: float) -> RollerSetting:
    """The gentlest setting reaching ``required_speed_m_s`` with zero thrust, started from :func:`setting_estimate`
    where the engine-out launch at the design's setting ran (``result``)."""
    estimate = None if result is None else setting_estimate(launch, result.launch_time_s, required_speed_m_s,
                                                            design.roller_range().data_ceiling_m)
    return roller_setting(design, uav_mass_kg, temperature_c, thrust=Thrust(),
                          guess=None if estimate is None else estimate[:2],
                          guess_launch_time_s=None if estimate is None else estimate[2],
                          known={design.roller_displacement_m: known})


def _launch_time_without_thrust(nominal: LaunchResult | None) -> float | None:
    """A start for Newton on ``t_F`` of the engine-out launch [s]: the nominal time, stretched by the speed lost
    with the thrust's work (``½·m_eff·Δ(v²)``, the other works taken as equal). None without a nominal launch."""
    if nominal is None:
        return None
    v2 = nominal.exit_speed_m_s ** 2 - 2.0 * nominal.energy.thrust_work_j / nominal.effective_mass_kg
    return nominal.launch_time_s * nominal.exit_speed_m_s / math.sqrt(v2) if v2 > 0 else nominal.launch_time_s


def same_launch(result: LaunchResult | None, launch: Launch) -> bool:
    """Whether ``result`` can stand for :func:`~solver.simulate.simulate` of ``launch`` on the simulator's grid.

    The sizing builds its launches from the same request (the same vehicle, rail,
    cords and setting), so its verification of a design is this launch; the
    grid, the elongations, the moving mass, the stored energy and the work
    against gravity it reports must agree to rounding (1e-12 relative), else
    it is simulated again.
    """
    if result is None or len(result.trajectory.time_s) != simulate_module.DEFAULT_STEPS + 1:
        return False
    cords = launch.cords
    fraction = CORD_MASS_FRACTION if launch.include_cord_mass else 0.0
    stored = cords.count * cords.length_m * cords.force_scale * cords.curve.work_per_unit_length_n(
        launch.end_strain, launch.start_strain)
    pairs = ((result.start_elongation, launch.start_strain), (result.end_elongation, launch.end_strain),
             (result.effective_mass_kg, launch.vehicle.mass_kg + fraction * cords.cords_mass_kg),
             (result.stored_energy_j, stored),
             (result.energy.gravity_work_j, launch.vehicle.mass_kg * G * launch.rail.stroke_m
              * math.sin(launch.rail.elevation_rad)))
    return all(abs(a - b) <= SAME_LAUNCH_RTOL * max(abs(b), 1e-300) for a, b in pairs)


def setting_estimate(launch: Launch, launch_time_s: float, required_speed_m_s: float,
                     top_m: float) -> tuple[float, float, float | None] | None:
    """The roller setting at which ``launch`` reaches ``required_speed_m_s``, the exit speed's slope there and,
    where it is from the simulator's own grid, the launch time there [m, m/s per m, s]; None where the
    iteration does not settle.

    The sizing's rail-end conditions ``s(t_F) = L`` and ``v(t_F) = required``
    (:meth:`~solver.sizing.nlp.SizingNLP.rail_end`) are solved by Newton in
    ``(t_F, d)`` from the launch's own setting and time, with ``d`` kept in
    ``[0, top_m]``, on the NLP's grid (cheap, close); then the same iteration
    on the simulator's grid (:func:`~solver.field.fine_grid.rail_end_function`) settles the
    setting where ``v(t_F)`` is just above the required speed, half the
    roller search's tolerance (:data:`~solver.field.setting_chart.SPEED_RTOL`),
    in two or three steps: the search then confirms it with one evaluation.
    Where that second iteration does not settle, the NLP grid's setting is
    the estimate (launch time None). The slope is ``dv/dd`` along
    ``s(t_F) = L`` (implicit function).
    """
    from solver.sizing.nlp import EXTRA, EXTRA_PARAMETERS, segment_slots_for, sizing_nlp

    slots = segment_slots_for(launch.cords.curve.segment_count)
    nlp = sizing_nlp(slots)
    p_launch = pack_parameters(launch, slots)
    extra = np.zeros(len(EXTRA_PARAMETERS))
    extra[EXTRA["required_speed_m_s"]] = required_speed_m_s
    b = launch.cords.length_m

    def coarse(t_final: float, d: float, jacobian: bool):
        ends, jac, _ = nlp.rail_end(np.array([b, d, t_final, 0.0]), p_launch, extra, free="roller_displacement_m")
        return ends, jac

    estimate = _rail_end_newton(coarse, launch.roller_displacement_m, launch_time_s, top_m, ESTIMATE_RTOL,
                                required_speed_m_s)
    if estimate is None:
        return None
    fine_slots = segment_slot(launch.cords.curve.segment_count)
    with_jacobian = rail_end_function(simulate_module.DEFAULT_STEPS, fine_slots)
    end_only = end_state_function(simulate_module.DEFAULT_STEPS, fine_slots)
    p_fine = pack_parameters(launch, fine_slots)
    stroke = launch.rail.stroke_m
    target = required_speed_m_s * (1.0 + 0.5 * SPEED_RTOL)

    def fine(t_final: float, d: float, jacobian: bool):
        p_fine[INDEX["roller_displacement_m"]] = d
        if not jacobian:
            travel, speed = (float(x) for x in end_only(t_final, p_fine))
            return np.array([(travel - stroke) / stroke, speed - target]), None
        ends, jac = (np.asarray(x) for x in with_jacobian(t_final, p_fine))
        ends = ends.ravel()
        ends[1] -= target
        return ends, jac

    # The grids differ by ~1e-6, so the Jacobian at the NLP grid's setting serves every later step (a chord
    # iteration, each step ~1e-6 of the last): the steps after the first evaluate the launch's end alone.
    settled = _rail_end_newton(fine, estimate[0], estimate[2], top_m, FINE_RTOL, required_speed_m_s, chord=True)
    return settled if settled is not None else (estimate[0], estimate[1], None)


def _rail_end_newton(rail_end, d: float, t_final: float, top_m: float, rtol: float, required_speed_m_s: float,
                     chord: bool = False) -> tuple[float, float, float] | None:
    """Newton in ``(t_F, d)`` on ``rail_end(t_F, d, jacobian) -> ((s − L)/L, v − target), Jacobian in (t_F, d)``,
    ``d`` kept in ``[0, top_m]``: ``(d, dv/dd along s = L, t_F)``.

    Once both residuals are within ``rtol`` (of 1 and of the required speed),
    the last Newton step is taken and its point returned without evaluating
    it: Newton converges quadratically, so that point is within about
    ``rtol²``, and whoever uses it evaluates it anyway. ``chord``: the first
    point's Jacobian is kept for every step (``rail_end`` is asked for it
    only there), for a start already close to the root.
    """
    jac = None
    for _ in range(ESTIMATE_NEWTON_STEPS):
        ends, new_jac = rail_end(t_final, d, jac is None or not chord)
        jac = jac if new_jac is None else new_jac
        if not (np.all(np.isfinite(jac)) and np.all(np.isfinite(ends))) or jac[0, 0] == 0:
            return None
        slope = float(jac[1, 1] - jac[1, 0] * jac[0, 1] / jac[0, 0])
        try:
            step = np.linalg.solve(jac, -ends)
        except np.linalg.LinAlgError:
            return None
        settled = abs(ends[0]) <= rtol and abs(ends[1]) <= rtol * required_speed_m_s
        t_final += float(step[0])
        d = min(max(d + float(step[1]), 0.0), top_m)
        if not t_final > 0:
            return None
        if settled:
            return (float(d), slope, float(t_final)) if slope > 0 else None
    return None
