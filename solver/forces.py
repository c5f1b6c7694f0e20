"""The force model along the rail (brief section 2): the one definition of the physics.

Everything here is written once in CasADi symbols. The simulator evaluates it
through compiled CasADi functions and the sizing NLP differentiates the very
same expressions, so the two cannot drift apart.

Positive is the launch direction. With ``s`` the cradle travel [m] and ``v``
its speed [m/s]::

    m_eff · dv/dt = n·F1(ε(s)) + T(v) − m·g·sin α − μ·N(v) − Rx(v)
    N(v) = max(m·g·cos α − Rz(v), 0)
    ε(s) = (P0 + 2·d − s − b) / b
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from catalog.curves import curve_parameter_count, piecewise_cubic_symbolic
from solver.domain import G, Launch

#: Scalar parameters of the force model, in the order of the parameter vector.
#: The curve's coefficients follow them.
SCALAR_PARAMETERS = (
    "mass_kg",                 # UAV + cradle [kg]
    "gravity_m_s2",            # [m/s²]
    "elevation_rad",           # rail elevation [rad]
    "friction_coefficient",    # Coulomb, on the normal force [-]
    "air_density_kg_m3",
    "wing_area_m2",
    "drag_coefficient",
    "lift_coefficient",
    "thrust_static_n",         # T(0) [N]
    "thrust_slope_n_per_m_s",  # T0 / v_zero [N/(m/s)], 0 for constant thrust
    "cord_count",              # n [-]
    "cord_length_m",           # b [m]
    "roller_displacement_m",   # d [m]
    "cord_path_length_m",      # P0 [m]
    "stroke_m",                # L [m]
    "cord_mass_kg_per_m",
    "cord_mass_fraction",      # 1/3 with the cord-mass correction, 0 without
    "force_scale",             # temperature × ageing factor on F1 [-]
)
INDEX = {name: i for i, name in enumerate(SCALAR_PARAMETERS)}

#: Fraction of the cords' mass that moves with the cradle: a uniformly
#: stretched cord fixed at one end carries kinetic energy m_cords·v²/6.
CORD_MASS_FRACTION = 1.0 / 3.0


def parameter_count(segment_slots: int) -> int:
    return len(SCALAR_PARAMETERS) + curve_parameter_count(segment_slots)


def pack_parameters(launch: Launch, segment_slots: int) -> np.ndarray:
    """Numeric parameter vector of ``launch`` for a model with ``segment_slots`` curve segments."""
    v, r, c = launch.vehicle, launch.rail, launch.cords
    scalars = {
        "mass_kg": v.mass_kg,
        "gravity_m_s2": G,
        "elevation_rad": r.elevation_rad,
        "friction_coefficient": v.friction_coefficient,
        "air_density_kg_m3": v.air_density_kg_m3,
        "wing_area_m2": v.wing_area_m2,
        "drag_coefficient": v.drag_coefficient,
        "lift_coefficient": v.lift_coefficient,
        "thrust_static_n": v.thrust.static_n,
        "thrust_slope_n_per_m_s": v.thrust.slope_n_per_m_s,
        "cord_count": float(c.count),
        "cord_length_m": c.length_m,
        "roller_displacement_m": launch.roller_displacement_m,
        "cord_path_length_m": r.cord_path_length_m,
        "stroke_m": r.stroke_m,
        "cord_mass_kg_per_m": c.mass_kg_per_m,
        "cord_mass_fraction": CORD_MASS_FRACTION if launch.include_cord_mass else 0.0,
        "force_scale": c.force_scale,
    }
    head = np.array([scalars[name] for name in SCALAR_PARAMETERS], dtype=float)
    return np.concatenate([head, c.curve.parameter_vector(segment_slots)])


@dataclass
class Forces:
    """Force components [N] (and the derived quantities) at one state, as CasADi expressions."""

    strain: ca.SX
    cord_force_per_cord_n: ca.SX
    cord_n: ca.SX
    thrust_n: ca.SX
    gravity_n: ca.SX
    normal_n: ca.SX
    friction_n: ca.SX
    drag_n: ca.SX
    effective_mass_kg: ca.SX
    rest_mass_kg: ca.SX

    @property
    def net_n(self):
        return self.cord_n + self.thrust_n - self.gravity_n - self.friction_n - self.drag_n

    @property
    def acceleration_m_s2(self):
        return self.net_n / self.effective_mass_kg

    @property
    def release_acceleration_m_s2(self):
        """Acceleration the instant the lock opens [m/s²]: net force over the UAV + cradle alone.

        The cords are at rest then and join the motion only as the release wave
        runs down them, so the lumped ``m_eff`` (an average over the stroke)
        under-states the first acceleration; a peak limit is checked against this.
        """
        return self.net_n / self.rest_mass_kg


def strain_at(travel_m, p):
    """Cord strain ε [-] at cradle travel ``travel_m`` [m]."""
    b = p[INDEX["cord_length_m"]]
    path = p[INDEX["cord_path_length_m"]] + 2.0 * p[INDEX["roller_displacement_m"]] - travel_m
    return (path - b) / b


def effective_mass(p):
    """UAV + cradle + the moving share of the cords [kg]."""
    cords_mass = p[INDEX["cord_count"]] * p[INDEX["cord_length_m"]] * p[INDEX["cord_mass_kg_per_m"]]
    return p[INDEX["mass_kg"]] + p[INDEX["cord_mass_fraction"]] * cords_mass


def forces_at(travel_m, speed_m_s, p, segment_slots: int) -> Forces:
    """All force components at cradle travel [m] and speed [m/s] for parameter vector ``p``."""
    P = {name: p[i] for i, name in enumerate(SCALAR_PARAMETERS)}
    curve_p = p[len(SCALAR_PARAMETERS):]
    strain = strain_at(travel_m, p)
    per_cord = P["force_scale"] * piecewise_cubic_symbolic(strain, curve_p, segment_slots)
    dynamic_pressure = 0.5 * P["air_density_kg_m3"] * speed_m_s**2 * P["wing_area_m2"]
    weight = P["mass_kg"] * P["gravity_m_s2"]
    lift = dynamic_pressure * P["lift_coefficient"]
    normal = ca.fmax(weight * ca.cos(P["elevation_rad"]) - lift, 0.0)
    return Forces(
        strain=strain,
        cord_force_per_cord_n=per_cord,
        cord_n=P["cord_count"] * per_cord,
        thrust_n=P["thrust_static_n"] - P["thrust_slope_n_per_m_s"] * speed_m_s,
        gravity_n=weight * ca.sin(P["elevation_rad"]),
        normal_n=normal,
        friction_n=P["friction_coefficient"] * normal,
        drag_n=dynamic_pressure * P["drag_coefficient"],
        effective_mass_kg=effective_mass(p),
        rest_mass_kg=P["mass_kg"],
    )
