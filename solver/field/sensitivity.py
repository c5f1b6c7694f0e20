"""Sensitivities of a design: how exit speed and peak acceleration move with each physical input.

The derivatives come from CasADi's automatic differentiation of the very
RK4 function :func:`solver.simulate.simulate` evaluates
(:func:`solver.integrator.launch_function` over
:func:`solver.integrator.trajectory_expressions`, same step count), so they
are the exact derivatives of the reported figures, not of a model of them.
Only the three figures used (end travel, end speed, the acceleration at the
peak's grid point) are differentiated.

The launch time is implicit: ``t_F`` solves ``s(t_F, θ) = L``. By the
implicit function theorem

    dt_F/dθ = −(∂s/∂θ) / (∂s/∂t_F)
    dv_F/dθ = ∂v/∂θ + (∂v/∂t_F)·dt_F/dθ

and for the peak acceleration, the grid point ``i*`` where the peak lies
(``a_i`` is evaluated at ``t = i·t_F/N``):

    da_peak/dθ = ∂a_i*/∂θ + (∂a_i*/∂t_F)·dt_F/dθ

(valid while the peak stays at that grid point, which holds for small
changes; at release, ``i* = 0``, ``a_0`` does not depend on ``t_F``).

Inputs (``θ``) and the parameters they move (:data:`solver.forces.SCALAR_PARAMETERS`):

============================  =======  ====================================================
name                          unit     parameters moved (per unit of the input)
============================  =======  ====================================================
``mass_kg``                   kg       ``mass_kg`` (UAV + cradle; the cords' mass is apart)
``elevation_deg``             deg      ``elevation_rad`` by π/180
``friction_coefficient``      \\-       ``friction_coefficient``
``thrust_static_n``           N        ``thrust_static_n``, and ``thrust_slope_n_per_m_s`` by
                                       1/v₀ (the zero-thrust speed v₀ held)
``drag_coefficient``          \\-       ``drag_coefficient``
``force_scale``               \\-       ``force_scale`` (cord stiffness: every cord force)
``roller_displacement_m``     m        ``roller_displacement_m``
``temperature_c``             °C       ``force_scale`` by derating × coefficient (only where
                                       the cord has a temperature coefficient)
============================  =======  ====================================================

Elasticities are ``(dy/dθ)·θ/y`` [-]: the relative change of the output per
relative change of the input. They are None where the input is 0 and for
temperature (°C is not a ratio scale).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

import solver.simulate as simulate_module
from catalog.curves import segment_slot
from solver.domain import G
from solver.field.design import FieldDesign
from solver.integrator import symbolic_launch
from solver.numeric_function import NumericFunction
from solver.forces import INDEX, pack_parameters
from solver.per_thread import per_thread
from solver.simulate import simulate

#: The parameters differentiated, in the order of the Jacobian's columns (after t_F).
PARAMETERS = ("mass_kg", "elevation_rad", "friction_coefficient", "thrust_static_n", "thrust_slope_n_per_m_s",
              "drag_coefficient", "force_scale", "roller_displacement_m")

#: (name, description, unit) of every physical input reported.
INPUTS = (
    ("mass_kg", "UAV + cradle mass", "kg"),
    ("elevation_deg", "rail elevation angle", "deg"),
    ("friction_coefficient", "cradle friction coefficient", "-"),
    ("thrust_static_n", "static thrust (zero-thrust speed held)", "N"),
    ("drag_coefficient", "drag coefficient", "-"),
    ("force_scale", "cord stiffness (factor on every cord force)", "-"),
    ("roller_displacement_m", "rear-roller setting", "m"),
    ("temperature_c", "cord temperature", "°C"),
)


@dataclass(frozen=True)
class Sensitivity:
    """Derivatives of the launch with respect to one physical input.

    Attributes
    ----------
    name : str
        Input name (see the module docstring).
    description : str
    unit : str
        The input's unit (``kg``, ``deg``, ``-``, ``N``, ``m``, ``°C``).
    value : float
        The input's value in the design [unit].
    exit_speed_per_unit : float
        dv_F/dθ [m/s per unit].
    peak_acceleration_g_per_unit : float
        d(peak a)/dθ [g per unit], g = 9.81 m/s².
    launch_time_s_per_unit : float
        dt_F/dθ [s per unit].
    exit_speed_elasticity : float or None
        (dv_F/dθ)·θ/v_F [-].
    peak_acceleration_elasticity : float or None
        (d peak/dθ)·θ/peak [-].
    """

    name: str
    description: str
    unit: str
    value: float
    exit_speed_per_unit: float
    peak_acceleration_g_per_unit: float
    launch_time_s_per_unit: float
    exit_speed_elasticity: float | None
    peak_acceleration_elasticity: float | None


@dataclass(frozen=True)
class SensitivityReport:
    """Sensitivities of one launch.

    Attributes
    ----------
    exit_speed_m_s, peak_acceleration_g, launch_time_s : float
        The launch itself (from :func:`solver.simulate.simulate`).
    peak_time_s : float
        When the peak occurs [s] (0: at release).
    inputs : tuple of Sensitivity
    n_steps : int
        RK4 steps differentiated (the simulator's).
    warnings : tuple of str
    """

    exit_speed_m_s: float
    peak_acceleration_g: float
    launch_time_s: float
    peak_time_s: float
    inputs: tuple[Sensitivity, ...]
    n_steps: int
    warnings: tuple[str, ...] = ()

    def __getitem__(self, name: str) -> Sensitivity:
        for s in self.inputs:
            if s.name == name:
                return s
        raise KeyError(f"no sensitivity {name!r}; have {[s.name for s in self.inputs]}")

    def names(self) -> list[str]:
        return [s.name for s in self.inputs]

    @property
    def gravity_m_s2(self) -> float:
        """The g the accelerations are in [m/s²]."""
        return G


@per_thread
def sensitivity_function(n_steps: int, segment_slots: int, peak_at_release: bool = True) -> NumericFunction:
    """``(t_F, p, w) -> ∂[s(t_F), v(t_F), Σ w_i·a_i]/∂[t_F, p[PARAMETERS]]``, a 3 × (1 + len(PARAMETERS)) matrix.

    The simulator's own :func:`solver.integrator.launch_function`, called on
    symbols (:func:`solver.integrator.symbolic_launch`), is
    differentiated, so the derivatives are those of the exact expressions it
    evaluates. Only the rows the sensitivities use are differentiated, not
    every grid output in every direction: ``w`` picks the peak's grid point.
    With ``peak_at_release`` the third row is the release's acceleration
    alone (``w`` is ignored): it does not depend on the trajectory, so its
    derivative costs next to nothing and the whole is about two thirds of the
    general case. Cached per thread and structure.
    """
    t_final, p, out = symbolic_launch(n_steps, segment_slots)
    weights = ca.SX.sym("peak_weights", n_steps + 1)
    inputs = ca.vertcat(t_final, *[p[INDEX[name]] for name in PARAMETERS])
    ends = ca.vertcat(out["travel_m"][-1], out["speed_m_s"][-1])
    name = f"launch_sensitivities_{n_steps}_{segment_slots}" + ("_release" if peak_at_release else "")
    if peak_at_release:
        # Two Jacobians: the release's row would otherwise cost a sweep of the whole launch.
        release = ca.Function("release", [t_final, p], [ca.jacobian(out["acceleration_m_s2"][0], inputs)])
        ends_jacobian = ca.Function("ends", [t_final, p], [ca.jacobian(ends, inputs)])
        jacobian = ca.vertcat(ends_jacobian(t_final, p), release(t_final, p))
        return NumericFunction(ca.Function(name, [t_final, p, weights], [jacobian], ["t_final", "p", "peak_weights"],
                                           ["jacobian"]))
    rows = ca.vertcat(ends, ca.dot(weights, out["acceleration_m_s2"]))
    return NumericFunction(ca.Function(name, [t_final, p, weights], [ca.jacobian(rows, inputs)],
                                       ["t_final", "p", "peak_weights"], ["jacobian"]))


def _jacobians(n_steps: int, segment_slots: int, t_final: float, p: np.ndarray, i_peak: int):
    """∂/∂[t_F, p[PARAMETERS]] of the end travel, the end speed and the acceleration at grid point ``i_peak``."""
    weights = np.zeros(n_steps + 1)
    weights[i_peak] = 1.0
    jac = np.asarray(sensitivity_function(n_steps, segment_slots, i_peak == 0)(t_final, p, weights))
    return jac[0], jac[1], jac[2]


def sensitivities(design: FieldDesign, uav_mass_kg: float | None = None, temperature_c: float | None = None,
                  n_steps: int | None = None, launch_result=None) -> SensitivityReport:
    """Derivatives of exit speed and peak acceleration with respect to each physical input.

    Parameters
    ----------
    design : FieldDesign
        The design, at its roller setting.
    uav_mass_kg : float, optional
        UAV mass [kg]; default the design's.
    temperature_c : float, optional
        Cord temperature [°C]; default the design's.
    n_steps : int, optional
        RK4 steps; default the simulator's (:data:`solver.simulate.DEFAULT_STEPS`).
    launch_result : LaunchResult, optional
        This very launch already simulated on ``n_steps`` steps (without the cord-mass comparison),
        e.g. the engine-out check's nominal launch: saves simulating it again.

    Returns
    -------
    SensitivityReport
        Per unit and relative (elasticities). Raises :class:`~solver.domain.LaunchError`
        where the design does not launch.
    """
    steps = simulate_module.DEFAULT_STEPS if n_steps is None else int(n_steps)
    launch = design.launch(uav_mass_kg, temperature_c)
    result = launch_result
    if result is None or len(result.trajectory.time_s) != steps + 1:
        result = simulate(launch, n_steps=steps, compare_without_cord_mass=False)
    slots = segment_slot(launch.cords.curve.segment_count)
    p = pack_parameters(launch, slots)
    tf = result.launch_time_s
    accel = result.trajectory.acceleration_g
    i_peak = int(np.argmax(accel))
    j_s, j_v, j_a = _jacobians(steps, slots, tf, p, i_peak)
    dtf = -j_s[1:] / j_s[0]                      # dt_F/dp, from s(t_F, p) = L
    dv = j_v[1:] + j_v[0] * dtf
    da = (j_a[1:] + j_a[0] * dtf) / G

    vehicle, t = launch.vehicle, (design.temperature_c if temperature_c is None else temperature_c)
    col = {name: i for i, name in enumerate(PARAMETERS)}
    thrust = vehicle.thrust
    slope_per_static = 0.0 if thrust.zero_thrust_speed_m_s is None else 1.0 / thrust.zero_thrust_speed_m_s
    directions = {        # d(parameters)/d(input), as {parameter: factor}
        "mass_kg": ({"mass_kg": 1.0}, vehicle.mass_kg),
        "elevation_deg": ({"elevation_rad": math.pi / 180.0}, math.degrees(launch.rail.elevation_rad)),
        "friction_coefficient": ({"friction_coefficient": 1.0}, vehicle.friction_coefficient),
        "thrust_static_n": ({"thrust_static_n": 1.0, "thrust_slope_n_per_m_s": slope_per_static}, thrust.static_n),
        "drag_coefficient": ({"drag_coefficient": 1.0}, vehicle.drag_coefficient),
        "force_scale": ({"force_scale": 1.0}, launch.cords.force_scale),
        "roller_displacement_m": ({"roller_displacement_m": 1.0}, launch.roller_displacement_m),
    }
    coefficient = design.cord.temperature_coefficient_per_k
    if coefficient is not None and t is not None:
        directions["temperature_c"] = ({"force_scale": design.derating * coefficient}, t)
    v_f, peak = result.exit_speed_m_s, result.peak_acceleration_g
    out = []
    for name, description, unit in INPUTS:
        if name not in directions:
            continue
        factors, value = directions[name]
        ds_v = sum(f * dv[col[k]] for k, f in factors.items())
        ds_a = sum(f * da[col[k]] for k, f in factors.items())
        ds_t = sum(f * dtf[col[k]] for k, f in factors.items())
        ratio = name != "temperature_c" and value != 0.0
        out.append(Sensitivity(
            name=name, description=description, unit=unit, value=float(value),
            exit_speed_per_unit=float(ds_v), peak_acceleration_g_per_unit=float(ds_a),
            launch_time_s_per_unit=float(ds_t),
            exit_speed_elasticity=float(ds_v * value / v_f) if ratio else None,
            peak_acceleration_elasticity=float(ds_a * value / peak) if ratio and peak != 0 else None))
    warnings = []
    if result.lift_off_before_rail_end:
        warnings.append("the UAV lifts off the cradle on the rail: friction has a kink there, derivatives are "
                        "one-sided in mass, angle, lift and speed")
    if coefficient is None and t is not None:
        warnings.append(f"cord {design.cord.id}: no temperature coefficient is known, so no temperature "
                        "sensitivity is given (use force_scale: the relative change of cord force)")
    if 0 < i_peak < len(accel) - 1 and abs(accel[i_peak] - max(accel[i_peak - 1], accel[i_peak + 1])) < 1e-6:
        warnings.append("the peak acceleration is nearly tied between grid points: its derivative may jump")
    return SensitivityReport(v_f, peak, tf, float(result.trajectory.time_s[i_peak]), tuple(out), steps,
                             tuple(warnings))
