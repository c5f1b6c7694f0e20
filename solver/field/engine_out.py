"""Engine-out check: the exit speed of a design when the propeller gives no thrust at launch.

A UAV launched with a dead or failing engine leaves the rail on the cords'
energy alone. This check re-simulates the design at its own roller setting
with ``Thrust()`` (zero), compares the exit speed with the stall speed and
the required speed, and gives the gentlest roller setting that would still
reach the required speed without thrust (where one exists).
"""

from __future__ import annotations

from dataclasses import dataclass

from solver.domain import LaunchError, Thrust
from solver.field.design import FieldDesign
from solver.field.setting_chart import RollerSetting, roller_setting
from solver.simulate import LaunchResult, simulate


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
    setting_for_required_speed : RollerSetting
        The gentlest roller setting reaching the required speed with zero thrust, or why none does.
    performance : LaunchResult or None
        The engine-out launch.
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
    setting_for_required_speed: RollerSetting
    performance: LaunchResult | None = None

    def to_dict(self) -> dict:
        out = {k: v for k, v in self.__dict__.items() if k not in ("performance", "setting_for_required_speed")}
        out["setting_for_required_speed"] = self.setting_for_required_speed.to_dict()
        return out


def engine_out(design: FieldDesign, uav_mass_kg: float | None = None,
               temperature_c: float | None = None) -> EngineOutCheck:
    """Exit speed of ``design`` at its roller setting with zero thrust, flagged against stall.

    Parameters
    ----------
    design : FieldDesign
        The design (its ``roller_displacement_m`` is used).
    uav_mass_kg : float, optional
        UAV mass [kg]; default the design's.
    temperature_c : float, optional
        Cord temperature [°C]; default the design's.

    Returns
    -------
    EngineOutCheck
    """
    m = design.uav_mass_kg if uav_mass_kg is None else float(uav_mass_kg)
    t = design.temperature_c if temperature_c is None else float(temperature_c)
    stall, required = design.stall_speed_at(m), design.required_speed_m_s(m)
    d = design.roller_displacement_m
    try:
        nominal = simulate(design.launch(m, t), compare_without_cord_mass=False).exit_speed_m_s
    except LaunchError:
        nominal = None
    error = None
    result = None
    try:
        result = simulate(design.launch(m, t, thrust=Thrust()), compare_without_cord_mass=False)
        speed = result.exit_speed_m_s
    except LaunchError as err:
        error, speed = err.reason, 0.0
    below_stall, below_required = speed < stall, speed < required
    setting = roller_setting(design, m, t, thrust=Thrust())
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
    if below_required:
        message += (f"; roller {setting.roller_displacement_m:.3f} m would reach it without thrust"
                    if setting.feasible else f"; no roller setting reaches it without thrust ({setting.message})")
    return EngineOutCheck(
        uav_mass_kg=m, temperature_c=t, roller_displacement_m=d, exit_speed_m_s=speed,
        nominal_exit_speed_m_s=nominal, speed_loss_m_s=None if nominal is None else nominal - speed,
        stall_speed_m_s=stall, required_speed_m_s=required, below_stall=below_stall, below_required=below_required,
        peak_acceleration_g=None if result is None else result.peak_acceleration_g, launch_error=error,
        message=message, setting_for_required_speed=setting, performance=result)
