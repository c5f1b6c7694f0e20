"""What a launch did: the ``performance`` block of simulations and designs."""

from __future__ import annotations

from app.schemas.base import ResponseModel, quantity


class EnergyBalance(ResponseModel):
    """The paper's work–energy check (eq. 18–23): cord + thrust work = kinetic + gravity + friction + drag
    (+ the cords' own kinetic energy)."""

    cord_work_j: float = quantity(description="Work the cords release over the stroke", unit="J")
    thrust_work_j: float = quantity(description="Work of the propeller thrust", unit="J")
    gravity_work_j: float = quantity(description="Work against gravity (m·g·L·sin α)", unit="J")
    friction_work_j: float = quantity(description="Work against cradle friction", unit="J")
    drag_work_j: float = quantity(description="Work against aerodynamic drag", unit="J")
    kinetic_energy_j: float = quantity(description="Kinetic energy of UAV and cradle at the rail end", unit="J")
    cord_kinetic_energy_j: float = quantity(description="Kinetic energy of the moving cords (m_cords·v²/6)",
                                            unit="J")
    relative_residual: float = quantity(description="|supplied − spent| / supplied; tiny for a correct "
                                                    "integration", unit="-")


class Performance(ResponseModel):
    """Figures of one launch, all from the solver's integration (accelerations in g = 9.81 m/s²)."""

    exit_speed_m_s: float = quantity(description="Speed at the rail end", unit="m/s")
    launch_time_s: float = quantity(description="Time from release to the rail end", unit="s")
    initial_acceleration_g: float = quantity(description="Acceleration at release (the paper's initial jerk)",
                                             unit="g")
    final_acceleration_g: float = quantity(description="Acceleration just before the damper", unit="g")
    peak_acceleration_g: float = quantity(description="Largest acceleration along the stroke", unit="g")
    start_elongation: float = quantity(description="Cord strain at the locked start", unit="-")
    end_elongation: float = quantity(description="Cord strain at the rail end", unit="-")
    max_cord_force_n: float = quantity(description="Largest force of one cord", unit="N")
    stored_energy_j: float = quantity(description="Work the cords release over the stroke on the branch the "
                                                  "launch runs on", unit="J")
    lift_off_before_rail_end: bool = quantity(description="True when lift exceeds weight before the rail end")
    lift_off_travel_m: float | None = quantity(None, description="Travel at which the UAV lifts off the cradle",
                                               unit="m")
    effective_mass_kg: float = quantity(description="UAV + cradle + a third of the cords' mass where cord mass "
                                                    "is included", unit="kg")
    cords_mass_kg: float = quantity(description="Mass of all the cords", unit="kg")
    cord_mass_included: bool = quantity(description="Whether the cords' mass was accelerated in the model")
    exit_speed_without_cord_mass_m_s: float | None = quantity(
        None, description="Exit speed of the same launch with cord mass neglected (the paper's Assumption 2)",
        unit="m/s")
    energy: EnergyBalance
    warnings: list[str] = quantity([], description="What the solver noticed about this launch")


class DesignPerformance(Performance):
    required_speed_m_s: float = quantity(description="(1 + speed_margin) × stall speed", unit="m/s")
