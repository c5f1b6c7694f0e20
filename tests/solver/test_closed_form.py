"""The numerical simulator against the closed form (brief section 4) on random linear cases.

Linear cords, no aero, constant thrust: ``solver.closed_form`` is exact there,
so the RK4 simulation must match it to 1e-6 relative. Cases are drawn from a
seeded numpy RNG and kept only when the closed form says they launch.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
from numpy.testing import assert_allclose

from catalog.curves import ForceCurve
from solver.closed_form import closed_form_launch
from solver.domain import CordSet, Launch, Rail, Thrust, Vehicle
from solver.simulate import simulate

CASE_COUNT = 60
SEED = 20_240_611
RTOL = 1e-6
G_M_S2 = 9.81  # the g the project reports accelerations in (README)


@dataclass(frozen=True)
class LinearCase:
    uav_mass_kg: float
    cradle_mass_kg: float
    friction_coefficient: float
    thrust_n: float
    elevation_rad: float
    stroke_m: float
    cord_path_length_m: float
    roller_travel_m: float
    roller_displacement_m: float
    cord_count: int
    cord_length_m: float
    cord_force_at_zero_n: float          # per cord, at zero strain
    cord_force_per_unit_strain_n: float  # per cord
    curve_strain_min: float
    curve_strain_max: float
    force_scale: float
    cord_mass_kg_per_m: float            # simulated with include_cord_mass=False

    @property
    def mass_kg(self) -> float:
        return self.uav_mass_kg + self.cradle_mass_kg

    @property
    def start_path_m(self) -> float:
        return self.cord_path_length_m + 2.0 * self.roller_displacement_m

    @property
    def set_stiffness_n_per_m(self) -> float:
        """q of the set: n cords of k per unit strain, strain = (x − b)/b."""
        return self.force_scale * self.cord_count * self.cord_force_per_unit_strain_n / self.cord_length_m

    @property
    def set_force_offset_n(self) -> float:
        return self.force_scale * self.cord_count * self.cord_force_at_zero_n

    def launch(self) -> Launch:
        vehicle = Vehicle(self.uav_mass_kg, self.cradle_mass_kg, self.friction_coefficient, Thrust(self.thrust_n))
        rail = Rail(self.stroke_m, self.elevation_rad, self.cord_path_length_m, self.roller_travel_m)
        curve = ForceCurve.linear(self.cord_force_at_zero_n, self.cord_force_per_unit_strain_n,
                                  self.curve_strain_min, self.curve_strain_max)
        cords = CordSet(curve, self.cord_count, self.cord_length_m, mass_kg_per_m=self.cord_mass_kg_per_m,
                        force_scale=self.force_scale)
        return Launch(vehicle, rail, cords, self.roller_displacement_m, include_cord_mass=False)

    def closed_form(self):
        return closed_form_launch(
            self.mass_kg, self.set_stiffness_n_per_m, self.cord_length_m, self.start_path_m, self.stroke_m,
            self.elevation_rad, self.friction_coefficient, self.thrust_n, self.set_force_offset_n,
        )


def _draw_case(rng: np.random.Generator) -> LinearCase | None:
    stroke = rng.uniform(1.0, 8.0)
    cord_length = stroke / rng.uniform(0.25, 0.9)
    strain_min = 0.0 if rng.random() < 0.5 else rng.uniform(0.0, 0.1)
    strain_max = 1.0 if rng.random() < 0.5 else rng.uniform(0.92, 1.0)
    span = stroke / cord_length
    if strain_max - strain_min <= span + 0.01:
        return None
    end_strain = rng.uniform(strain_min, strain_max - span)
    start_strain = end_strain + span
    roller_travel = 0.0 if rng.random() < 0.25 else rng.uniform(0.0, 1.5)
    roller = {0: 0.0, 1: roller_travel}.get(int(rng.integers(0, 4)), rng.uniform(0.0, roller_travel))
    cord_path = cord_length * (1.0 + start_strain) - 2.0 * roller
    if cord_path <= stroke:
        return None
    angle_pick = rng.random()
    elevation = 0.0 if angle_pick < 0.08 else math.radians(45.0) if angle_pick < 0.16 else rng.uniform(0.0, math.radians(45.0))
    uav_mass = rng.uniform(3.0, 150.0)
    cradle_mass = rng.uniform(0.0, 20.0)
    mass = uav_mass + cradle_mass
    count = int(rng.integers(1, 9))
    # Per-cord stiffness scaled to the mass so most draws launch at a few g.
    target_accel = rng.uniform(2.0, 15.0) * G_M_S2
    per_unit_strain = target_accel * mass / count / rng.uniform(0.3, 1.0)
    case = LinearCase(
        uav_mass_kg=uav_mass, cradle_mass_kg=cradle_mass,
        friction_coefficient=0.0 if rng.random() < 0.15 else rng.uniform(0.0, 0.5),
        thrust_n=0.0 if rng.random() < 0.25 else rng.uniform(0.0, 0.6) * mass * G_M_S2,
        elevation_rad=elevation, stroke_m=stroke, cord_path_length_m=cord_path, roller_travel_m=roller_travel,
        roller_displacement_m=roller, cord_count=count, cord_length_m=cord_length,
        cord_force_at_zero_n=0.0 if rng.random() < 0.3 else rng.uniform(0.0, 0.3) * per_unit_strain,
        cord_force_per_unit_strain_n=per_unit_strain,
        curve_strain_min=strain_min, curve_strain_max=strain_max,
        force_scale=1.0 if rng.random() < 0.5 else rng.uniform(0.7, 1.3),
        cord_mass_kg_per_m=0.0 if rng.random() < 0.5 else rng.uniform(0.05, 0.4),
    )
    try:
        cf = case.closed_form()
    except ValueError:
        return None  # does not launch
    # Keep clear of the stopping boundary, where vF -> 0 and relative errors are meaningless.
    if not (cf.exit_speed_m_s > 1.0 and math.cos(math.sqrt(case.set_stiffness_n_per_m / mass) * cf.launch_time_s) > -0.95):
        return None
    return case


def _cases() -> list[LinearCase]:
    rng = np.random.default_rng(SEED)
    cases: list[LinearCase] = []
    for _ in range(20_000):
        case = _draw_case(rng)
        if case is not None:
            cases.append(case)
            if len(cases) == CASE_COUNT:
                return cases
    raise RuntimeError(f"only {len(cases)} launching cases drawn")


CASES = _cases()


def test_cases_cover_the_ranges():
    elevations = np.degrees([c.elevation_rad for c in CASES])
    assert len(CASES) >= 50
    assert elevations.min() == 0.0 and elevations.max() == pytest.approx(45.0)
    assert any(c.roller_displacement_m > 0 for c in CASES) and any(c.roller_displacement_m == 0 for c in CASES)
    assert any(c.thrust_n > 0 for c in CASES) and any(c.thrust_n == 0 for c in CASES)
    assert any(c.friction_coefficient > 0 for c in CASES) and any(c.friction_coefficient == 0 for c in CASES)
    assert any(c.cord_force_at_zero_n > 0 for c in CASES) and any(c.cord_force_at_zero_n == 0 for c in CASES)
    assert len({c.cord_count for c in CASES}) >= 5


@pytest.mark.parametrize("case", CASES, ids=[f"case{i:02d}" for i in range(len(CASES))])
def test_simulator_matches_closed_form(case: LinearCase):
    cf = case.closed_form()
    result = simulate(case.launch())

    assert_allclose(result.exit_speed_m_s, cf.exit_speed_m_s, rtol=RTOL)
    assert_allclose(result.launch_time_s, cf.launch_time_s, rtol=RTOL)
    assert_allclose(result.initial_acceleration_g, cf.initial_acceleration_g, rtol=RTOL)
    # a(L) may pass near zero; scale its tolerance by the acceleration of the launch.
    assert_allclose(result.final_acceleration_g, cf.final_acceleration_g, rtol=RTOL,
                    atol=RTOL * abs(cf.initial_acceleration_g))
    # Linear cords: the force falls along the stroke, the peak is at release.
    assert_allclose(result.peak_acceleration_g, cf.initial_acceleration_g, rtol=RTOL)

    energy = result.energy
    assert energy.relative_residual < 1e-6
    scale_j = cf.cord_work_j + cf.thrust_work_j
    assert_allclose(
        [energy.cord_work_j, energy.thrust_work_j, energy.gravity_work_j, energy.friction_work_j,
         energy.kinetic_energy_j],
        [cf.cord_work_j, cf.thrust_work_j, cf.gravity_work_j, cf.friction_work_j, cf.kinetic_energy_j],
        rtol=RTOL, atol=RTOL * scale_j,
    )
    assert_allclose(result.stored_energy_j, cf.cord_work_j, rtol=1e-9)

    # Cord mass is switched off for these cases: the effective mass is the vehicle's.
    assert result.effective_mass_kg == pytest.approx(case.mass_kg, rel=1e-15)
    assert result.energy.cord_kinetic_energy_j == 0.0
    assert not result.cord_mass_included
    assert result.exit_speed_without_cord_mass_m_s is None


@pytest.mark.parametrize("case", CASES[:10], ids=[f"case{i:02d}" for i in range(10)])
def test_trajectory_matches_closed_form_motion(case: LinearCase):
    """x(t) = x_eq + (x0 − x_eq)·cos ωt at every grid point (brief section 4)."""
    result = simulate(case.launch())
    m, q = case.mass_kg, case.set_stiffness_n_per_m
    resist = m * G_M_S2 * (case.friction_coefficient * math.cos(case.elevation_rad) + math.sin(case.elevation_rad))
    x_eq = case.cord_length_m + (resist - case.thrust_n - case.set_force_offset_n) / q
    amplitude = case.start_path_m - x_eq
    omega = math.sqrt(q / m)
    t = result.trajectory.time_s
    assert_allclose(result.trajectory.travel_m, amplitude * (1 - np.cos(omega * t)), rtol=0, atol=RTOL * case.stroke_m)
    assert_allclose(result.trajectory.speed_m_s, amplitude * omega * np.sin(omega * t),
                    rtol=0, atol=RTOL * result.exit_speed_m_s)


# --- the closed form itself against the brief's table (section 5) ---------------------------

BRIEF_TABLE = [
    # model, elevation [rad], tF [s], vF [m/s], a(0+) [g], a(L) [g]
    ("fictive", 0.175, 0.3930, 21.590, 7.664, 1.839),
    ("real", 0.175, 0.4116, 21.848, 6.648, 3.083),
    ("fictive", math.radians(15.0), 0.3955, 21.401, 7.581, 1.756),
    ("real", math.radians(15.0), 0.4145, 21.661, 6.565, 3.000),
]


@pytest.mark.parametrize("model, alpha, t_f, v_f, a0, a_l", BRIEF_TABLE,
                         ids=["fictive-0.175rad", "real-0.175rad", "fictive-15deg", "real-15deg"])
def test_closed_form_reproduces_brief_table(paper_case, model, alpha, t_f, v_f, a0, a_l):
    cf = closed_form_launch(
        paper_case.mass_kg, paper_case.set_stiffness_n_per_m(model), paper_case.cord_length_m,
        paper_case.start_path_m, paper_case.stroke_m, alpha, paper_case.friction_coefficient,
        paper_case.thrust_n, paper_case.set_force_offset_n(model),
    )
    assert_allclose([cf.launch_time_s, cf.exit_speed_m_s, cf.initial_acceleration_g, cf.final_acceleration_g],
                    [t_f, v_f, a0, a_l], rtol=5e-4)


def test_closed_form_energies_brief_table(paper_case):
    alpha = math.radians(15.0)
    works = {}
    for model in ("fictive", "real"):
        works[model] = closed_form_launch(
            paper_case.mass_kg, paper_case.set_stiffness_n_per_m(model), paper_case.cord_length_m,
            paper_case.start_path_m, paper_case.stroke_m, alpha, paper_case.friction_coefficient,
            paper_case.thrust_n, paper_case.set_force_offset_n(model),
        )
    assert_allclose([works["fictive"].cord_work_j, works["real"].cord_work_j], [16000.0, 16392.0], rtol=5e-4)
    fictive = works["fictive"]
    assert_allclose([fictive.thrust_work_j, fictive.gravity_work_j, fictive.friction_work_j],
                    [1250.0, 888.7, 331.7], rtol=5e-4)
