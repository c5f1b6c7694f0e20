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
    peak_acceleration_g: float = quantity(description="Largest acceleration along the stroke, the release's included",
                                          unit="g")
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
    # Figures added later than the rest: null in cases stored before them.
    release_acceleration_g: float | None = quantity(
        None, description="Acceleration the instant the lock opens: net force over the UAV + cradle alone (the "
                          "cords are at rest then and join the motion as the release wave runs down them). The peak "
                          "is at least this, and the acceleration limit is checked against it", unit="g")
    lock_tension_per_cord_n: float | None = quantity(
        None, description="Tension of ONE cord at lock, on the loading branch: what a tension gauge reads after "
                          "winching", unit="N")
    lock_tension_total_n: float | None = quantity(
        None, description="Tension of the whole set at lock (count × the per-cord figure), loading branch", unit="N")
    rear_carriage_load_n: float | None = quantity(
        None, description="Load on the rear-roller carriage at lock: both legs of every cord pull on it, "
                          "2 × count × per-cord tension", unit="N")
    winch_force_n: float | None = quantity(
        None, description="Force at the winch holding the cradle at lock: (set tension − gravity's pull down the "
                          "rail + friction) / the winch's mechanical advantage (1, a direct haul, unless the "
                          "requirements sheet states winch_mechanical_advantage)", unit="N")
    winch_mechanical_advantage: float | None = quantity(
        None, description="The winch's mechanical advantage winch_force_n assumes", unit="-")
    separation_travel_m: float | None = quantity(
        None, description="Travel at which an unlatched UAV leaves the cradle: its own lift exceeds its own weight's "
                          "normal component (the UAV alone, not UAV + cradle). Null when it does not separate on the "
                          "rail", unit="m")
    energy: EnergyBalance
    warnings: list[str] = quantity([], description="What the solver noticed about this launch")


class DesignPerformance(Performance):
    required_speed_m_s: float = quantity(description="(1 + speed_margin) × stall speed", unit="m/s")
