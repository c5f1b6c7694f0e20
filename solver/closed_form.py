"""Closed-form launch for linear cords, no aerodynamics, constant thrust (brief section 4).

The paper's eq. 14–17 (fictive cord, ``n_r = 0``) and 31–34 (real cord). With
the set's force ``F = q·(x − b) + n_r`` on the cord path length ``x`` [m]::

    x_eq = b + (m·g·(μ·cos α + sin α) − T − n_r) / q,   ω = √(q/m)
    x(t) = x_eq + (x0 − x_eq)·cos ωt
    t_F  = arccos((x0 − L − x_eq) / (x0 − x_eq)) / ω

Independent of the numerical model: a test oracle and a quick estimate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from solver.domain import G


@dataclass(frozen=True)
class ClosedFormLaunch:
    """Launch figures of the closed form. Accelerations in g = 9.81 m/s²."""

    launch_time_s: float
    exit_speed_m_s: float
    initial_acceleration_g: float
    final_acceleration_g: float
    cord_work_j: float
    thrust_work_j: float
    gravity_work_j: float
    friction_work_j: float
    kinetic_energy_j: float


def closed_form_launch(mass_kg: float, stiffness_n_per_m: float, cord_length_m: float,
                       start_path_m: float, stroke_m: float, elevation_rad: float,
                       friction_coefficient: float = 0.0, thrust_n: float = 0.0,
                       force_offset_n: float = 0.0, g: float = G) -> ClosedFormLaunch:
    """Launch of a mass [kg] pulled by a linear cord set.

    ``stiffness_n_per_m`` is the set's q [N/m] and ``force_offset_n`` its n_r
    [N] (force at zero elongation); ``start_path_m`` is x0 [m]. Raises
    ``ValueError`` when the set cannot start the mass or it stops on the rail.
    """
    if mass_kg <= 0 or stiffness_n_per_m <= 0 or stroke_m <= 0:
        raise ValueError("mass, stiffness and stroke must be positive")
    q, m, b, x0, L = stiffness_n_per_m, mass_kg, cord_length_m, start_path_m, stroke_m
    resist = m * g * (friction_coefficient * math.cos(elevation_rad) + math.sin(elevation_rad))
    x_eq = b + (resist - thrust_n - force_offset_n) / q
    amplitude = x0 - x_eq
    if amplitude <= 0:
        raise ValueError(f"the cords cannot start the mass: start path {x0} m is not beyond "
                         f"the equilibrium {x_eq:.4f} m")
    ratio = (x0 - L - x_eq) / amplitude
    if ratio < -1.0:
        raise ValueError(f"the mass stops {2 * amplitude:.4f} m along the {L} m stroke")
    omega = math.sqrt(q / m)
    t_f = math.acos(ratio) / omega
    v_f = amplitude * omega * math.sin(omega * t_f)
    x_end = x0 - L
    cord_work = q * ((x0 - b) ** 2 - (x_end - b) ** 2) / 2 + force_offset_n * L
    return ClosedFormLaunch(
        launch_time_s=t_f,
        exit_speed_m_s=v_f,
        initial_acceleration_g=amplitude * omega**2 / g,
        final_acceleration_g=amplitude * omega**2 * math.cos(omega * t_f) / g,
        cord_work_j=cord_work,
        thrust_work_j=thrust_n * L,
        gravity_work_j=m * g * L * math.sin(elevation_rad),
        friction_work_j=friction_coefficient * m * g * L * math.cos(elevation_rad),
        kinetic_energy_j=0.5 * m * v_f**2,
    )
